/** API payloads -> the transforms' domain shapes (every API type comes from the generated schema). */
import type { IterationSummary, ParameterBox, RunSummary, TrialPoint } from "../transforms/types";
import type { Campaign, Iteration, RealMetrics, Run, SimMetrics, Trial, TrialPointRow } from "./types";

type Numbers = Record<string, number>;

/** R^i(j) of the parameters that have an estimate (the report's null: not estimated yet). */
function definedNumbers(values: Record<string, number | null>): Numbers {
  const out: Numbers = {};
  for (const [name, value] of Object.entries(values)) if (value !== null) out[name] = value;
  return out;
}

export function iterationSummary(iteration: Iteration): IterationSummary {
  const report = iteration.report;
  return {
    iteration: iteration.iteration,
    meanFitness: iteration.mean_fitness,
    bestFitness: iteration.best_walk_fitness,
    experiments: iteration.n_policies,
    params: report?.x_before ?? {},
    paramsAfter: report?.x_after ?? {},
    relevance: report ? definedNumbers(report.relevance) : {},
    threshold: report ? definedNumbers(report.threshold ?? {}) : {},
    relevant: report?.relevant ?? [],
    frozenNow: report?.frozen_now ?? [],
    xFitness: iteration.x_fitness,
    xFitnessSd: iteration.x_fitness_sd,
  };
}

/** A campaign's runs with their iterations; a run with no run rows yet is the root (key 0). */
export function runSummaries(runs: readonly Run[], iterations: readonly Iteration[]): RunSummary[] {
  const root: Pick<Run, "run_key" | "parent_key" | "name" | "forked_at_iteration" | "frozen" | "x0_fitness" | "x0_fitness_sd"> =
    { run_key: 0, parent_key: null, name: "PG", forked_at_iteration: null, frozen: {}, x0_fitness: null, x0_fitness_sd: null };
  const keys = runs.length > 0 ? runs : [root];
  return keys.map((run) => ({
    id: run.run_key,
    parentId: run.parent_key,
    label: run.name,
    splitIteration: run.forked_at_iteration,
    frozen: run.frozen,
    x0Fitness: run.x0_fitness,
    x0FitnessSd: run.x0_fitness_sd,
    iterations: iterations.filter((it) => it.run_key === run.run_key).map(iterationSummary),
  }));
}

/** The parameter boxes of a campaign's stored spec. */
export function parameterBoxes(campaign: Campaign): ParameterBox[] {
  return campaign.spec.parameters.map(({ name, lower, upper, learned }) => ({ name, lower, upper, learned }));
}

/** A simulated walk's metrics; null before a result, and for a real trial. */
export function simMetrics(trial: Trial): SimMetrics | null {
  return trial.metrics && "d_re_m" in trial.metrics ? trial.metrics : null;
}

/** A real trial's applied entry; null before one, and for a simulated trial. */
export function realMetrics(trial: Trial): RealMetrics | null {
  return trial.metrics && "operator" in trial.metrics ? trial.metrics : null;
}

/** A policy trial as a scatter point (its fall: the simulator's `fell`, or the operator's). */
export function trialPoint(point: TrialPointRow): TrialPoint {
  return {
    id: point.id,
    runKey: point.run_key,
    iteration: point.iteration,
    policyIndex: point.policy_index,
    fitness: point.fitness,
    fell: point.fell,
  };
}
