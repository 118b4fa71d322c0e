/**
 * The learning curve a scientist can read: F of X^i re-walked on held-out seeds (X^0 at 0, then
 * X^i after each iteration i) with its spread, the policies' mean as a thin line, and every policy
 * trial as a scatter behind (Optuna's history plot); and the mean ± sd of such curves across
 * the sessions of a study.
 */
import { mean, sampleStd } from "./stats";
import type { RunSummary, TrialPoint } from "./types";

export interface XPoint {
  iteration: number;
  /** F of X^i: the mean of its re-walks; null until they are all in. */
  x: number | null;
  /** Their spread (population sd over the re-walks). */
  sd: number | null;
  /** [x - sd, x + sd], what an area chart draws as the band; null without both. */
  band: [number, number] | null;
  /** The mean fitness of iteration i's policies (around X^(i-1)); null at 0 and while open. */
  policyMean: number | null;
}

/** X^0 from the run, then one point per iteration in order. */
export function rewalkCurve(run: Pick<RunSummary, "x0Fitness" | "x0FitnessSd" | "iterations">): XPoint[] {
  const point = (iteration: number, x: number | null, sd: number | null, policyMean: number | null): XPoint => ({
    iteration,
    x,
    sd,
    band: x !== null && sd !== null ? [x - sd, x + sd] : null,
    policyMean,
  });
  const sorted = [...run.iterations].sort((a, b) => a.iteration - b.iteration);
  const start = sorted[0] ? sorted[0].iteration - 1 : 0;
  return [
    point(start, start === 0 ? run.x0Fitness : null, start === 0 ? run.x0FitnessSd : null, null),
    ...sorted.map((it) => point(it.iteration, it.xFitness, it.xFitnessSd, it.meanFitness)),
  ];
}

export interface ScatterPoint {
  id: number;
  /** Where it is drawn: its iteration, spread by policy index over ±width/2 so points stay apart. */
  at: number;
  iteration: number;
  fitness: number;
  fell: boolean;
}

/**
 * The finished policy trials of one run as scatter points, split into walks and falls. Each
 * iteration's trials are spread evenly over [i - width/2, i + width/2] by policy index.
 */
export function trialScatter(
  trials: readonly TrialPoint[],
  runKey: number,
  width = 0.5,
): { walked: ScatterPoint[]; fell: ScatterPoint[] } {
  const own = trials.filter((t) => t.runKey === runKey && t.fitness !== null);
  const perIteration = new Map<number, number>();
  for (const t of own) perIteration.set(t.iteration, Math.max(perIteration.get(t.iteration) ?? 0, t.policyIndex + 1));
  const walked: ScatterPoint[] = [];
  const fell: ScatterPoint[] = [];
  for (const t of [...own].sort((a, b) => a.iteration - b.iteration || a.policyIndex - b.policyIndex)) {
    const n = perIteration.get(t.iteration) ?? 1;
    const at = n > 1 ? t.iteration - width / 2 + (width * t.policyIndex) / (n - 1) : t.iteration;
    const point = { id: t.id, at, iteration: t.iteration, fitness: t.fitness!, fell: t.fell };
    (t.fell ? fell : walked).push(point);
  }
  return { walked, fell };
}

export interface SessionsPoint {
  iteration: number;
  /** Mean over the sessions that have a re-walked X^i at this iteration. */
  mean: number;
  /** Sample standard deviation across those sessions (n - 1; 0 for one session). */
  sd: number;
  band: [number, number];
  sessions: number;
}

/**
 * The sessions' re-walked curves as mean ± sd across sessions per iteration (Fig. 8's five
 * sessions); an iteration counts only the sessions that have its X^i re-walked.
 */
export function sessionsBand(curves: readonly (readonly XPoint[])[]): SessionsPoint[] {
  const byIteration = new Map<number, number[]>();
  for (const curve of curves) {
    for (const p of curve) {
      if (p.x === null) continue;
      byIteration.set(p.iteration, [...(byIteration.get(p.iteration) ?? []), p.x]);
    }
  }
  return [...byIteration.entries()]
    .sort(([a], [b]) => a - b)
    .map(([iteration, values]) => {
      const m = mean(values);
      const s = sampleStd(values);
      return { iteration, mean: m, sd: s, band: [m - s, m + s], sessions: values.length };
    });
}

/**
 * Several campaigns' curves on one iteration axis: per row `s<k>` (F of X^i of series k) and
 * `s<k>_band` ([x - sd, x + sd]), so that names with any characters stay out of the data keys.
 */
export function overlayRewalks(curves: readonly (readonly XPoint[])[]): Record<string, number | [number, number] | null>[] {
  const rows = new Map<number, Record<string, number | [number, number] | null>>();
  curves.forEach((curve, k) => {
    for (const p of curve) {
      const row = rows.get(p.iteration) ?? { iteration: p.iteration };
      row[`s${k}`] = p.x;
      row[`s${k}_band`] = p.band;
      rows.set(p.iteration, row);
    }
  });
  return [...rows.entries()].sort(([a], [b]) => a - b).map(([, row]) => row);
}

/**
 * The y range of the campaign's learning curve, padded by 5 %: over the curve, its band and the
 * policies' mean, and (unless `zoom`) every trial of the scatter too, falls included, so that
 * no point lies outside the plot. Zoomed, trials outside the curve's range are clipped.
 */
export function curveDomain(
  points: readonly XPoint[],
  trials: readonly { fitness: number }[],
  { zoom = false }: { zoom?: boolean } = {},
): [number, number] | null {
  const values: number[] = [];
  for (const p of points) {
    if (p.x !== null) values.push(p.x);
    if (p.band) values.push(...p.band);
    if (p.policyMean !== null) values.push(p.policyMean);
  }
  if (!zoom || values.length === 0) values.push(...trials.map((t) => t.fitness));
  if (values.length === 0) return null;
  const lo = Math.min(...values);
  const hi = Math.max(...values);
  const pad = hi > lo ? (hi - lo) * 0.05 : Math.max(Math.abs(hi) * 0.05, 0.01);
  return [lo - pad, hi + pad];
}
