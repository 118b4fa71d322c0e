/** Fig. 8: per iteration the mean fitness of its policies and the best fitness so far. */
import { mean, runningMax, sampleStd } from "./stats";
import type { IterationSummary } from "./types";

export interface CurvePoint {
  iteration: number;
  mean: number | null;
  best: number | null;
  bestSoFar: number | null;
}

export function learningCurve(iterations: readonly IterationSummary[]): CurvePoint[] {
  const sorted = [...iterations].sort((a, b) => a.iteration - b.iteration);
  const bestSoFar = runningMax(sorted.map((it) => it.bestFitness));
  return sorted.map((it, k) => ({
    iteration: it.iteration,
    mean: it.meanFitness,
    best: it.bestFitness,
    bestSoFar: bestSoFar[k] ?? null,
  }));
}

export interface BandPoint {
  iteration: number;
  /** Mean over the runs that reached this iteration. */
  mean: number;
  std: number;
  /** [mean - std, mean + std], the shape an area chart draws as a band. */
  band: [number, number];
  runs: number;
}

/**
 * Repeated runs of the same set-up overlaid as mean and standard-deviation band, per iteration,
 * over the runs that have a value there (runs of unequal length simply thin out at the end).
 */
export function meanStdBand(
  curves: readonly CurvePoint[][],
  key: "mean" | "bestSoFar",
): BandPoint[] {
  const byIteration = new Map<number, number[]>();
  for (const curve of curves) {
    for (const point of curve) {
      const value = point[key];
      if (value === null) continue;
      const bucket = byIteration.get(point.iteration) ?? [];
      bucket.push(value);
      byIteration.set(point.iteration, bucket);
    }
  }
  return [...byIteration.entries()]
    .sort(([a], [b]) => a - b)
    .map(([iteration, values]) => {
      const m = mean(values);
      const s = sampleStd(values);
      return { iteration, mean: m, std: s, band: [m - s, m + s], runs: values.length };
    });
}

/** Several named curves joined on the iteration axis: one row per iteration, one column per name. */
export function overlay<K extends string>(
  curves: readonly { name: string; points: readonly ({ iteration: number } & Record<K, number | null>)[] }[],
  key: K,
): Record<string, number | null>[] {
  const rows = new Map<number, Record<string, number | null>>();
  for (const { name, points } of curves) {
    for (const point of points) {
      const row = rows.get(point.iteration) ?? { iteration: point.iteration };
      row[name] = point[key];
      rows.set(point.iteration, row);
    }
  }
  return [...rows.entries()].sort(([a], [b]) => a - b).map(([, row]) => row);
}
