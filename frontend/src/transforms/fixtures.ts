/** Builders for the transform tests: an IterationSummary with only the fields a test cares about. */
import type { IterationSummary } from "./types";

export function iteration(partial: Partial<IterationSummary> & { iteration: number }): IterationSummary {
  return {
    meanFitness: null,
    bestFitness: null,
    experiments: 0,
    params: {},
    paramsAfter: {},
    relevance: {},
    threshold: {},
    relevant: [],
    frozenNow: [],
    xFitness: null,
    xFitnessSd: null,
    ...partial,
  };
}
