import { describe, expect, it } from "vitest";
import { iteration } from "./fixtures";
import { learningCurve, meanStdBand, overlay } from "./learningCurve";

describe("learningCurve", () => {
  it("keeps the best fitness so far as a running maximum, in iteration order", () => {
    const curve = learningCurve([
      iteration({ iteration: 2, meanFitness: 1.2, bestFitness: 1.5 }),
      iteration({ iteration: 0, meanFitness: 1.0, bestFitness: 1.6 }),
      iteration({ iteration: 1, meanFitness: 1.1, bestFitness: 1.4 }),
      iteration({ iteration: 3, meanFitness: 1.7, bestFitness: 1.9 }),
    ]);
    expect(curve.map((p) => p.iteration)).toEqual([0, 1, 2, 3]);
    expect(curve.map((p) => p.mean)).toEqual([1.0, 1.1, 1.2, 1.7]);
    expect(curve.map((p) => p.bestSoFar)).toEqual([1.6, 1.6, 1.6, 1.9]);
  });

  it("leaves an open iteration without results as null but carries the best so far", () => {
    const curve = learningCurve([
      iteration({ iteration: 0, meanFitness: 1, bestFitness: 2 }),
      iteration({ iteration: 1 }),
    ]);
    expect(curve[1]).toEqual({ iteration: 1, mean: null, best: null, bestSoFar: 2 });
  });
});

describe("meanStdBand", () => {
  it("gives the mean and the sample standard deviation of repeated runs per iteration", () => {
    const runs = [
      [1, 2],
      [3, 4],
      [5, 9],
    ].map((means) =>
      learningCurve(means.map((m, i) => iteration({ iteration: i, meanFitness: m, bestFitness: m }))),
    );
    const band = meanStdBand(runs, "mean");
    expect(band[0]!.mean).toBeCloseTo(3);
    expect(band[0]!.std).toBeCloseTo(2); // values 1, 3, 5
    expect(band[0]!.band[0]).toBeCloseTo(1);
    expect(band[0]!.band[1]).toBeCloseTo(5);
    expect(band[1]!.mean).toBeCloseTo(5);
    expect(band[1]!.std).toBeCloseTo(Math.sqrt(13)); // values 2, 4, 9
    expect(band.map((b) => b.runs)).toEqual([3, 3]);
  });

  it("averages over the runs that reached an iteration when lengths differ", () => {
    const long = learningCurve([0, 1, 2].map((i) => iteration({ iteration: i, meanFitness: i })));
    const short = learningCurve([iteration({ iteration: 0, meanFitness: 2 })]);
    const band = meanStdBand([long, short], "mean");
    expect(band.map((b) => [b.iteration, b.runs, b.mean])).toEqual([
      [0, 2, 1],
      [1, 1, 1],
      [2, 1, 2],
    ]);
    expect(band[2]!.std).toBe(0);
  });
});

describe("overlay", () => {
  it("joins curves on iteration with one column per curve", () => {
    const a = learningCurve([0, 1].map((i) => iteration({ iteration: i, meanFitness: i, bestFitness: i })));
    const b = learningCurve([iteration({ iteration: 1, meanFitness: 5, bestFitness: 5 })]);
    expect(overlay([{ name: "a", points: a }, { name: "b", points: b }], "bestSoFar")).toEqual([
      { iteration: 0, a: 0 },
      { iteration: 1, a: 1, b: 5 },
    ]);
  });
});
