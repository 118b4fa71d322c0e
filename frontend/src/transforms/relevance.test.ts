import { describe, expect, it } from "vitest";
import { experimentsRows, savedFraction } from "./experiments";
import { iteration } from "./fixtures";
import { branchFreezes, frozenParameters, relevanceRows, thresholdKey } from "./relevance";
import type { RunSummary } from "./types";

const all = ["Z_sw", "X_ds", "K_R"];
const its = [
  iteration({ iteration: 0, relevant: all, experiments: 6 }),
  iteration({
    iteration: 1,
    relevant: ["Z_sw", "X_ds"],
    frozenNow: ["K_R"],
    experiments: 6,
    relevance: { Z_sw: 0.2, X_ds: 0.3, K_R: 0.01 },
    paramsAfter: { Z_sw: 0.012, X_ds: 0.21, K_R: 0.024 },
  }),
  iteration({
    iteration: 2,
    relevant: ["X_ds"],
    frozenNow: ["Z_sw"],
    experiments: 4,
    relevance: { Z_sw: 0.04, X_ds: 0.2 },
    paramsAfter: { Z_sw: 0.005, X_ds: 0.22, K_R: 0.024 },
  }),
  iteration({
    iteration: 3,
    relevant: ["X_ds"],
    experiments: 2,
    relevance: { X_ds: 0.1 },
    paramsAfter: { Z_sw: 0.005, X_ds: 0.25, K_R: 0.024 },
  }),
];

describe("relevance", () => {
  it("gives one row per iteration that has relevances", () => {
    const rows = relevanceRows(its);
    expect(rows.map((r) => r.iteration)).toEqual([1, 2, 3]);
    expect(rows[1]).toEqual({ iteration: 2, Z_sw: 0.04, X_ds: 0.2 });
  });

  it("carries each iteration's threshold beside its relevance (a null-quantile threshold moves)", () => {
    const rows = relevanceRows([
      iteration({ iteration: 1, relevance: { X_ds: 0.3 }, threshold: { X_ds: 0.05 } }),
      iteration({ iteration: 2, relevance: { X_ds: 0.2 }, threshold: { X_ds: 0.08 } }),
    ]);
    expect(rows.map((r) => r[thresholdKey("X_ds")])).toEqual([0.05, 0.08]);
    expect(rows[0]!.X_ds).toBe(0.3);
  });

  it("lists each frozen parameter with the iteration it was frozen at and its value after the step", () => {
    expect(frozenParameters([...its].reverse())).toEqual([
      { name: "K_R", iteration: 1, value: 0.024 },
      { name: "Z_sw", iteration: 2, value: 0.005 },
    ]);
  });

  it("finds nothing frozen in a PG run even where relevance fell below T_r", () => {
    expect(frozenParameters(its.map((it) => ({ ...it, frozenNow: [] })))).toEqual([]);
  });
});

describe("experiments (eqs. 3 and 4)", () => {
  it("sets the cumulative p^i against Lambda k per iteration", () => {
    const rows = experimentsRows(its, 2, 3);
    expect(rows.map((r) => r.pg)).toEqual([6, 12, 18, 24]);
    expect(rows.map((r) => r.used)).toEqual([6, 12, 16, 18]);
    expect(savedFraction(rows)).toBeCloseTo(0.25);
  });

  it("adds up the branches of a split campaign at each iteration", () => {
    const branch = [iteration({ iteration: 2, experiments: 4 }), iteration({ iteration: 3, experiments: 4 })];
    const rows = experimentsRows([...its, ...branch], 2, 3);
    expect(rows.map((r) => r.used)).toEqual([6, 12, 20, 26]);
    expect(savedFraction(rows)).toBeCloseTo(1 - 26 / 24);
  });

  it("saves nothing when every iteration used all parameters, and nothing with no iterations", () => {
    const pg = its.map((it) => ({ ...it, experiments: 6 }));
    expect(savedFraction(experimentsRows(pg, 2, 3))).toBe(0);
    expect(savedFraction([])).toBe(0);
  });
});

describe("branchFreezes", () => {
  const run = (id: number, parentId: number | null, splitIteration: number | null, frozen: Record<string, number>): RunSummary => ({
    id, parentId, label: id === 0 ? "PG" : `PGPR-${Object.keys(frozen).length}`, splitIteration, frozen, x0Fitness: null, x0FitnessSd: null, iterations: [],
  });
  const runs = [run(0, null, null, {}), run(1, 0, 14, { K_R: 0.024 }), run(2, 1, 18, { K_R: 0.024, Z_sw: 0.002 })];

  it("lists what each branch fixed beyond its parent, at the split iteration", () => {
    expect(branchFreezes(runs[0]!, runs)).toEqual([{ name: "K_R", iteration: 14, value: 0.024, branch: "PGPR-1" }]);
    expect(branchFreezes(runs[1]!, runs)).toEqual([{ name: "Z_sw", iteration: 18, value: 0.002, branch: "PGPR-2" }]);
    expect(branchFreezes(runs[2]!, runs)).toEqual([]);
  });
});
