/**
 * The colour scheme (light or dark, following the system's setting: `prefers-color-scheme`) and
 * the colours the canvas charts read from it. Every colour is a CSS custom property of
 * styles.css; a canvas cannot read `var(--ink)`, so each chart reads the values here when it is
 * made, and is made again when the scheme changes (its options depend on `useColourScheme()`).
 */
import { useSyncExternalStore } from "react";

export type Scheme = "light" | "dark";

const DARK = "(prefers-color-scheme: dark)";
const media = () => (typeof window !== "undefined" && window.matchMedia ? window.matchMedia(DARK) : null);

function subscribe(changed: () => void) {
  const list = media();
  list?.addEventListener("change", changed);
  return () => list?.removeEventListener("change", changed);
}

export const currentScheme = (): Scheme => (media()?.matches ? "dark" : "light");

/** The system's scheme now; a component that calls it renders again when it changes. */
export function useColourScheme(): Scheme {
  return useSyncExternalStore(subscribe, currentScheme, () => "light");
}

export interface ChartTheme {
  ink: string;
  muted: string;
  card: string;
  grid: string;
  tick: string;
  /** F of X^i re-walked, its band */
  x: string;
  xBand: string;
  /** the policies' mean */
  mean: string;
  /** a policy trial that walked, one that fell */
  walk: string;
  fall: string;
  /** a rule (the PG line, a run drawn thin) */
  rule: string;
}

const VARS: Record<keyof ChartTheme, string> = {
  ink: "--ink",
  muted: "--muted",
  card: "--card",
  grid: "--chart-grid",
  tick: "--chart-tick",
  x: "--chart-x",
  xBand: "--chart-x-band",
  mean: "--chart-mean",
  walk: "--chart-walk",
  fall: "--danger",
  rule: "--chart-rule",
};

/** The light scheme's values, where no style sheet is loaded (vitest). */
const LIGHT: ChartTheme = {
  ink: "#111827", muted: "#6b7280", card: "#ffffff", grid: "#e5e7eb", tick: "#9ca3af", x: "#0072B2",
  xBand: "rgba(0, 114, 178, 0.18)", mean: "#E69F00", walk: "rgba(156, 163, 175, 0.75)", fall: "#dc2626", rule: "#6b7280",
};

/** The chart colours of the scheme in force (read from the document's custom properties). */
export function chartTheme(): ChartTheme {
  if (typeof document === "undefined") return LIGHT;
  const style = getComputedStyle(document.documentElement);
  const theme = { ...LIGHT };
  for (const key of Object.keys(VARS) as (keyof ChartTheme)[]) {
    const value = style.getPropertyValue(VARS[key]).trim();
    if (value) theme[key] = value;
  }
  return theme;
}

/** A parameter's colour as a line on the chart's background: black (K_R) reads as the ink in the dark. */
export const onBackground = (colour: string, theme: ChartTheme) => (colour === "#000000" ? theme.ink : colour);
