/**
 * A campaign's trials read against their parameters: F against one parameter's value (a
 * scatter), and every trial as a line across the learned parameters' axes and F (parallel
 * coordinates, each axis its parameter's box, F over the trials shown).
 */
import type { ScatterPoint } from "./rewalkCurve";
import type { TableTrial } from "./trialTable";

/** The trials with a fitness, at their value of `name`, split into walks and falls. */
export function parameterScatter(trials: readonly TableTrial[], name: string): { walked: ScatterPoint[]; fell: ScatterPoint[] } {
  const walked: ScatterPoint[] = [];
  const fell: ScatterPoint[] = [];
  for (const t of trials) {
    const at = t.values[name];
    if (t.fitness === null || at === undefined) continue;
    const falls = t.metrics?.fell ?? false;
    (falls ? fell : walked).push({ id: t.id, at, iteration: t.iteration, fitness: t.fitness, fell: falls });
  }
  return { walked, fell };
}

export interface Axis {
  name: string;
  lower: number;
  upper: number;
}

export interface ParallelLine {
  id: number;
  fitness: number;
  fell: boolean;
  /** Each parameter axis' position (0 = lower, 1 = upper; null without a value), then F's. */
  at: (number | null)[];
}

const position = (value: number, lower: number, upper: number) => (upper > lower ? (value - lower) / (upper - lower) : 0.5);

/** One line per trial with a fitness, lowest F first (so the best are drawn on top); F's range over them. */
export function parallelLines(trials: readonly TableTrial[], axes: readonly Axis[]): { lines: ParallelLine[]; fRange: [number, number] | null } {
  const scored = trials.filter((t) => t.fitness !== null);
  if (scored.length === 0) return { lines: [], fRange: null };
  const fs = scored.map((t) => t.fitness!);
  const fRange: [number, number] = [Math.min(...fs), Math.max(...fs)];
  const lines = scored
    .map((t) => ({
      id: t.id,
      fitness: t.fitness!,
      fell: t.metrics?.fell ?? false,
      at: [
        ...axes.map((a) => (t.values[a.name] === undefined ? null : position(t.values[a.name]!, a.lower, a.upper))),
        position(t.fitness!, fRange[0], fRange[1]),
      ],
    }))
    .sort((a, b) => a.fitness - b.fitness || a.id - b.id);
  return { lines, fRange };
}
