import { describe, expect, it } from "vitest";
import { iteration } from "./fixtures";
import { curveDomain, overlayRewalks, rewalkCurve, sessionsBand, trialScatter } from "./rewalkCurve";
import type { TrialPoint } from "./types";

const run = (x0: number | null, xs: (number | null)[], sd = 0.1) => ({
  x0Fitness: x0,
  x0FitnessSd: x0 === null ? null : sd,
  iterations: xs.map((x, k) =>
    iteration({ iteration: k + 1, meanFitness: 1 + k, xFitness: x, xFitnessSd: x === null ? null : sd }),
  ),
});

describe("rewalkCurve", () => {
  it("starts at X^0 and follows each iteration's re-walked X^i with a ± sd band", () => {
    const curve = rewalkCurve(run(1.5, [1.6, 1.8]));
    expect(curve.map((p) => p.iteration)).toEqual([0, 1, 2]);
    expect(curve.map((p) => p.x)).toEqual([1.5, 1.6, 1.8]);
    expect(curve[0]!.band![0]).toBeCloseTo(1.4);
    expect(curve[2]!.band![1]).toBeCloseTo(1.9);
    expect(curve.map((p) => p.policyMean)).toEqual([null, 1, 2]);
  });

  it("keeps iterations whose re-walks are not all in as gaps, and sorts by iteration", () => {
    const r = run(null, [1.6, null]);
    r.iterations.reverse();
    const curve = rewalkCurve(r);
    expect(curve.map((p) => [p.iteration, p.x, p.band])).toEqual([
      [0, null, null],
      [1, 1.6, [1.5, 1.7000000000000002]],
      [2, null, null],
    ]);
  });

  it("has only X^0 before the first iteration closes", () => {
    expect(rewalkCurve(run(2, []))).toEqual([{ iteration: 0, x: 2, sd: 0.1, band: [1.9, 2.1], policyMean: null }]);
  });
});

describe("trialScatter", () => {
  const trial = (id: number, it: number, k: number, fitness: number | null, fell = false, runKey = 0): TrialPoint => ({
    id, runKey, iteration: it, policyIndex: k, fitness, fell,
  });

  it("splits falls from walks, spreads each iteration's policies and drops unfinished or other runs' trials", () => {
    const { walked, fell } = trialScatter(
      [trial(1, 1, 0, 1.0), trial(2, 1, 1, 0.2, true), trial(3, 1, 2, 1.2), trial(4, 2, 0, null), trial(5, 2, 1, 1.5), trial(6, 1, 0, 9, false, 1)],
      0,
    );
    expect(walked.map((p) => p.id)).toEqual([1, 3, 5]);
    expect(fell.map((p) => [p.id, p.fitness])).toEqual([[2, 0.2]]);
    expect(walked.map((p) => p.at)).toEqual([0.75, 1.25, 2.25]);
    expect(fell[0]!.at).toBe(1);
  });
});

describe("sessionsBand", () => {
  it("gives the mean and sample sd of the sessions' re-walked X^i per iteration", () => {
    const curves = [run(1, [2, 3]), run(3, [4, 5]), run(5, [9, null])].map(rewalkCurve);
    const band = sessionsBand(curves);
    expect(band.map((b) => [b.iteration, b.sessions])).toEqual([[0, 3], [1, 3], [2, 2]]);
    expect(band[0]!.mean).toBeCloseTo(3);
    expect(band[0]!.sd).toBeCloseTo(2); // 1, 3, 5
    expect(band[0]!.band).toEqual([1, 5]);
    expect(band[1]!.sd).toBeCloseTo(Math.sqrt(13)); // 2, 4, 9
    expect(band[2]!.mean).toBeCloseTo(4); // 3, 5: the third has no X^2 yet
  });

  it("is empty without re-walks, and has sd 0 for a single session", () => {
    expect(sessionsBand([rewalkCurve(run(null, [null]))])).toEqual([]);
    expect(sessionsBand([rewalkCurve(run(2, []))])).toEqual([{ iteration: 0, mean: 2, sd: 0, band: [2, 2], sessions: 1 }]);
  });
});

describe("overlayRewalks", () => {
  it("joins curves on the iteration with an index key per series", () => {
    const rows = overlayRewalks([rewalkCurve(run(1, [2])), rewalkCurve(run(3, []))]);
    expect(rows).toHaveLength(2);
    expect(rows[0]).toMatchObject({ iteration: 0, s0: 1, s1: 3 });
    expect(rows[1]).toMatchObject({ iteration: 1, s0: 2 });
    expect(rows[1]!.s1).toBeUndefined();
    expect(rows[0]!.s1_band).toEqual([2.9, 3.1]);
  });
});

describe("curveDomain", () => {
  const curve = rewalkCurve(run(1.5, [1.6, 1.7], 0.05));
  it("covers the curve, its band, the policies' mean and every trial, padded by 5 %", () => {
    // the policies' means are 1 and 2 (run() above), the curve 1.45 to 1.75
    const [lo, hi] = curveDomain(curve, [{ fitness: 0.2 }, { fitness: 1.8 }])!;
    expect(lo).toBeCloseTo(0.2 - 0.09);
    expect(hi).toBeCloseTo(2 + 0.09);
  });

  it("zoomed, covers the curve only (a fall far below is clipped)", () => {
    const [lo, hi] = curveDomain(curve, [{ fitness: 0.2 }], { zoom: true })!;
    expect(lo).toBeCloseTo(1 - 0.05);
    expect(hi).toBeCloseTo(2 + 0.05);
  });

  it("is null with nothing to draw and pads a single value", () => {
    expect(curveDomain([], [])).toBeNull();
    expect(curveDomain([], [{ fitness: 2 }])).toEqual([1.9, 2.1]);
  });
});
