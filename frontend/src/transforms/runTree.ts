/** The tree of split runs (section 6.1.2) with each branch's learning curve (the paper's Table 3). */
import { learningCurve, type CurvePoint } from "./learningCurve";
import type { RunSummary } from "./types";

export interface RunNode {
  run: RunSummary;
  depth: number;
  curve: CurvePoint[];
  /** The highest fitness the run's own policies reached (Table 3's entries); a branch starts
   * with its parent's best so far, so its curve alone cannot tell. */
  maxFitness: number | null;
  /** The first iteration's mean fitness (Table 3's F_0); for a branch, its first own iteration. */
  firstFitness: number | null;
}

/** Depth-first order (parent, then its branches by split iteration), so a list reads as a tree. */
export function runTree(
  runs: readonly RunSummary[],
  trials: readonly { run_key: number; fitness: number | null }[],
): RunNode[] {
  const own = new Map<number, number>();
  for (const t of trials) {
    if (t.fitness !== null && t.fitness > (own.get(t.run_key) ?? -Infinity)) own.set(t.run_key, t.fitness);
  }
  const ids = new Set(runs.map((r) => r.id));
  const children = new Map<number | null, RunSummary[]>();
  for (const run of runs) {
    const parent = run.parentId !== null && ids.has(run.parentId) ? run.parentId : null;
    children.set(parent, [...(children.get(parent) ?? []), run]);
  }
  const order = (list: RunSummary[]) =>
    [...list].sort((a, b) => (a.splitIteration ?? -1) - (b.splitIteration ?? -1) || a.id - b.id);
  const nodes: RunNode[] = [];
  const visit = (run: RunSummary, depth: number) => {
    const curve = learningCurve(run.iterations);
    nodes.push({
      run,
      depth,
      curve,
      maxFitness: own.get(run.id) ?? null,
      firstFitness: curve[0]?.mean ?? null,
    });
    for (const child of order(children.get(run.id) ?? [])) visit(child, depth + 1);
  };
  for (const root of order(children.get(null) ?? [])) visit(root, 0);
  return nodes;
}
