/** An iteration's gradient table: per parameter the three group averages (Fig. 5 lines 8-13). */
import type { IterationReport } from "../api/types";

export interface GradientRow {
  name: string;
  fMinus: number | null;
  fZero: number | null;
  fPlus: number | null;
  /** The raw component: F_+ - F_-, or 0 when F_0 beats both (line 10). */
  gradient: number;
  /** Which group average is highest: the direction the policies favour. */
  favoured: "minus" | "zero" | "plus" | null;
  /** X^i_j - X^(i-1)_j: the step this iteration took along j. */
  step: number | null;
  relevance: number | null;
  /** In J^i: relevance above T_r (or i < PR_start, or never estimated). */
  relevant: boolean;
  /** Frozen at the end of this iteration (PGPR; plain PG and a splitting run never freeze). */
  frozen: boolean;
}

type GradientReport = Pick<
  IterationReport,
  "x_before" | "x_after" | "f_minus" | "f_zero" | "f_plus" | "gradient" | "relevance" | "relevant" | "frozen_now"
>;

function favoured(minus: number | null, zero: number | null, plus: number | null): GradientRow["favoured"] {
  const groups = [["minus", minus], ["zero", zero], ["plus", plus]] as const;
  let best: GradientRow["favoured"] = null;
  let bestValue = -Infinity;
  for (const [name, value] of groups) {
    if (value !== null && value > bestValue) {
      best = name;
      bestValue = value;
    }
  }
  return best;
}

/** One row per parameter the iteration estimated a gradient for, in the report's order. */
export function gradientRows(report: GradientReport): GradientRow[] {
  return Object.keys(report.gradient).map((name) => {
    const fMinus = report.f_minus[name] ?? null;
    const fZero = report.f_zero[name] ?? null;
    const fPlus = report.f_plus[name] ?? null;
    const before = report.x_before[name];
    const after = report.x_after[name];
    return {
      name,
      fMinus,
      fZero,
      fPlus,
      gradient: report.gradient[name] ?? 0,
      favoured: favoured(fMinus, fZero, fPlus),
      step: before !== undefined && after !== undefined ? after - before : null,
      relevance: report.relevance[name] ?? null,
      relevant: report.relevant.includes(name),
      frozen: report.frozen_now.includes(name),
    };
  });
}
