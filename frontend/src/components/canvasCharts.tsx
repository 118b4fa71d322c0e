/**
 * The campaign page's charts, drawn on canvas (uPlot): the learning curve over every policy
 * trial, the experiments used, and the parameters' paths and relevances as small multiples. A
 * campaign of thousands of trials draws them in milliseconds, and a batch of live events
 * redraws only the charts whose data changed (memoised). Test hooks: each chart's box carries
 * what its last draw drew (`data-points`, `data-falls`, `data-x`, `data-band`).
 */
import { memo, useMemo, useRef, useState } from "react";
import { useNavigate } from "react-router-dom";
import type uPlot from "uplot";
import type { ExperimentsRow } from "../transforms/experiments";
import type { PathRow } from "../transforms/parameterPaths";
import { thresholdKey, type FrozenParameter, type RelevanceRow } from "../transforms/relevance";
import { columns, curveColumns } from "../transforms/columns";
import { curveDomain, type ScatterPoint, type XPoint } from "../transforms/rewalkCurve";
import { Figure, HEIGHT } from "./figure";
import { colour, fmt } from "./format";
import { IterationChart, type LineSpec } from "./iterationChart";
import { parameterColour } from "./palette";
import { chartTheme, onBackground, useColourScheme, type ChartTheme } from "./theme";
import { CURSOR, drawRule, iterationAxis, UPlot, valueAxis, type ChartOptions } from "./uplot";

const SMALL_HEIGHT = 130;
const DOT_R = 2.6;
const CROSS_R = 3.5;

/** The latest props, for a chart's scales and draw hooks (its options are made once). */
function useLatest<T>(value: T) {
  const ref = useRef(value);
  ref.current = value;
  return ref;
}

const shown = (v: number | null | undefined) => fmt(v ?? null);
const iterationValue = (_u: uPlot, v: number | null) => (v == null ? "–" : fmt(v, 0));

/** A line series of the hover legend. */
function line(label: string, stroke: string, more: Partial<uPlot.Series> = {}): uPlot.Series {
  return { label, stroke, width: 1.8, points: { show: false }, value: (_u, v) => shown(v), ...more };
}

const inside = (box: uPlot.BBox, x: number, y: number) =>
  x >= box.left && x <= box.left + box.width && y >= box.top && y <= box.top + box.height;

/** Every policy trial as a dot (a fall as a cross), behind the curve; how many of each it drew. */
function drawScatter(u: uPlot, walked: readonly ScatterPoint[], fell: readonly ScatterPoint[], theme: ChartTheme): [number, number] {
  const { ctx, bbox } = u;
  const px = devicePixelRatio;
  const r = DOT_R * px;
  const c = CROSS_R * px;
  /** Trace `mark` at every point inside the plot area (canvas pixels); how many it traced. */
  const trace = (points: readonly ScatterPoint[], mark: (x: number, y: number) => void): number => {
    let traced = 0;
    for (const p of points) {
      const x = u.valToPos(p.at, "x", true);
      const y = u.valToPos(p.fitness, "y", true);
      if (!inside(bbox, x, y)) continue;
      mark(x, y);
      traced++;
    }
    return traced;
  };
  ctx.save();
  ctx.beginPath();
  const dots = trace(walked, (x, y) => {
    ctx.moveTo(x + r, y);
    ctx.arc(x, y, r, 0, 2 * Math.PI);
  });
  ctx.fillStyle = theme.walk;
  ctx.fill();
  ctx.beginPath();
  const crosses = trace(fell, (x, y) => {
    ctx.moveTo(x - c, y - c);
    ctx.lineTo(x + c, y + c);
    ctx.moveTo(x - c, y + c);
    ctx.lineTo(x + c, y - c);
  });
  ctx.strokeStyle = theme.fall;
  ctx.lineWidth = 1.6 * px;
  ctx.stroke();
  ctx.restore();
  return [dots, crosses];
}

/** How far from a point (css px) a click still opens its trial. */
const REACH_PX = 8;

/** The scatter point nearest to a mouse event over the plot, within REACH_PX; null if none. */
function pointAt(u: uPlot, points: readonly ScatterPoint[], event: MouseEvent): ScatterPoint | null {
  const rect = u.over.getBoundingClientRect();
  const [x, y] = [event.clientX - rect.left, event.clientY - rect.top];
  let nearest: ScatterPoint | null = null;
  let reach = REACH_PX * REACH_PX;
  for (const p of points) {
    const d = (u.valToPos(p.at, "x") - x) ** 2 + (u.valToPos(p.fitness, "y") - y) ** 2;
    if (d <= reach) [nearest, reach] = [p, d];
  }
  return nearest;
}

interface ScatterView {
  walked: readonly ScatterPoint[];
  fell: readonly ScatterPoint[];
  theme: ChartTheme;
  open: (trialId: number) => void;
}

/**
 * The scatter's hooks: the trials drawn behind the lines (how many on the chart's box:
 * `data-points`, `data-falls`), the scales on the box after each draw (`data-scales`: x and y
 * min and max, so a test finds a point's pixel; `data-x-label`: what x is), and a click on a
 * point opens its trial.
 */
function scatterHooks(view: { current: ScatterView }): uPlot.Hooks.Arrays {
  const all = () => [...view.current.walked, ...view.current.fell];
  return {
    drawAxes: [
      (u) => {
        const [dots, crosses] = drawScatter(u, view.current.walked, view.current.fell, view.current.theme);
        const box = u.root.parentElement!;
        box.dataset.points = String(dots + crosses);
        box.dataset.falls = String(crosses);
        box.dataset.scales = JSON.stringify({ x: [u.scales.x!.min, u.scales.x!.max], y: [u.scales.y!.min, u.scales.y!.max] });
        box.dataset.xLabel = String(u.series[0]!.label); // which x these scales are of
      },
    ],
    ready: [
      (u) => {
        u.over.addEventListener("click", (event) => {
          const point = pointAt(u, all(), event);
          if (point) view.current.open(point.id);
        });
        u.over.addEventListener("mousemove", (event) => {
          const point = pointAt(u, all(), event);
          u.over.style.cursor = point ? "pointer" : "";
          u.over.title = point ? `trial #${point.id}: F = ${fmt(point.fitness)}${point.fell ? ", fell" : ""} (click to open)` : "";
        });
      },
    ],
  };
}

/** Opens a trial's page (its detail and playback). */
function useOpenTrial() {
  const navigate = useNavigate();
  return (trialId: number) => navigate(`/trials/${trialId}`);
}

/** The x range of the learning curve: its iterations with room for the scatter's spread. */
function spreadRange(points: readonly XPoint[]): [number, number] {
  const lo = Math.min(0, ...points.map((p) => p.iteration));
  const hi = Math.max(lo + 1, ...points.map((p) => p.iteration));
  return [lo - 0.5, hi + 0.5];
}

/**
 * The campaign's learning curve: F of X^i re-walked on held-out seeds (thick, with a ± sd band of
 * the re-walks), the mean of the iteration's policies (thin) and every finished policy trial
 * (grey dots; falls as red crosses), as Optuna's history plot draws its trials.
 */
export const RewalkCurveChart = memo(function RewalkCurveChart({
  points,
  walked,
  fell,
  rewalks,
}: {
  points: XPoint[];
  walked: ScatterPoint[];
  fell: ScatterPoint[];
  /** How many re-walks each X^i gets (the spec's `rewalks`). */
  rewalks: number;
}) {
  const [zoom, setZoom] = useState(false);
  const scheme = useColourScheme();
  const theme = useMemo(chartTheme, [scheme]);
  const open = useOpenTrial();
  const domain = useMemo(() => curveDomain(points, walked.concat(fell), { zoom }), [points, walked, fell, zoom]);
  const view = useLatest({ walked, fell, domain, xRange: spreadRange(points), theme, open });
  const options = useMemo<ChartOptions>(() => {
    const scatter = scatterHooks(view);
    return {
      cursor: CURSOR,
      scales: {
        x: { time: false, range: () => view.current.xRange },
        y: { range: (_u, lo, hi) => view.current.domain ?? [lo, hi] },
      },
      axes: [iterationAxis(), valueAxis()],
      series: [
        { label: "iteration", value: iterationValue },
        line("F of X^i (re-walked)", theme.x, { width: 2.5, points: { show: true, size: 6.4, fill: theme.x, stroke: theme.card, width: 1 } }),
        line("− sd", "transparent", { width: 0 }),
        line("+ sd", "transparent", { width: 0 }),
        line("policies' mean", theme.mean, { width: 1, spanGaps: true }),
      ],
      bands: [{ series: [3, 2], fill: theme.xBand }],
      hooks: {
        ...scatter,
        draw: [
          (u) => {
            const [its, x, lower, upper] = u.data as (number | null)[][];
            const drawn = its!.flatMap((it, k) => (x![k] != null && inside(u.bbox, u.valToPos(it!, "x", true), u.valToPos(x![k]!, "y", true)) ? [x![k]] : []));
            const box = u.root.parentElement!;
            box.dataset.x = JSON.stringify(drawn);
            box.dataset.band = String(its!.filter((_, k) => lower![k] != null && upper![k] != null).length);
          },
        ],
      },
    };
  }, [view, theme]);
  // New columns whenever the trials or the domain change too: setData rescales and redraws them.
  const data = useMemo(() => curveColumns(points) as uPlot.AlignedData, [points, walked, fell, domain]);
  return (
    <Figure title="Learning curve" testId="x-curve"
      note={
        <>
          {rewalks > 0
            ? `thick: F of X^i re-walked ${rewalks}× on held-out seeds, band ± sd of those walks; `
            : "no re-walks (a real robot): "}
          thin: mean of iteration i's policies; dots: each of the {walked.length + fell.length} policy trials (× fell; click one to open it).{" "}
          <label className="inline-check">
            <input type="checkbox" checked={zoom} onChange={(e) => setZoom(e.target.checked)} /> zoom to the curve
          </label>
        </>
      }>
      <UPlot options={options} data={data} height={HEIGHT} testId="x-plot" />
    </Figure>
  );
});

/**
 * The policy trials of a campaign as F against one parameter's value (a fall as a cross), over
 * that parameter's box; a click on a point opens its trial.
 */
export const ParameterScatterChart = memo(function ParameterScatterChart({
  name,
  walked,
  fell,
  range,
}: {
  name: string;
  /** Each trial at its value of `name` (`at`) and its F. */
  walked: ScatterPoint[];
  fell: ScatterPoint[];
  /** The parameter's box [lower, upper]. */
  range: [number, number];
}) {
  const scheme = useColourScheme();
  const theme = useMemo(chartTheme, [scheme]);
  const open = useOpenTrial();
  const domain = useMemo(() => curveDomain([], walked.concat(fell)), [walked, fell]);
  const view = useLatest({ walked, fell, domain, range, theme, open });
  const options = useMemo<ChartOptions>(() => ({
    cursor: { ...CURSOR, points: { show: false } },
    legend: { show: false },
    scales: {
      x: { time: false, range: () => view.current.range },
      y: { range: (_u, lo, hi) => view.current.domain ?? [lo ?? 0, hi ?? 1] },
    },
    axes: [{ ...valueAxis(), label: name, labelSize: 18, size: 40 }, valueAxis()],
    series: [{ label: name }, { label: "F", stroke: "transparent", points: { show: false } }],
    hooks: scatterHooks(view),
  }), [view, name, theme]);
  // Two x values (the box's ends) and no line: the trials are drawn by the scatter's hook.
  const data = useMemo(() => [[...range], [null, null]] as unknown as uPlot.AlignedData, [range, walked, fell, domain]);
  return (
    <Figure title={`F against ${name}`} testId="parameter-scatter" swatch={onBackground(parameterColour(name), theme)}
      note={`each of the ${walked.length + fell.length} policy trials shown (× fell) at its value of ${name}, over its box; click a point to open its trial`}>
      <UPlot options={options} data={data} height={HEIGHT} testId="scatter-plot" />
    </Figure>
  );
});

/** Cumulative experiments used against PG's Lambda k per iteration (eqs. 3 and 4). */
export const ExperimentsChart = memo(function ExperimentsChart({ rows, usedName }: { rows: ExperimentsRow[]; usedName: string }) {
  const scheme = useColourScheme();
  const lines = useMemo<LineSpec[]>(() => [
    { key: "used", label: usedName, stroke: colour(2), dots: 4 },
    { key: "pg", label: "PG (eq. 3)", stroke: chartTheme().rule, width: 1, dash: [5, 4] },
  ], [usedName, scheme]);
  return (
    <IterationChart title="Experiments used" note="cumulative; PG needs Λ·k per iteration (eq. 3), PGPR Λ·|J^i| (eq. 4)"
      rows={rows} lines={lines} format={whole} />
  );
});
const whole = (v: number) => fmt(v, 0);

/** One small chart of a parameter's series (its path, or its relevance on a log axis). */
const SmallChart = memo(function SmallChart({
  name,
  data,
  log,
  marks,
}: {
  name: string;
  data: uPlot.AlignedData;
  /**
   * A log y axis over this range, with a dashed threshold: a constant T_r as a rule, or (data's
   * third column) the threshold of each iteration; none: 0 to 1.
   */
  log?: { range: [number, number]; threshold: number };
  /** Iterations marked by a vertical (where the parameter froze). */
  marks: number[];
}) {
  const scheme = useColourScheme();
  const view = useLatest({ log, marks });
  const options = useMemo<ChartOptions>(() => {
    const theme = chartTheme();
    const stroke = onBackground(parameterColour(name), theme);
    return {
      cursor: CURSOR,
      legend: { show: false },
      scales: {
        x: { time: false },
        y: log ? { distr: 3, log: 10, range: () => view.current.log!.range } : { range: [0, 1] },
      },
      axes: [iterationAxis(true), valueAxis(true, log ? undefined : (v) => fmt(v, 1))],
      series: [
        {},
        line(name, stroke, log ? { width: 1, points: { show: true, size: 3, fill: stroke } } : { spanGaps: true }),
        ...(data.length > 2 ? [line("threshold", theme.fall, { width: 1, dash: [6, 3], spanGaps: true })] : []),
      ],
      hooks: {
        draw: [
          (u) => {
            const { log: scale, marks: at } = view.current;
            if (scale && scale.threshold > 0) drawRule(u, scale.threshold, "y", theme.fall, [6, 3]);
            for (const iteration of at) drawRule(u, iteration, "x", theme.muted, [2, 3]);
          },
        ],
      },
    };
  }, [name, log === undefined, data.length, view, scheme]);
  return <UPlot options={options} data={data} height={SMALL_HEIGHT} />;
});

/** Each learned parameter's path X^i_j normalised to its box (0 = lower, 1 = upper): one small chart each. */
export const ParameterPathMultiples = memo(function ParameterPathMultiples({ rows, names }: { rows: PathRow[]; names: string[] }) {
  const data = useMemo(() => names.map((name) => columns(rows, [name]) as uPlot.AlignedData), [rows, names]);
  return (
    <section className="card">
      <h2>Parameter paths</h2>
      <p className="muted">X<sup>i</sup><sub>j</sub> normalised to each parameter's range: 0 = lower, 1 = upper bound; one chart per learned parameter.</p>
      <div className="multiples" data-testid="parameter-paths">
        {names.map((name, k) => (
          <Figure key={name} title={name} small swatch={parameterColour(name)} testId={`path-${name}`}>
            <SmallChart name={name} data={data[k]!} marks={NO_MARKS} />
          </Figure>
        ))}
      </div>
    </section>
  );
});
const NO_MARKS: number[] = [];

/**
 * R^i(j) against T_r per parameter, one small log-scale chart each on a shared axis (so they
 * compare), with a vertical mark where the parameter froze (or a split fixed it).
 */
export const RelevanceMultiples = memo(function RelevanceMultiples({
  rows,
  names,
  threshold,
  frozen,
}: {
  rows: RelevanceRow[];
  names: string[];
  threshold: number;
  frozen: FrozenParameter[];
}) {
  // A log axis spans R from early, large gradients down to the threshold; R = 0 (no estimate yet) is
  // left out. Reports that carry each iteration's threshold draw it as a series (a null-quantile
  // threshold moves); older ones draw the spec's constant T_r.
  const perIteration = rows.some((row) => names.some((name) => thresholdKey(name) in row));
  const { data, log } = useMemo(() => {
    const data = names.map(
      (name) => columns(rows, perIteration ? [name, thresholdKey(name)] : [name], (v) => v > 0) as uPlot.AlignedData,
    );
    const values = data.flatMap((d) => d.slice(1).flatMap((s) => (s as (number | null)[]).filter((v): v is number => v !== null)));
    const constant = perIteration ? 0 : threshold;
    const low = Math.min(constant > 0 ? constant : Infinity, ...values) / 2;
    const high = Math.max(constant, ...values) * 1.5;
    const range: [number, number] = [Number.isFinite(low) && low > 0 ? low : 1e-3, Number.isFinite(high) && high > 0 ? high : 1];
    return { data, log: { range, threshold: constant } };
  }, [rows, names, threshold, perIteration]);
  return (
    <section className="card">
      <h2>Relevance R<sup>i</sup>(j)</h2>
      <p className="muted">
        Log scale, one axis for all; red dashes: {perIteration ? "the relevance rule's threshold at each iteration" : <>the threshold T<sub>r</sub> = {threshold}</>}; a grey vertical: the iteration the parameter froze (or a split fixed it).
      </p>
      {rows.length === 0 ? (
        <p className="muted">No relevance estimate yet.</p>
      ) : (
        <div className="multiples" data-testid="relevance">
          {names.map((name, k) => {
            const marks = frozen.filter((f) => f.name === name);
            return (
              <Figure key={name} title={name} small swatch={parameterColour(name)} testId={`relevance-${name}`}
                note={marks.map((f) => (f.branch ? `→ ${f.branch} at ${f.iteration}` : `frozen at ${f.iteration} = ${fmt(f.value)}`)).join("; ") || undefined}>
                <SmallChart name={name} data={data[k]!} log={log} marks={marks.map((f) => f.iteration)} />
              </Figure>
            );
          })}
        </div>
      )}
    </section>
  );
});
