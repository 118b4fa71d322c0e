/**
 * Parallel coordinates of a campaign's trials (SVG): one vertical axis per learned parameter
 * (its box, lower at the bottom) and F last (the trials shown, lowest to highest); each trial a
 * line across them, coloured by F (falls dashed in the fall colour), the best drawn on top. A
 * click on a line opens its trial; its `<title>` names it.
 */
import { memo, useMemo } from "react";
import { useNavigate } from "react-router-dom";
import { parallelLines, type Axis } from "../transforms/analysis";
import type { TableTrial } from "../transforms/trialTable";
import { Figure } from "./figure";
import { fmt } from "./format";
import { parameterColour } from "./palette";
import { chartTheme, onBackground, useColourScheme } from "./theme";

const W = 900;
const H = 300;
const TOP = 34;
const BOTTOM = 26;
const SIDE = 40;

/** Viridis' middle: dark enough on white, light enough on the dark card. */
const RAMP = ["#3b528b", "#21918c", "#5ec962", "#c2df23"];

function rampColour(t: number): string {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const k = Math.min(RAMP.length - 2, Math.floor(x));
  const [a, b] = [RAMP[k]!, RAMP[k + 1]!].map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
  const f = x - k;
  return `rgb(${a!.map((v, i) => Math.round(v + (b![i]! - v) * f)).join(", ")})`;
}

export const ParallelCoordinates = memo(function ParallelCoordinates({ trials, axes }: { trials: TableTrial[]; axes: Axis[] }) {
  const scheme = useColourScheme();
  const theme = useMemo(chartTheme, [scheme]);
  const navigate = useNavigate();
  const { lines, fRange } = useMemo(() => parallelLines(trials, axes), [trials, axes]);
  const n = axes.length + 1;
  const xOf = (k: number) => SIDE + (k * (W - 2 * SIDE)) / Math.max(1, n - 1);
  const yOf = (v: number) => TOP + (1 - v) * (H - TOP - BOTTOM);
  const labels = [...axes.map((a) => ({ name: a.name, low: a.lower, high: a.upper, colour: onBackground(parameterColour(a.name), theme) })),
    { name: "F", low: fRange?.[0] ?? null, high: fRange?.[1] ?? null, colour: theme.ink }];
  return (
    <Figure title="Parallel coordinates" testId="parallel-coordinates"
      note={`each of the ${lines.length} trials shown as a line across the learned parameters (each over its box) and F; colour: F, low to high; dashed: fell; click a line to open its trial`}>
      <svg viewBox={`0 0 ${W} ${H}`} className="parallel" role="img" aria-label={`${lines.length} trials across ${axes.length} parameters and F`}>
        {labels.map((label, k) => (
          <g key={label.name} data-axis={label.name}>
            <line x1={xOf(k)} x2={xOf(k)} y1={TOP} y2={H - BOTTOM} style={{ stroke: theme.muted }} />
            <text x={xOf(k)} y={14} textAnchor="middle" className="parallel-name" style={{ fill: label.colour }}>{label.name}</text>
            <text x={xOf(k)} y={TOP - 6} textAnchor="middle" className="parallel-tick">{fmt(label.high, 3)}</text>
            <text x={xOf(k)} y={H - BOTTOM + 14} textAnchor="middle" className="parallel-tick">{fmt(label.low, 3)}</text>
          </g>
        ))}
        {lines.map((line) => {
          const points = line.at.flatMap((v, k) => (v === null ? [] : [`${xOf(k).toFixed(1)},${yOf(v).toFixed(1)}`])).join(" ");
          const colour = line.fell ? theme.fall : rampColour(fRange && fRange[1] > fRange[0] ? (line.fitness - fRange[0]) / (fRange[1] - fRange[0]) : 1);
          return (
            <polyline key={line.id} points={points} className="parallel-line" data-trial-id={line.id} data-fitness={line.fitness}
              style={{ stroke: colour }} strokeDasharray={line.fell ? "4 3" : undefined} onClick={() => navigate(`/trials/${line.id}`)}>
              <title>{`trial #${line.id}: F = ${fmt(line.fitness)}${line.fell ? ", fell" : ""}`}</title>
            </polyline>
          );
        })}
      </svg>
    </Figure>
  );
});
