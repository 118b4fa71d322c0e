/** The campaign charts (recharts); each takes the output of a transform in ../transforms. */
import type { ReactNode } from "react";
import {
  Area,
  CartesianGrid,
  ComposedChart,
  Legend,
  Line,
  LineChart,
  ReferenceLine,
  ResponsiveContainer,
  Tooltip,
  XAxis,
  YAxis,
} from "recharts";
import type { ExperimentsRow } from "../transforms/experiments";
import type { BandPoint, CurvePoint } from "../transforms/learningCurve";
import type { FrozenParameter } from "../transforms/relevance";
import { colour, fmt } from "./format";

const HEIGHT = 280;
/** Axis ticks with four significant digits, so close values stay apart (1.445, 1.45; 0.005). */
const tick = (value: number) => String(Number(value.toPrecision(4)));
const tooltipNumber = (value: unknown) =>
  Array.isArray(value) ? value.map((v) => fmt(Number(v))).join(" – ") : fmt(Number(value));

function Frame({ title, note, children }: { title: string; note?: ReactNode; children: ReactNode }) {
  return (
    <figure className="chart" aria-label={title}>
      <figcaption>
        <span className="chart-title">{title}</span>
        {note && <span className="chart-note">{note}</span>}
      </figcaption>
      <ResponsiveContainer width="100%" height={HEIGHT}>
        {children as React.ReactElement}
      </ResponsiveContainer>
    </figure>
  );
}

const iterationAxis = (
  <XAxis dataKey="iteration" type="number" domain={["dataMin", "dataMax"]} allowDecimals={false}
    label={{ value: "iteration", position: "insideBottomRight", offset: -4 }} />
);

/** Fig. 8: the mean fitness of each iteration's policies and the best so far. */
export function LearningCurveChart({ points }: { points: CurvePoint[] }) {
  return (
    <Frame title="Learning curve" note="per iteration: mean fitness of its policies, best so far">
      <LineChart data={points} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={["auto", "auto"]} tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        <Line dataKey="mean" name="mean fitness" stroke={colour(0)} dot={{ r: 2 }} isAnimationActive={false} connectNulls />
        <Line dataKey="bestSoFar" name="best so far" stroke={colour(4)} strokeWidth={2} dot={false} isAnimationActive={false} connectNulls />
      </LineChart>
    </Frame>
  );
}

/** Repeated runs as mean and one-standard-deviation band, with each run drawn thin beneath. */
export function BandChart({
  title,
  band,
  runs,
}: {
  title: string;
  band: BandPoint[];
  /** Each run's own values, one column per run (the output of `overlay`), drawn thin. */
  runs: Record<string, number | null>[];
}) {
  const names = [...new Set(runs.flatMap((row) => Object.keys(row)))].filter((k) => k !== "iteration");
  const rows = band.map((b) => ({
    ...runs.find((r) => r.iteration === b.iteration),
    iteration: b.iteration,
    mean: b.mean,
    band: b.band,
  }));
  return (
    <Frame title={title} note={`mean ± std over ${Math.max(0, ...band.map((b) => b.runs))} runs`}>
      <ComposedChart data={rows} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={["auto", "auto"]} tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        <Area dataKey="band" name="± std" stroke="none" fill={colour(0)} fillOpacity={0.2} isAnimationActive={false} />
        {names.map((name) => (
          <Line key={name} dataKey={name} stroke="#9ca3af" strokeWidth={1} dot={false} legendType="none" isAnimationActive={false} connectNulls />
        ))}
        <Line dataKey="mean" name="mean" stroke={colour(0)} strokeWidth={2.5} dot={false} isAnimationActive={false} />
      </ComposedChart>
    </Frame>
  );
}

/** Named series joined on the iteration axis (campaigns compared, or a run tree's branches). */
export function OverlayChart({
  title,
  note,
  rows,
  names,
}: {
  title: string;
  note?: string;
  rows: Record<string, number | null>[];
  names: string[];
}) {
  return (
    <Frame title={title} note={note}>
      <LineChart data={rows} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={["auto", "auto"]} tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        {names.map((name, k) => (
          <Line key={name} dataKey={name} stroke={colour(k)} strokeWidth={2} dot={false} isAnimationActive={false} connectNulls />
        ))}
      </LineChart>
    </Frame>
  );
}

/** Each learned parameter's path X^i_j normalised to its box (0 = lower bound, 1 = upper). */
export function ParameterPathsChart({ rows, names }: { rows: Record<string, number>[]; names: string[] }) {
  return (
    <Frame title="Parameter paths" note="normalised to each parameter's range: 0 = lower, 1 = upper bound">
      <LineChart data={rows} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis domain={[0, 1]} tickFormatter={(v: number) => fmt(v, 1)} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `X^${i}`} />
        <Legend />
        {names.map((name, k) => (
          <Line key={name} dataKey={name} stroke={colour(k)} dot={false} strokeWidth={1.6} isAnimationActive={false} connectNulls />
        ))}
      </LineChart>
    </Frame>
  );
}

/** R^i(j) per parameter against the threshold T_r (log scale), with a marker where each froze. */
export function RelevanceChart({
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
  const floor = Math.min(threshold > 0 ? threshold : Infinity, ...values) / 2;
  const iterations = rows.map((row) => row.iteration ?? 0);
  const middle = (Math.min(...iterations) + Math.max(...iterations)) / 2;
  return (
    <Frame title="Relevance R^i(j)" note={`log scale; red dashes: threshold T_r = ${threshold}; grey verticals: freezes`}>
      <LineChart data={positive} margin={{ top: 18, right: 32, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis scale="log" domain={[Number.isFinite(floor) ? floor : 1e-3, "auto"]} allowDataOverflow tickFormatter={tick} />
        <Tooltip formatter={tooltipNumber} labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        {threshold > 0 && (
          <ReferenceLine y={threshold} stroke="#dc2626" strokeDasharray="6 3" strokeWidth={1.5} label={{ value: "T_r", position: "right", fill: "#dc2626" }} />
        )}
        {[...freezesByIteration(frozen)].map(([iteration, frozenHere], k) => (
          <ReferenceLine key={iteration} x={iteration} strokeDasharray="2 3" stroke="#374151"
            label={{ value: frozenHere, position: iteration > middle ? "insideTopRight" : "insideTopLeft", dy: (k % 3) * 14, fontSize: 11 }} />
        ))}
        {names.map((name, k) => (
          <Line key={name} dataKey={name} stroke={colour(k)} dot={{ r: 1.5 }} isAnimationActive={false} connectNulls={false} />
        ))}
      </LineChart>
    </Frame>
  );
}

/** One marker label per iteration: "frozen: K_R, Z_sw" or "split → PGPR-1: K_R". */
function freezesByIteration(frozen: FrozenParameter[]): Map<number, string> {
  const groups = new Map<number, Map<string, string[]>>();
  for (const f of frozen) {
    const kind = f.branch ? `split → ${f.branch}` : "frozen";
    const group = groups.get(f.iteration) ?? new Map<string, string[]>();
    group.set(kind, [...(group.get(kind) ?? []), f.name]);
    groups.set(f.iteration, group);
  }
  return new Map(
    [...groups].map(([iteration, group]) => [iteration, [...group].map(([kind, names]) => `${kind}: ${names.join(", ")}`).join("; ")]),
  );
}

/** Cumulative experiments used against PG's Lambda k per iteration (eqs. 3 and 4). */
export function ExperimentsChart({ rows, usedName }: { rows: ExperimentsRow[]; usedName: string }) {
  return (
    <Frame title="Experiments used" note="cumulative; PG needs Λ·k per iteration (eq. 3), PGPR Λ·|J^i| (eq. 4)">
      <LineChart data={rows} margin={{ top: 8, right: 16, bottom: 8, left: 0 }}>
        <CartesianGrid strokeDasharray="3 3" />
        {iterationAxis}
        <YAxis allowDecimals={false} />
        <Tooltip labelFormatter={(i) => `iteration ${i}`} />
        <Legend />
        <Line dataKey="used" name={usedName} stroke={colour(2)} strokeWidth={2} dot={{ r: 2 }} isAnimationActive={false} />
        <Line dataKey="pg" name="PG (eq. 3)" stroke="#6b7280" strokeDasharray="5 4" dot={false} isAnimationActive={false} />
      </LineChart>
    </Frame>
  );
}
