import { describe, expect, it } from "vitest";
import { chartColumns, columns, curveColumns } from "./columns";
import { rewalkCurve } from "./rewalkCurve";

describe("columns", () => {
  it("gives the iterations and one column per key, null where a row has no finite value", () => {
    const rows = [
      { iteration: 1, a: 0.5, b: 2 },
      { iteration: 2, a: Number.NaN },
      { iteration: 3, a: 0.7, b: 3 },
    ];
    expect(columns(rows, ["a", "b"])).toEqual([[1, 2, 3], [0.5, null, 0.7], [2, null, 3]]);
  });

  it("leaves out the values `keep` rejects (R = 0 on a log axis)", () => {
    const rows = [{ iteration: 1, r: 0 }, { iteration: 2, r: 0.02 }];
    expect(columns(rows, ["r"], (v) => v > 0)).toEqual([[1, 2], [null, 0.02]]);
  });
});

describe("curveColumns", () => {
  it("splits the re-walked curve into F of X^i, its band's edges and the policies' mean", () => {
    const points = rewalkCurve({
      x0Fitness: 1,
      x0FitnessSd: 0.1,
      iterations: [
        { iteration: 1, meanFitness: 0.9, bestFitness: 1.2, experiments: 2, params: {}, paramsAfter: {}, relevance: {}, threshold: {}, relevant: [], frozenNow: [], xFitness: 1.5, xFitnessSd: null },
      ],
    });
    expect(curveColumns(points)).toEqual([[0, 1], [1, 1.5], [0.9, null], [1.1, null], [null, 0.9]]);
  });
});

describe("chartColumns", () => {
  it("gives the iterations, each band's low and high edge, then each line, null for a gap", () => {
    const rows = [
      { iteration: 0, s0: 1, s0_band: [0.9, 1.1] as const },
      { iteration: 1, s0: Number.NaN, s0_band: null },
      { iteration: 2, s1: 2 },
    ];
    expect(chartColumns(rows, ["s0_band"], ["s0", "s1"])).toEqual([
      [0, 1, 2],
      [0.9, null, null],
      [1.1, null, null],
      [1, null, null],
      [null, null, 2],
    ]);
  });
});
