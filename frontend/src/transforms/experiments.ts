/** Experiments used: PG's N_PG = Lambda k N_iter (eq. 3) against PGPR's sum of p^i = Lambda |J^i| (eq. 4). */
import type { IterationSummary } from "./types";

export interface ExperimentsRow {
  iteration: number;
  /** Cumulative experiments of plain PG over the same iterations: Lambda * k * (iterations so far). */
  pg: number;
  /** Cumulative experiments this run actually used: the sum of its p^i. */
  used: number;
}

/**
 * Cumulative experiments per iteration number; iterations of several runs (a split campaign's
 * branches) at the same number add up, against one PG run's Lambda k per iteration.
 */
export function experimentsRows(
  iterations: readonly IterationSummary[],
  Lambda: number,
  learnedCount: number,
): ExperimentsRow[] {
  const perIteration = new Map<number, number>();
  for (const it of iterations) perIteration.set(it.iteration, (perIteration.get(it.iteration) ?? 0) + it.experiments);
  let used = 0;
  return [...perIteration.entries()]
    .sort(([a], [b]) => a - b)
    .map(([iteration, experiments], k) => {
      used += experiments;
      return { iteration, pg: Lambda * learnedCount * (k + 1), used };
    });
}

/** The fraction of PG's experiments saved (Table 2's "-17%" is 0.17); 0 with no iterations. */
export function savedFraction(rows: readonly ExperimentsRow[]): number {
  const last = rows.at(-1);
  return last && last.pg > 0 ? 1 - last.used / last.pg : 0;
}
