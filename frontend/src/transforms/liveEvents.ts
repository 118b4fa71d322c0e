/** Live events applied to the lists a page holds: each event carries its row's new state. */
import type { components } from "../api/schema";
import type { Iteration, Run, Trial, TrialPointRow } from "../api/types";
import type { SseEvent } from "./sse";

type Schemas = components["schemas"];
export type LiveEvent = Schemas["LiveEvent"];
export type TrialEvent = Schemas["TrialEvent"];
export type IterationEvent = Schemas["IterationEvent"];
export type RewalkEvent = Schemas["RewalkEvent"];

const KINDS = new Set(["campaign", "iteration", "trial", "rewalk"]);

/** The event's data as a LiveEvent, or null when it is not one. */
export function parseLiveEvent(event: SseEvent): LiveEvent | null {
  try {
    const data = JSON.parse(event.data) as { kind?: unknown; id?: unknown };
    return KINDS.has(String(data.kind)) && typeof data.id === "number" ? (data as LiveEvent) : null;
  } catch {
    return null;
  }
}

/** The last event of each key, in arrival order: a batch's net change per row. */
function lastBy<E>(events: readonly E[], key: (event: E) => string | number): Map<string | number, E> {
  const last = new Map<string | number, E>();
  for (const event of events) last.set(key(event), event);
  return last;
}

/** `rows` with `patch` applied to each that a trial event (its last) names; the same array when none. */
function patchByTrial<R extends { id: number }>(rows: R[], events: readonly TrialEvent[], patch: (row: R, e: TrialEvent) => R): R[] {
  const last = lastBy(events, (e) => e.trial_id);
  if (last.size === 0) return rows;
  let changed = false;
  const next = rows.map((row) => {
    const e = last.get(row.id);
    if (!e) return row;
    changed = true;
    return patch(row, e);
  });
  return changed ? next : rows;
}

/** `trials` with the events' new states; the same array when no row changed. */
export function applyTrialEvents(trials: Trial[], events: readonly TrialEvent[]): Trial[] {
  return patchByTrial(trials, events, (trial, e) => ({
    ...trial,
    status: e.status,
    fitness: e.fitness,
    metrics: e.metrics,
    error: e.error,
    attempts: e.attempts,
    failures: e.failures,
    counted: e.counted,
    finished_at: e.finished_at,
  }));
}

const iterationKey = (run: number, iteration: number) => `${run}/${iteration}`;

/** Iterations with the opened/closed events' state and the re-walks' X^i figures. */
export function applyIterationEvents(
  iterations: Iteration[],
  changes: readonly IterationEvent[],
  rewalks: readonly RewalkEvent[],
): Iteration[] {
  const closed = lastBy(changes, (e) => iterationKey(e.run, e.iteration));
  const walked = lastBy(rewalks, (e) => iterationKey(e.run, e.iteration));
  if (closed.size === 0 && walked.size === 0) return iterations;
  return iterations.map((it) => {
    const key = iterationKey(it.run_key, it.iteration);
    const e = closed.get(key);
    const w = walked.get(key);
    if (!e && !w) return it;
    const next = { ...it };
    if (e) {
      next.status = e.status;
      next.n_policies = e.n_policies;
      next.mean_fitness = e.mean_fitness ?? null;
      next.best_walk_fitness = e.best_walk_fitness ?? null;
      next.experiments = e.experiments ?? null;
      next.report = e.report ?? null;
      next.closed_at = e.status === "closed" ? e.created_at : null;
    }
    if (w) Object.assign(next, { x_fitness: w.x_fitness, x_fitness_sd: w.x_fitness_sd });
    return next;
  });
}

/** Runs with the re-walks of their start X^0 (iteration 0). */
export function applyRunRewalks(runs: Run[], rewalks: readonly RewalkEvent[]): Run[] {
  const starts = lastBy(rewalks.filter((e) => e.iteration === 0), (e) => e.run);
  if (starts.size === 0) return runs;
  return runs.map((run) => {
    const w = starts.get(run.run_key);
    return w ? { ...run, x0_fitness: w.x_fitness, x0_fitness_sd: w.x_fitness_sd } : run;
  });
}

/** What a trial list asks the server for (the trials route's query). */
export interface TrialFilter {
  run_key?: number | null;
  iteration?: number | null;
  status?: string | null;
  purpose?: "policy" | "rewalk" | null;
  order?: "id" | "-id" | "-fitness";
  limit?: number;
  offset?: number;
}

const matches = (filter: TrialFilter, trial: Trial) =>
  (filter.run_key == null || trial.run_key === filter.run_key) &&
  (filter.iteration == null || trial.iteration === filter.iteration) &&
  (filter.status == null || trial.status === filter.status) &&
  (filter.purpose == null || trial.purpose === filter.purpose);

/**
 * A list with the trials created since it was read (`fresh`, oldest first) merged in as the
 * server would list them, and how many of them it matches; null when the list cannot take
 * them in place (ordered by fitness, or a later page): then it is read again.
 */
export function mergeNewTrials(
  trials: Trial[],
  fresh: readonly Trial[],
  filter: TrialFilter,
): { trials: Trial[]; added: number } | null {
  const order = filter.order ?? "id";
  if (order === "-fitness" || (filter.offset ?? 0) > 0) return null;
  const known = new Set(trials.map((t) => t.id));
  const added = fresh.filter((t) => !known.has(t.id) && matches(filter, t));
  if (added.length === 0) return { trials, added: 0 };
  const limit = filter.limit ?? 1000;
  const merged = order === "id" ? [...trials, ...added].slice(0, limit) : [...added.reverse(), ...trials].slice(0, limit);
  return { trials: merged, added: added.length };
}

/** Scatter points with the trial events' new fitness and fall; the same array when none changed. */
export function applyPointEvents(points: TrialPointRow[], events: readonly TrialEvent[]): TrialPointRow[] {
  return patchByTrial(points, events, (point, e) => ({ ...point, fitness: e.fitness, fell: e.metrics?.fell === true }));
}

/** Scatter points with the new policy trials (`fresh`, oldest first) they lack appended, and how many. */
export function mergeNewPoints(points: TrialPointRow[], fresh: readonly Trial[]): { points: TrialPointRow[]; added: number } {
  const known = new Set(points.map((p) => p.id));
  const added = fresh
    .filter((t) => t.purpose === "policy" && !known.has(t.id))
    .map((t) => ({ id: t.id, run_key: t.run_key, iteration: t.iteration, policy_index: t.policy_index, fitness: t.fitness, fell: t.metrics?.fell === true }));
  return added.length === 0 ? { points, added: 0 } : { points: [...points, ...added], added: added.length };
}

/** The highest trial id the lists hold: the server lists the trials after it as new. */
export function newestTrialId(lists: readonly (readonly { id: number }[])[]): number {
  let newest = 0;
  for (const list of lists) for (const trial of list) newest = Math.max(newest, trial.id);
  return newest;
}
