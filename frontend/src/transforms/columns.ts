/**
 * Chart rows as the columns a canvas chart (uPlot) draws: the iterations, then one column per
 * series, null where a row has no value to draw.
 */
import type { XPoint } from "./rewalkCurve";

export type Columns = [number[], ...(number | null)[][]];

/**
 * One column per key of `rows` (each with an `iteration`), in the rows' order; a missing or
 * non-finite value, or one `keep` rejects (R = 0 on a log axis), is null (a gap, not a point).
 */
export function columns<R extends { iteration: number }>(
  rows: readonly R[],
  keys: readonly (keyof R & string)[],
  keep: (value: number) => boolean = () => true,
): Columns {
  const value = (v: unknown) => (typeof v === "number" && Number.isFinite(v) && keep(v) ? v : null);
  return [rows.map((r) => r.iteration), ...keys.map((k) => rows.map((r) => value(r[k])))];
}

/** The re-walked curve's columns: iteration, F of X^i, its band's lower and upper edge, the policies' mean. */
export function curveColumns(points: readonly XPoint[]): Columns {
  return [
    points.map((p) => p.iteration),
    points.map((p) => p.x),
    points.map((p) => p.band?.[0] ?? null),
    points.map((p) => p.band?.[1] ?? null),
    points.map((p) => p.policyMean),
  ];
}

/** A chart's row: its `iteration`, a value per line's key, a [low, high] per band's key (read by key). */
export type ChartRow = object;

/**
 * Named rows as a chart's columns: the iterations, each band's low and high edge, then each
 * line; null where a row has no finite value (a gap).
 */
export function chartColumns(rows: readonly ChartRow[], bands: readonly string[], lines: readonly string[]): Columns {
  const at = (row: ChartRow, key: string): unknown => (row as Record<string, unknown>)[key];
  const finite = (v: unknown) => (typeof v === "number" && Number.isFinite(v) ? v : null);
  const edge = (v: unknown, side: 0 | 1) => (Array.isArray(v) ? finite(v[side]) : null);
  return [
    rows.map((r) => Number(at(r, "iteration"))),
    ...bands.flatMap((key) => [rows.map((r) => edge(at(r, key), 0)), rows.map((r) => edge(at(r, key), 1))]),
    ...lines.map((key) => rows.map((r) => finite(at(r, key)))),
  ];
}
