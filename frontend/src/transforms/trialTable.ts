/**
 * A campaign's trial table read as a scientist asks it: sorted by any column (iteration, policy,
 * F, distance, fell, status, each parameter) and filtered by iteration, status, fall and an F
 * range; pure, so that the URL's query string can hold the whole view.
 */
import { readNumber } from "./decimal";

/** What the table reads of a trial (the API's TrialOut has these and more). */
export interface TableTrial {
  id: number;
  iteration: number;
  policy_index: number;
  purpose?: "policy" | "rewalk";
  status: string;
  fitness: number | null;
  values: Record<string, number>;
  metrics: { fell: boolean; d_re_m?: number; distance_m?: number | null } | null;
}

/** A column to sort by: a fixed one, or `p:<name>` for a parameter's value. */
export type SortKey = "id" | "iteration" | "policy" | "status" | "fitness" | "distance" | "fell" | `p:${string}`;

export interface TrialSort {
  key: SortKey;
  descending: boolean;
}

export interface TrialFilter {
  /** "" for any iteration */
  iteration: string;
  /** "" for any status */
  status: string;
  fell: "" | "yes" | "no";
  /** The F range as typed (a comma or a point); "" for no bound. */
  fMin: string;
  fMax: string;
  sort: TrialSort;
}

export const DEFAULT_SORT: TrialSort = { key: "id", descending: true };
export const NO_TRIAL_FILTER: TrialFilter = { iteration: "", status: "", fell: "", fMin: "", fMax: "", sort: DEFAULT_SORT };

/** The distance walked: a simulated walk's d_re, or the operator's measured distance. */
export function distanceOf(trial: TableTrial): number | null {
  const m = trial.metrics;
  if (!m) return null;
  return m.d_re_m ?? m.distance_m ?? null;
}

/** The value a column sorts by (null sorts last, whichever the direction). */
export function sortValue(trial: TableTrial, key: SortKey): number | string | null {
  switch (key) {
    case "id":
      return trial.id;
    case "iteration":
      return trial.iteration;
    case "policy":
      // re-walks after the policies of their iteration
      return trial.purpose === "rewalk" ? 10_000 + trial.policy_index : trial.policy_index;
    case "status":
      return trial.status;
    case "fitness":
      return trial.fitness;
    case "distance":
      return distanceOf(trial);
    case "fell":
      return trial.metrics ? Number(trial.metrics.fell) : null;
    default:
      return trial.values[key.slice(2)] ?? null;
  }
}

/** A bound of the F range, or null when empty or unreadable (the field says why). */
export function bound(text: string): number | null {
  const read = readNumber(text);
  return read.ok ? read.value : null;
}

export function filterTrials<T extends TableTrial>(trials: readonly T[], filter: TrialFilter): T[] {
  const lo = bound(filter.fMin);
  const hi = bound(filter.fMax);
  const ranged = lo !== null || hi !== null;
  const kept = trials.filter(
    (t) =>
      (filter.iteration === "" || String(t.iteration) === filter.iteration) &&
      (filter.status === "" || t.status === filter.status) &&
      (filter.fell === "" || (t.metrics !== null && t.metrics.fell === (filter.fell === "yes"))) &&
      (!ranged || (t.fitness !== null && (lo === null || t.fitness >= lo) && (hi === null || t.fitness <= hi))),
  );
  return sortTrials(kept, filter.sort);
}

export function sortTrials<T extends TableTrial>(trials: readonly T[], { key, descending }: TrialSort): T[] {
  const sign = descending ? -1 : 1;
  return [...trials].sort((a, b) => {
    const [x, y] = [sortValue(a, key), sortValue(b, key)];
    if (x === y) return b.id - a.id;
    if (x === null) return 1;
    if (y === null) return -1;
    const order = typeof x === "string" || typeof y === "string" ? String(x).localeCompare(String(y)) : x - y;
    return sign * order || b.id - a.id;
  });
}

/** A click on a column's header: that column (numbers largest first, text A to Z), or the other direction. */
export function nextSort(current: TrialSort, key: SortKey): TrialSort {
  if (current.key === key) return { key, descending: !current.descending };
  return { key, descending: key !== "status" && key !== "iteration" && key !== "policy" };
}

const FELL = new Set(["yes", "no"]);

export function trialFilterFromParams(params: URLSearchParams): TrialFilter {
  const sort = params.get("sort") ?? "";
  const descending = sort.startsWith("-");
  const key = (descending ? sort.slice(1) : sort) as SortKey;
  const fell = params.get("fell") ?? "";
  return {
    iteration: params.get("iteration") ?? "",
    status: params.get("status") ?? "",
    fell: FELL.has(fell) ? (fell as "yes" | "no") : "",
    fMin: params.get("fmin") ?? "",
    fMax: params.get("fmax") ?? "",
    sort: key ? { key, descending } : DEFAULT_SORT,
  };
}

export function paramsFromTrialFilter(filter: TrialFilter): Record<string, string> {
  const out: Record<string, string> = {};
  if (filter.iteration) out.iteration = filter.iteration;
  if (filter.status) out.status = filter.status;
  if (filter.fell) out.fell = filter.fell;
  if (filter.fMin) out.fmin = filter.fMin;
  if (filter.fMax) out.fmax = filter.fMax;
  const { key, descending } = filter.sort;
  if (key !== DEFAULT_SORT.key || descending !== DEFAULT_SORT.descending) out.sort = `${descending ? "-" : ""}${key}`;
  return out;
}
