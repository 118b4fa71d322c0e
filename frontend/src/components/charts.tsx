/**
 * The charts read across campaigns (compare, studies, a campaign's repeats and split runs), each
 * a set of series in the one chart frame (./iterationChart); each takes the output of a
 * transform in ../transforms.
 */
import type { BandPoint } from "../transforms/learningCurve";
import type { SessionsPoint } from "../transforms/rewalkCurve";
import { colour, plural, withAlpha } from "./format";
import { IterationChart, type LineSpec } from "./iterationChart";

const X_COLOUR = "#0072B2";
const RUN_COLOUR = "#9ca3af";
const SESSION_COLOUR = "#6b7280";

type Rows = Record<string, number | [number, number] | null>[];

/** Each run as a thin grey line under its key, named in the legend. */
const thinRuns = (keys: string[], names: string[], stroke: string, width: number): LineSpec[] =>
  keys.map((key, k) => ({ key, label: names[k] ?? key, stroke, width, spanGaps: true }));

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
  const rows = band.map((b) => ({ ...runs.find((r) => r.iteration === b.iteration), iteration: b.iteration, mean: b.mean, band: b.band }));
  return (
    <IterationChart title={title} note={`mean ± std over ${Math.max(0, ...band.map((b) => b.runs))} runs`} rows={rows}
      bands={[{ key: "band", label: "± std", fill: withAlpha(X_COLOUR, 0.2) }]}
      lines={[...thinRuns(names, names, RUN_COLOUR, 1), { key: "mean", label: "mean", stroke: colour(0), width: 2.5 }]} />
  );
}

/** Named series joined on the iteration axis (campaigns compared, or a run tree's branches). */
export function OverlayChart({ title, note, rows, names }: { title: string; note?: string; rows: Record<string, number | null>[]; names: string[] }) {
  return (
    <IterationChart title={title} note={note} rows={rows}
      lines={names.map((name, k) => ({ key: name, label: name, stroke: colour(k), spanGaps: true }))} />
  );
}

/** Campaigns' re-walked curves overlaid, each with its own ± sd band (rows from overlayRewalks). */
export function RewalkOverlayChart({ title, note, rows, names }: { title: string; note?: string; rows: Rows; names: string[] }) {
  return (
    <IterationChart title={title} note={note} testId="compare-x-curve" rows={rows}
      bands={names.map((name, k) => ({ key: `s${k}_band`, label: `${name} ± sd`, fill: withAlpha(colour(k), 0.15), testId: "compare-x-band", series: name }))}
      lines={names.map((name, k) => ({ key: `s${k}`, label: name, stroke: colour(k), dots: 4 }))} />
  );
}

/**
 * A study's sessions: the mean ± sd across sessions of F of X^i per iteration (the band), each
 * session's own re-walked curve thin beneath (rows from overlayRewalks, keys s0, s1, ...); each
 * mean is a marked point with its mean, sd and number of sessions.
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
  rows: Rows;
  names: string[];
}) {
  const data = band.map((b) => ({ ...rows.find((r) => r.iteration === b.iteration), iteration: b.iteration, mean: b.mean, sd: b.sd, band: b.band, sessions: b.sessions }));
  return (
    <IterationChart title={title} testId={testId} rows={data}
      note={`mean ± sd across ${plural(Math.max(0, ...band.map((b) => b.sessions)), "session")} per iteration (sample sd); grey: each session`}
      bands={[{ key: "band", label: "± sd across sessions", fill: withAlpha(X_COLOUR, 0.2), testId: "sessions-band" }]}
      lines={[
        ...thinRuns(names.map((_, k) => `s${k}`), names, SESSION_COLOUR, 1.2),
        { key: "mean", label: "mean of the sessions", stroke: X_COLOUR, width: 2.5 },
      ]}
      marks={[{ key: "mean", fill: X_COLOUR, testId: "sessions-mean-point", attributes: meanAttributes }]} />
  );
}

const meanAttributes = (row: Record<string, unknown>) => ({
  "data-iteration": String(row.iteration),
  "data-mean": String(row.mean),
  "data-sd": String(row.sd),
  "data-sessions": String(row.sessions),
});
