/** The domain shapes the chart transforms work on; api/adapters.ts maps the API's payloads to them. */

/** One gait parameter's box: Delta_j = upper - lower. */
export interface ParameterBox {
  name: string;
  lower: number;
  upper: number;
  learned: boolean;
}

/** One closed (or open) iteration i of a run, as the learning charts need it. */
export interface IterationSummary {
  /** i, from 1: iteration i evaluates the policies around X^(i-1). */
  iteration: number;
  /** Mean fitness of the iteration's evaluated policies; null while none finished. */
  meanFitness: number | null;
  /** Best fitness of the run so far (up to this iteration); null while none finished. */
  bestFitness: number | null;
  /** p^i: the number of policies (experiments) of this iteration. */
  experiments: number;
  /** X^(i-1): the centre the iteration's policies were drawn around, by parameter name. */
  params: Record<string, number>;
  /** X^i: the centre after this iteration's step. */
  paramsAfter: Record<string, number>;
  /** R^i(j) by parameter name, for the parameters that have an estimate. */
  relevance: Record<string, number>;
  /** What each R^i(j) was compared with (the rule's threshold at this iteration), where estimated. */
  threshold: Record<string, number>;
  /** J^i: the parameters whose relevance passed (R^i(j) > T_r, or i < PR_start). */
  relevant: string[];
  /** The parameters frozen at the end of this iteration (PGPR; a split run forks instead). */
  frozenNow: string[];
  /** F of X^i re-walked on held-out seeds (mean of the re-walks); null until they are all in. */
  xFitness: number | null;
  /** The re-walks' spread (population sd); null until they are all in. */
  xFitnessSd: number | null;
}

/** A run of a campaign: the root run, or a branch split from its parent (section 6.1.2). */
export interface RunSummary {
  id: number;
  parentId: number | null;
  label: string;
  /** The iteration of the parent at which this run branched off; null for a root run. */
  splitIteration: number | null;
  /** The parameters this run holds fixed, with their values (a branch fixes more than its parent). */
  frozen: Record<string, number>;
  /** F of the run's start X^0 re-walked, and its spread; null until its re-walks are all in. */
  x0Fitness: number | null;
  x0FitnessSd: number | null;
  iterations: IterationSummary[];
}

/** One policy trial as the learning curve's scatter needs it. */
export interface TrialPoint {
  id: number;
  runKey: number;
  /** i: the iteration whose policies (around X^(i-1)) this trial walked. */
  iteration: number;
  policyIndex: number;
  /** null while the trial has no result. */
  fitness: number | null;
  fell: boolean;
}
