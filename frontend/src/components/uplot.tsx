/**
 * A uPlot chart (canvas) in React: made once per `options`, sized by its container, and given new
 * `data` with setData (a redraw, no DOM work), so that a dense chart costs milliseconds to update;
 * making and redrawing are queued one chart per task.
 */
import { useEffect, useRef } from "react";
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import { tick } from "./figure";
import { chartTheme } from "./theme";

export type ChartOptions = Omit<uPlot.Options, "width" | "height">;

/** Charts waiting to be made or redrawn, one per task: a page of them never blocks the main thread at once. */
const waiting: (() => void)[] = [];
function later(make: () => void) {
  waiting.push(make);
  if (waiting.length === 1) setTimeout(runNext, 0);
}
function runNext() {
  waiting.shift()?.();
  if (waiting.length > 0) setTimeout(runNext, 0);
}

export function UPlot({ options, data, height, testId }: { options: ChartOptions; data: uPlot.AlignedData; height: number; testId?: string }) {
  const box = useRef<HTMLDivElement>(null);
  const plot = useRef<uPlot | null>(null);
  const latest = useRef(data);
  latest.current = data;
  useEffect(() => {
    const element = box.current!;
    let width = 0;
    let gone = false;
    // Sized from the observer's reports (after layout): no forced layout per chart.
    const observer = new ResizeObserver(([entry]) => {
      const was = width;
      width = Math.floor(entry!.contentRect.width);
      if (plot.current) plot.current.setSize({ width, height });
      else if (was <= 0 && width > 0)
        later(() => {
          if (!gone) plot.current = new uPlot({ ...options, width, height }, latest.current, element);
        });
    });
    observer.observe(element);
    return () => {
      gone = true;
      observer.disconnect();
      plot.current?.destroy();
      plot.current = null;
    };
  }, [options, height]);
  const redraw = useRef(false);
  useEffect(() => {
    if (!plot.current || redraw.current) return;
    // A batch of events changes many charts: each redraws in its own task, once.
    redraw.current = true;
    later(() => {
      redraw.current = false;
      if (plot.current && plot.current.data !== latest.current) plot.current.setData(latest.current);
    });
  }, [data]);
  return <div ref={box} className="uplot-box" data-testid={testId} />;
}

/** Whole-number steps for an iteration axis. */
const ITERATION_STEPS = [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000];

export function iterationAxis(small = false): uPlot.Axis {
  return { incrs: ITERATION_STEPS, label: small ? undefined : "iteration", labelSize: 18, ...axisLook(small) };
}

export function valueAxis(small = false, format: (v: number) => string = tick): uPlot.Axis {
  return { values: (_u, values) => values.map((v) => (v == null ? "" : format(v))), size: small ? 46 : 54, ...axisLook(small) };
}

/** The axes' look in the colour scheme in force (a chart is made again when it changes). */
function axisLook(small: boolean): uPlot.Axis {
  const theme = chartTheme();
  return {
    font: `${small ? 10 : 12}px system-ui, sans-serif`,
    labelFont: "12px system-ui, sans-serif",
    stroke: theme.muted,
    grid: { stroke: theme.grid, dash: [3, 3], width: 1 },
    ticks: { size: 4, stroke: theme.tick, width: 1 },
    space: small ? 24 : 40,
  };
}

/**
 * Hover values without drag-to-zoom (the page has its own zoom). uPlot swallows a click whose
 * cursor moved between press and release (a "drag"; the cursor snaps to the data): its `click`
 * here lets every click through, so that a click on a point opens its trial.
 */
export const CURSOR: uPlot.Cursor = { drag: { x: false, y: false, setScale: false, click: () => {} } };

/** A straight line across the plot at a value of `scale` (y) or of x, in canvas pixels. */
export function drawRule(u: uPlot, value: number, scale: "x" | "y", stroke: string, dash: number[]) {
  const { ctx, bbox } = u;
  const at = u.valToPos(value, scale, true);
  ctx.save();
  ctx.strokeStyle = stroke;
  ctx.lineWidth = 1.2 * devicePixelRatio;
  ctx.setLineDash(dash.map((d) => d * devicePixelRatio));
  ctx.beginPath();
  if (scale === "y") {
    ctx.moveTo(bbox.left, at);
    ctx.lineTo(bbox.left + bbox.width, at);
  } else {
    ctx.moveTo(at, bbox.top);
    ctx.lineTo(at, bbox.top + bbox.height);
  }
  ctx.stroke();
  ctx.restore();
}
