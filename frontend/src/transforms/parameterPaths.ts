/** Each parameter's path X^i_j through the iterations, normalised to its box: 0 = lower, 1 = upper. */
import type { IterationSummary, ParameterBox } from "./types";

export function normalise(value: number, box: ParameterBox): number {
  return (value - box.lower) / (box.upper - box.lower);
}

export type PathRow = { iteration: number } & Record<string, number>;

/**
 * One row per centre X^i (labelled i): X^(i-1) before the first iteration shown, then X^i after
 * each iteration's step, so the path starts at the initial values and ends at the current ones.
 */
export function parameterPaths(
  boxes: readonly ParameterBox[],
  iterations: readonly IterationSummary[],
  { learnedOnly = true }: { learnedOnly?: boolean } = {},
): PathRow[] {
  const shown = boxes.filter((b) => b.learned || !learnedOnly);
  const row = (iteration: number, values: Record<string, number>): PathRow => {
    const out = { iteration } as PathRow;
    for (const box of shown) {
      const value = values[box.name];
      if (value !== undefined) out[box.name] = normalise(value, box);
    }
    return out;
  };
  const sorted = [...iterations].sort((a, b) => a.iteration - b.iteration);
  const first = sorted[0];
  if (!first) return [];
  return [row(first.iteration - 1, first.params), ...sorted.map((it) => row(it.iteration, it.paramsAfter))];
}
