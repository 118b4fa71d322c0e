/** PGPR's relevance R^i(j) against T_r, and when each parameter was frozen (the paper's Table 2). */
import type { IterationSummary, RunSummary } from "./types";

export type RelevanceRow = { iteration: number } & Record<string, number>;

/** The column of parameter ``name``'s threshold in a relevance row. */
export const thresholdKey = (name: string) => `threshold:${name}`;

/**
 * One row per iteration that has relevances: a column per parameter (R^i(j)) and one per
 * parameter's threshold at that iteration (``thresholdKey``: a null-quantile threshold moves).
 */
export function relevanceRows(iterations: readonly IterationSummary[]): RelevanceRow[] {
  return [...iterations]
    .sort((a, b) => a.iteration - b.iteration)
    .filter((it) => Object.keys(it.relevance).length > 0)
    .map((it) => {
      const thresholds = Object.fromEntries(Object.entries(it.threshold).map(([name, t]) => [thresholdKey(name), t]));
      return { iteration: it.iteration, ...it.relevance, ...thresholds } as RelevanceRow;
    });
}

export interface FrozenParameter {
  name: string;
  /** The iteration i at whose end the parameter left J^i. */
  iteration: number;
  /** X^i_j after that iteration's step: the value it stays fixed at. */
  value: number;
  /** Set where a splitting run forked instead: the branch that goes on with it fixed. */
  branch?: string;
}

/** Parameters frozen, in the order they were frozen (Table 2: "K_r = 0.024 (10)"). */
export function frozenParameters(iterations: readonly IterationSummary[]): FrozenParameter[] {
  return [...iterations]
    .sort((a, b) => a.iteration - b.iteration)
    .flatMap((it) =>
      it.frozenNow.map((name) => ({ name, iteration: it.iteration, value: it.paramsAfter[name] ?? Number.NaN })),
    );
}

/**
 * Section 6.1.2: a splitting run does not freeze; each branch forked from `run` goes on with the
 * parameters it fixed beyond the parent's, from the iteration it split off.
 */
export function branchFreezes(run: RunSummary, runs: readonly RunSummary[]): FrozenParameter[] {
  return runs
    .filter((child) => child.parentId === run.id && child.splitIteration !== null)
    .sort((a, b) => a.splitIteration! - b.splitIteration!)
    .flatMap((child) =>
      Object.entries(child.frozen)
        .filter(([name]) => !(name in run.frozen))
        .map(([name, value]) => ({ name, iteration: child.splitIteration!, value, branch: child.label })),
    );
}
