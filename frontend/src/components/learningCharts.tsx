/**
 * The learning charts a scientist reads (issue 11): F of X^i re-walked with its band over the
 * policy trials' scatter, campaigns' and sessions' re-walked curves, and the parameters' paths and
 * relevances as small multiples (one chart per parameter, in its colour from ./palette).
 */
import {
  Area,
  CartesianGrid,
  ComposedChart,
  Legend,
  Line,
  LineChart,
  ReferenceLine,
  Scatter,
  Tooltip,
  XAxis,
  YAxis,
} from "recharts";
import type { FrozenParameter } from "../transforms/relevance";
import { memo, useMemo, useState } from "react";
import { curveDomain, type ScatterPoint, type SessionsPoint, type XPoint } from "../transforms/rewalkCurve";
import { Frame, iterationAxis, tick, tooltipNumber } from "./charts";
import { colour, fmt } from "./format";
import { parameterColour } from "./palette";

const X_COLOUR = "#0072B2";
const MEAN_COLOUR = "#E69F00";
const WALK_COLOUR = "#9ca3af";
const SESSION_COLOUR = "#6b7280";
const FALL_COLOUR = "#dc2626";
const SMALL_HEIGHT = 130;

interface DotProps {
  cx?: number | null;
  cy?: number | null;
  index?: number;
  payload?: Record<string, unknown>;
}

export const plural = (n: number, word: string) => `${n} ${word}${n === 1 ? "" : "s"}`;

const integerTicks = (from: number, to: number) => Array.from({ length: Math.max(0, to - from + 1) }, (_, k) => from + k);

/** The iterations' x axis with room for the scatter's spread around the first and last. */
function spreadAxis(points: readonly { iteration: number }[]) {
  const its = points.map((p) => p.iteration);
  const lo = Math.min(0, ...its);
  const hi = Math.max(lo + 1, ...its);
  const every = Math.ceil((hi - lo + 1) / 20);
  return (
    <XAxis dataKey="iteration" type="number" domain={[lo - 0.5, hi + 0.5]} allowDecimals={false}
      ticks={integerTicks(lo, hi).filter((i) => (i - lo) % every === 0)}
      label={{ value: "iteration", position: "insideBottomRight", offset: -4 }} />
  );
}

/**
 * The campaign's learning curve: F of X^i re-walked on held-out seeds (thick, with a ± sd band of
 * the re-walks), the mean of the iteration's policies (thin) and every finished policy trial
 * (grey dots; falls as red crosses), as Optuna's history plot draws its trials.
 */
/** One policy trial of the scatter: a dot, or a cross when it fell (stable components: a new
 * shape function each render would remount thousands of points). */
function trialMark(props: unknown, fellDown: boolean) {
  const { cx, cy, payload } = props as DotProps;
  if (cx == null || cy == null) return <g />;
  const data = { "data-testid": "trial-point", "data-trial-id": String(payload?.id), "data-fell": String(fellDown) };
  return fellDown ? (
    <path d={`M${cx - 3.5},${cy - 3.5}L${cx + 3.5},${cy + 3.5}M${cx - 3.5},${cy + 3.5}L${cx + 3.5},${cy - 3.5}`} stroke={FALL_COLOUR} strokeWidth={1.6} {...data} />
  ) : (
    <circle cx={cx} cy={cy} r={2.6} fill={WALK_COLOUR} fillOpacity={0.75} {...data} />
  );
}
const WalkMark = (props: unknown) => trialMark(props, false);
const FallMark = (props: unknown) => trialMark(props, true);

const place = (list: ScatterPoint[]) => list.map((p) => ({ ...p, trialIteration: p.iteration, iteration: p.at }));

export const RewalkCurveChart = memo(function RewalkCurveChart({
  points,
  walked,
  fell,
  rewalks,
  trials = walked.length + fell.length,
}: {
  points: XPoint[];
  walked: ScatterPoint[];
  fell: ScatterPoint[];
  /** How many re-walks each X^i gets (the spec's `rewalks`). */
  rewalks: number;
  /** How many policy trials there are, when fewer are drawn (thinned). */
  trials?: number;
}) {
  const [zoom, setZoom] = useState(false);
  const drawn = walked.length + fell.length;
  const domain = useMemo(() => curveDomain(points, [...walked, ...fell], { zoom }), [points, walked, fell, zoom]);
  const placedWalks = useMemo(() => place(walked), [walked]);
  const placedFalls = useMemo(() => place(fell), [fell]);
  const xDot = (props: unknown) => {
    const { cx, cy, index, payload } = props as DotProps;
    const point = payload as XPoint | undefined;
    if (cx == null || cy == null || !point || point.x === null) return <g key={`x-${index}`} />;
    return (
      <circle key={`x-${index}`} cx={cx} cy={cy} r={3.2} fill={X_COLOUR} stroke="#fff" strokeWidth={1}
        data-testid="x-point" data-iteration={point.iteration} data-value={point.x} data-sd={point.sd ?? ""} />
    );
  };
  return (
    <Frame title="Learning curve" testId="x-curve"
      note={
        <>
          {rewalks > 0
            ? `thick: F of X^i re-walked ${rewalks}× on held-out seeds, band ± sd of those walks; `
            : "no re-walks (a real robot): "}
          thin: mean of iteration i's policies; dots: {drawn < trials ? `${drawn} of the ${trials} policy trials (each iteration's best, worst and ranks between)` : "each policy trial"} (× fell).{" "}
          <label className="inline-check">
            <input type="checkbox" checked={zoom} onChange={(e) => setZoom(e.target.checked)} /> zoom to the curve
          </label>
        </>
      }>
      <ComposedChart data={points} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {spreadAxis(points)}
        <YAxis type="number" domain={domain ?? ["auto", "auto"]} allowDataOverflow tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${fmt(Number(i), 0)}`} />
        <Legend />
        <Scatter name="policy trials" data={placedWalks} dataKey="fitness" fill={WALK_COLOUR} shape={WalkMark} isAnimationActive={false} tooltipType="none" />
        <Scatter name="fell" data={placedFalls} dataKey="fitness" fill={FALL_COLOUR} legendType="cross" shape={FallMark} isAnimationActive={false} tooltipType="none" />
        <Area dataKey="band" name="± sd of the re-walks" stroke="none" fill={X_COLOUR} fillOpacity={0.18} isAnimationActive={false} data-testid="x-band" />
        <Line dataKey="policyMean" name="policies' mean" stroke={MEAN_COLOUR} strokeWidth={1} dot={false} isAnimationActive={false} connectNulls />
        <Line dataKey="x" name="F of X^i (re-walked)" stroke={X_COLOUR} strokeWidth={2.5} dot={xDot} isAnimationActive={false} />
      </ComposedChart>
    </Frame>
  );
});

/** Campaigns' re-walked curves overlaid, each with its own ± sd band (rows from overlayRewalks). */
export function RewalkOverlayChart({
  title,
  note,
  rows,
  names,
}: {
  title: string;
  note?: string;
  rows: Record<string, number | [number, number] | null>[];
  names: string[];
}) {
  return (
    <Frame title={title} note={note} testId="compare-x-curve">
      <ComposedChart data={rows} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={["auto", "auto"]} tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        {names.map((name, k) => (
          <Area key={`band-${name}`} dataKey={`s${k}_band`} name={`${name} ± sd`} legendType="none" stroke="none" fill={colour(k)}
            fillOpacity={0.15} isAnimationActive={false} data-testid="compare-x-band" data-series={name} />
        ))}
        {names.map((name, k) => (
          <Line key={name} dataKey={`s${k}`} name={name} stroke={colour(k)} strokeWidth={2} dot={{ r: 2 }} isAnimationActive={false} />
        ))}
      </ComposedChart>
    </Frame>
  );
}

/**
 * A study's sessions: the mean ± sd across sessions of F of X^i per iteration (the band), each
 * session's own re-walked curve thin beneath (rows from overlayRewalks, keys s0, s1, ...).
 */
export function SessionsChart({
  band,
  rows,
  names,
  testId = "sessions-curve",
  title = "Sessions: F of X^i re-walked",
}: {
  testId?: string;
  title?: string;
  band: SessionsPoint[];
  rows: Record<string, number | [number, number] | null>[];
  names: string[];
}) {
  const data = band.map((b) => ({ ...rows.find((r) => r.iteration === b.iteration), iteration: b.iteration, mean: b.mean, sd: b.sd, band: b.band, sessions: b.sessions }));
  const meanDot = (props: unknown) => {
    const { cx, cy, index, payload } = props as DotProps;
    if (cx == null || cy == null || !payload) return <g key={`m-${index}`} />;
    return (
      <circle key={`m-${index}`} cx={cx} cy={cy} r={3} fill={X_COLOUR} data-testid="sessions-mean-point"
        data-iteration={String(payload.iteration)} data-mean={String(payload.mean)} data-sd={String(payload.sd)} data-sessions={String(payload.sessions)} />
    );
  };
  return (
    <Frame title={title} testId={testId}
      note={`mean ± sd across ${plural(Math.max(0, ...band.map((b) => b.sessions)), "session")} per iteration (sample sd); grey: each session`}>
      <ComposedChart data={data} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={["auto", "auto"]} tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        <Area dataKey="band" name="± sd across sessions" stroke="none" fill={X_COLOUR} fillOpacity={0.2} isAnimationActive={false} data-testid="sessions-band" />
        {names.map((name, k) => (
          <Line key={name} dataKey={`s${k}`} name={k === 0 ? "each session" : name} stroke={SESSION_COLOUR} strokeWidth={1.2} dot={false}
            legendType={k === 0 ? "plainline" : "none"} isAnimationActive={false} connectNulls />
        ))}
        <Line dataKey="mean" name="mean of the sessions" stroke={X_COLOUR} strokeWidth={2.5} dot={meanDot} isAnimationActive={false} />
      </ComposedChart>
    </Frame>
  );
}

const smallAxes = (
  <>
    <XAxis dataKey="iteration" type="number" domain={["dataMin", "dataMax"]} allowDecimals={false} tick={{ fontSize: 10 }} height={18} />
  </>
);

/** Each learned parameter's path X^i_j normalised to its box (0 = lower, 1 = upper): one small chart each. */
export function ParameterPathMultiples({ rows, names }: { rows: Record<string, number>[]; names: string[] }) {
  return (
    <section className="card">
      <h2>Parameter paths</h2>
      <p className="muted">X<sup>i</sup><sub>j</sub> normalised to each parameter's range: 0 = lower, 1 = upper bound; one chart per learned parameter.</p>
      <div className="multiples" data-testid="parameter-paths">
        {names.map((name) => (
          <Frame key={name} title={name} small height={SMALL_HEIGHT} swatch={parameterColour(name)} testId={`path-${name}`}>
            <LineChart data={rows} margin={{ top: 4, right: 8, bottom: 0, left: -24 }}>
              <CartesianGrid strokeDasharray="3 3" />
              {smallAxes}
              <YAxis domain={[0, 1]} ticks={[0, 0.5, 1]} tick={{ fontSize: 10 }} tickFormatter={(v: number) => fmt(v, 1)} />
              <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `X^${i}`} />
              <Line dataKey={name} stroke={parameterColour(name)} strokeWidth={1.8} dot={false} isAnimationActive={false} connectNulls />
            </LineChart>
          </Frame>
        ))}
      </div>
    </section>
  );
}

/**
 * R^i(j) against T_r per parameter, one small log-scale chart each on a shared axis (so they
 * compare), with a vertical mark where the parameter froze (or a split fixed it).
 */
export function RelevanceMultiples({
  rows,
  names,
  threshold,
  frozen,
}: {
  rows: Record<string, number>[];
  names: string[];
  threshold: number;
  frozen: FrozenParameter[];
}) {
  // A log axis spans R from early, large gradients down to T_r; R = 0 (no estimate yet) is left out.
  const positive = rows.map((row) =>
    Object.fromEntries(Object.entries(row).map(([k, v]) => [k, k === "iteration" || v > 0 ? v : null])),
  );
  const values = positive.flatMap((row) => names.map((n) => row[n]).filter((v): v is number => typeof v === "number"));
  const low = Math.min(threshold > 0 ? threshold : Infinity, ...values) / 2;
  const high = Math.max(threshold, ...values) * 1.5;
  const domain: [number, number] = [Number.isFinite(low) && low > 0 ? low : 1e-3, Number.isFinite(high) && high > 0 ? high : 1];
  return (
    <section className="card">
      <h2>Relevance R<sup>i</sup>(j)</h2>
      <p className="muted">
        Log scale, one axis for all; red dashes: the threshold T<sub>r</sub> = {threshold}; a grey vertical: the iteration the parameter froze (or a split fixed it).
      </p>
      {rows.length === 0 ? (
        <p className="muted">No relevance estimate yet.</p>
      ) : (
        <div className="multiples" data-testid="relevance">
          {names.map((name) => {
            const marks = frozen.filter((f) => f.name === name);
            return (
              <Frame key={name} title={name} small height={SMALL_HEIGHT} swatch={parameterColour(name)} testId={`relevance-${name}`}
                note={marks.map((f) => (f.branch ? `→ ${f.branch} at ${f.iteration}` : `frozen at ${f.iteration} = ${fmt(f.value)}`)).join("; ") || undefined}>
                <LineChart data={positive} margin={{ top: 4, right: 8, bottom: 0, left: -8 }}>
                  <CartesianGrid strokeDasharray="3 3" />
                  {smallAxes}
                  <YAxis scale="log" domain={domain} allowDataOverflow tick={{ fontSize: 10 }} tickFormatter={tick} />
                  <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
                  {threshold > 0 && <ReferenceLine y={threshold} stroke="#dc2626" strokeDasharray="6 3" strokeWidth={1.2} />}
                  {marks.map((f) => (
                    <ReferenceLine key={`${f.iteration}-${f.branch ?? ""}`} x={f.iteration} stroke="#374151" strokeDasharray="2 3" />
                  ))}
                  <Line dataKey={name} stroke={parameterColour(name)} dot={{ r: 1.5 }} isAnimationActive={false} connectNulls={false} />
                </LineChart>
              </Frame>
            );
          })}
        </div>
      )}
    </section>
  );
}
