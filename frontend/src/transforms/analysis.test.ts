import { describe, expect, it } from "vitest";
import { parallelLines, parameterScatter } from "./analysis";
import type { TableTrial } from "./trialTable";

const trial = (id: number, fitness: number | null, values: Record<string, number>, fell = false): TableTrial => ({
  id, iteration: 1, policy_index: id, status: fitness === null ? "queued" : "succeeded", fitness, values, metrics: fitness === null ? null : { fell, d_re_m: 1 },
});

describe("parameterScatter", () => {
  it("places each scored trial at its value, falls apart, unscored left out", () => {
    const { walked, fell } = parameterScatter([trial(1, 0.5, { a: 2 }), trial(2, 0.1, { a: 3 }, true), trial(3, null, { a: 4 })], "a");
    expect(walked).toEqual([{ id: 1, at: 2, iteration: 1, fitness: 0.5, fell: false }]);
    expect(fell.map((p) => [p.id, p.at])).toEqual([[2, 3]]);
  });
});

describe("parallelLines", () => {
  it("normalises each axis to its box and F to the trials' range, best last", () => {
    const axes = [{ name: "a", lower: 0, upper: 4 }, { name: "b", lower: 1, upper: 1 }];
    const { lines, fRange } = parallelLines([trial(1, 0.9, { a: 1, b: 1 }), trial(2, 0.1, { a: 4 }), trial(3, null, { a: 0 })], axes);
    expect(fRange).toEqual([0.1, 0.9]);
    expect(lines.map((l) => l.id)).toEqual([2, 1]);
    expect(lines[0]!.at).toEqual([1, null, 0]);
    expect(lines[1]!.at).toEqual([0.25, 0.5, 1]);
  });
  it("has no lines and no range without a scored trial", () => {
    expect(parallelLines([trial(1, null, {})], [])).toEqual({ lines: [], fRange: null });
  });
});
