/** A chart's figure and the number formats every chart shares (canvas or SVG). */
import type { ReactNode } from "react";
import { fmt } from "./format";

export const HEIGHT = 280;
/** Axis ticks with four significant digits, so close values stay apart (1.445, 1.45; 0.005). */
export const tick = (value: number) => String(Number(value.toPrecision(4)));
export const tooltipNumber = (value: unknown) =>
  Array.isArray(value) ? value.map((v) => fmt(Number(v))).join(" – ") : fmt(Number(value));

/** A chart's figure: its title (with a parameter's swatch), a note, and the chart itself. */
export function Figure({
  title,
  note,
  children,
  testId,
  small = false,
  swatch,
}: {
  title: string;
  note?: ReactNode;
  children: ReactNode;
  testId?: string;
  small?: boolean;
  /** A colour swatch before the title (a parameter's colour in a small multiple). */
  swatch?: string;
}) {
  return (
    <figure className={small ? "chart chart-small" : "chart"} aria-label={title} data-testid={testId}>
      <figcaption>
        <span className="chart-title">{swatch && <span className="swatch" style={{ background: swatch }} aria-hidden />}{title}</span>
        {note ? <span className="chart-note">{note}</span> : small && <span className="chart-note">{"\u00a0"}</span>}
      </figcaption>
      {children}
    </figure>
  );
}
