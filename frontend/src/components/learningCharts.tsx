/**
 * The learning charts read across campaigns (issue 11), in SVG (recharts): campaigns' and
 * sessions' re-walked curves. The campaign page's own charts, dense, are in ./canvasCharts.
 */
import { Area, CartesianGrid, ComposedChart, Legend, Line, Tooltip, YAxis } from "recharts";
import type { SessionsPoint } from "../transforms/rewalkCurve";
import { Frame, iterationAxis } from "./charts";
import { tick, tooltipNumber } from "./figure";
import { colour } from "./format";

const X_COLOUR = "#0072B2";
const SESSION_COLOUR = "#6b7280";

interface DotProps {
  cx?: number | null;
  cy?: number | null;
  index?: number;
  payload?: Record<string, unknown>;
}

export const plural = (n: number, word: string) => `${n} ${word}${n === 1 ? "" : "s"}`;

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

