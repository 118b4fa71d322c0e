/**
 * The one frame of the charts over iterations (uPlot, canvas): a Figure, the iteration and value
 * axes, the hover legend (each series' value at the iteration under the cursor, a band's
 * "low – high"), lines, ± bands and marked points. Bands are drawn as SVG paths beneath the
 * canvas and marked points as SVG circles above it, both placed by the chart's scales after
 * every draw, and they carry test hooks (`data-testid`, and the values a marked point stands for).
 */
import { memo, useMemo, useRef, type ReactNode } from "react";
import type uPlot from "uplot";
import { chartColumns, type ChartRow } from "../transforms/columns";
import { Figure, HEIGHT, tick } from "./figure";
import { fmt } from "./format";
import { useColourScheme } from "./theme";
import { CURSOR, iterationAxis, UPlot, valueAxis, type ChartOptions } from "./uplot";

export interface LineSpec {
  key: string;
  label: string;
  stroke: string;
  width?: number;
  dash?: number[];
  /** Draw a dot of this diameter (px) at each value. */
  dots?: number;
  /** Join across missing values (a run that has no value at an iteration). */
  spanGaps?: boolean;
}

export interface BandSpec {
  /** A row's [low, high] under this key. */
  key: string;
  label: string;
  fill: string;
  testId?: string;
  /** Written as the path's `data-series` (which series the band belongs to). */
  series?: string;
}

/** Points of a line drawn as SVG circles that carry the values they stand for (`data-*`). */
export interface MarkSpec {
  key: string;
  fill: string;
  testId: string;
  /** The `data-*` attributes of the mark of a row. */
  attributes: (row: Record<string, unknown>) => Record<string, string>;
}

const SVG = "http://www.w3.org/2000/svg";
const MARK_R = 3;
const iterationValue = (_u: uPlot, v: number | null) => (v == null ? "–" : fmt(v, 0));

/** The chart's own SVG layer in `parent` (uPlot's under or over element), emptied for a redraw. */
function layer(parent: HTMLElement): SVGSVGElement {
  let svg = parent.querySelector<SVGSVGElement>(":scope > svg.chart-layer");
  if (!svg) {
    svg = document.createElementNS(SVG, "svg");
    svg.classList.add("chart-layer");
    parent.append(svg);
  }
  svg.replaceChildren();
  return svg;
}

function svgElement(name: string, attributes: Record<string, string>): SVGElement {
  const element = document.createElementNS(SVG, name);
  for (const [key, value] of Object.entries(attributes)) element.setAttribute(key, value);
  return element;
}

/** The band between two columns as one path: a closed shape per run of iterations that have both edges. */
function bandPath(u: uPlot, xs: readonly number[], low: readonly (number | null)[], high: readonly (number | null)[]): string {
  const runs: number[][] = [[]];
  xs.forEach((_, k) => {
    if (low[k] != null && high[k] != null) runs.at(-1)!.push(k);
    else if (runs.at(-1)!.length > 0) runs.push([]);
  });
  const at = (k: number, v: number) => `${u.valToPos(xs[k]!, "x").toFixed(1)},${u.valToPos(v, "y").toFixed(1)}`;
  return runs
    .filter((run) => run.length > 0)
    .map((run) => `M${run.map((k) => at(k, high[k]!)).join("L")}L${[...run].reverse().map((k) => at(k, low[k]!)).join("L")}Z`)
    .join("");
}

interface Layout {
  bands: BandSpec[];
  lines: LineSpec[];
  marks: MarkSpec[];
}

/** The rows each chart's columns were made of (a mark's attributes come from its row). */
const rowsOf = new WeakMap<uPlot.AlignedData, ChartRow[]>();

/** Bands beneath the canvas, marks above it: redrawn with the chart. */
function drawLayers(u: uPlot, { bands, lines, marks }: Layout) {
  const rows = rowsOf.get(u.data) ?? [];
  const xs = u.data[0] as number[];
  const under = layer(u.under);
  bands.forEach((band, b) => {
    if (!u.series[1 + 2 * b]!.show) return; // switched off in the legend
    const [low, high] = [u.data[1 + 2 * b], u.data[2 + 2 * b]] as (number | null)[][];
    const attributes: Record<string, string> = { d: bandPath(u, xs, low!, high!), fill: band.fill, stroke: "none" };
    if (band.testId) attributes["data-testid"] = band.testId;
    if (band.series) attributes["data-series"] = band.series;
    under.append(svgElement("path", attributes));
  });
  const over = layer(u.over);
  for (const mark of marks) {
    const index = 1 + 2 * bands.length + lines.findIndex((l) => l.key === mark.key);
    if (!u.series[index]!.show) continue;
    const column = u.data[index] as (number | null)[];
    rows.forEach((row, k) => {
      const value = column[k];
      if (value == null) return;
      over.append(svgElement("circle", {
        cx: u.valToPos(xs[k]!, "x").toFixed(1), cy: u.valToPos(value, "y").toFixed(1), r: String(MARK_R), fill: mark.fill,
        "data-testid": mark.testId, ...mark.attributes(row as Record<string, unknown>),
      }));
    });
  }
}

/** A chart of named series over the iterations of `rows` (one row per iteration). */
export const IterationChart = memo(function IterationChart({
  title,
  note,
  testId,
  rows,
  lines,
  bands = NONE,
  marks = NONE,
  format = tick,
}: {
  title: string;
  note?: ReactNode;
  testId?: string;
  rows: ChartRow[];
  lines: LineSpec[];
  bands?: BandSpec[];
  marks?: MarkSpec[];
  /** The value axis' ticks and the legend's values. */
  format?: (value: number) => string;
}) {
  const latest = useRef<Layout>({ bands, lines, marks });
  latest.current = { bands, lines, marks };
  // Made again only when the series change (names, colours), not with their values.
  const shape = JSON.stringify([lines, bands, marks.map((m) => [m.key, m.fill, m.testId])]);
  const scheme = useColourScheme(); // the axes' colours
  const options = useMemo<ChartOptions>(() => {
    const shown = (v: number | null | undefined) => (v == null ? "–" : format(v));
    const hidden = { stroke: "transparent", width: 0, points: { show: false } };
    return {
      cursor: CURSOR,
      scales: { x: { time: false } },
      axes: [iterationAxis(), valueAxis(false, format)],
      series: [
        { label: "iteration", value: iterationValue },
        ...bands.flatMap((band, b): uPlot.Series[] => [
          {
            ...hidden, label: band.label,
            value: (u, _v, _s, idx) => {
              const [low, high] = [u.data[1 + 2 * b]?.[idx ?? -1], u.data[2 + 2 * b]?.[idx ?? -1]];
              return low == null || high == null ? "–" : `${shown(low)} – ${shown(high)}`;
            },
          },
          { ...hidden, label: `${band.label} (high)`, class: "u-unlisted" },
        ]),
        ...lines.map((l): uPlot.Series => ({
          label: l.label,
          stroke: l.stroke,
          width: l.width ?? 2,
          dash: l.dash,
          spanGaps: l.spanGaps,
          points: l.dots ? { show: true, size: l.dots, fill: l.stroke } : { show: false },
          value: (_u, v) => shown(v),
        })),
      ],
      hooks: { draw: [(u) => drawLayers(u, latest.current)] },
    };
  }, [shape, format, scheme]);
  const data = useMemo(() => {
    const columns = chartColumns(rows, bands.map((b) => b.key), lines.map((l) => l.key)) as uPlot.AlignedData;
    rowsOf.set(columns, rows);
    return columns;
  }, [rows, shape]);
  return (
    <Figure title={title} note={note} testId={testId}>
      <UPlot options={options} data={data} height={HEIGHT} />
    </Figure>
  );
});
const NONE: never[] = [];
