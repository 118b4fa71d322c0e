import { describe, expect, it } from "vitest";
import { iteration } from "./fixtures";
import { runTree } from "./runTree";
import type { RunSummary } from "./types";

const run = (id: number, parentId: number | null, splitIteration: number | null, fits: number[]): RunSummary => ({
  id,
  parentId,
  label: `run ${id}`,
  splitIteration,
  frozen: {},
  iterations: fits.map((f, k) =>
    iteration({ iteration: (splitIteration ?? 0) + k, meanFitness: f - 0.1, bestFitness: f }),
  ),
});

describe("runTree", () => {
  it("orders runs depth first, branches by split iteration, with depth", () => {
    const nodes = runTree([
      run(3, 2, 18, [2.0, 2.24]),
      run(4, 1, 16, [1.9]),
      run(2, 1, 14, [1.87, 2.16]),
      run(1, null, null, [1.6, 1.8, 2.1]),
    ]);
    expect(nodes.map((n) => [n.run.id, n.depth])).toEqual([
      [1, 0],
      [2, 1],
      [3, 2],
      [4, 1],
    ]);
  });

  it("gives each branch its own curve, its maximum and first fitness (Table 3)", () => {
    const [root, branch] = runTree([run(1, null, null, [1.6, 2.1, 1.9]), run(2, 1, 14, [1.87, 2.16])]);
    expect(root!.maxFitness).toBe(2.1);
    expect(root!.firstFitness).toBeCloseTo(1.5);
    expect(branch!.curve.map((p) => p.iteration)).toEqual([14, 15]);
    expect(branch!.maxFitness).toBe(2.16);
  });

  it("treats a run whose parent is not in the list as a root", () => {
    expect(runTree([run(5, 99, 3, [1])]).map((n) => n.depth)).toEqual([0]);
  });
});
