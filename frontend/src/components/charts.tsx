/** The SVG charts (recharts) of the pages across campaigns; each takes the output of a transform in ../transforms. */
import type { ReactNode } from "react";
import {
  Area,
  CartesianGrid,
  ComposedChart,
  Legend,
  Line,
  LineChart,
  ResponsiveContainer,
  Tooltip,
  XAxis,
  YAxis,
} from "recharts";
import type { BandPoint } from "../transforms/learningCurve";
import { Figure, HEIGHT, tick, tooltipNumber } from "./figure";
import { colour } from "./format";

/** A recharts chart in a Figure, as wide as its container. */
export function Frame({ children, height = HEIGHT, ...figure }: Omit<Parameters<typeof Figure>[0], "children"> & { children: ReactNode; height?: number }) {
  return (
    <Figure {...figure}>
      <ResponsiveContainer width="100%" height={height}>
        {children as React.ReactElement}
      </ResponsiveContainer>
    </Figure>
  );
}

export const iterationAxis = (
  <XAxis dataKey="iteration" type="number" domain={["dataMin", "dataMax"]} allowDecimals={false}
    label={{ value: "iteration", position: "insideBottomRight", offset: -4 }} />
);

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
