/** The operator's entry, checked as the server checks it and said in words before it is sent. */
import type { RealScoring, ValidationItem } from "../api/types";
import { formatRecorded, onStep, parseDecimal } from "./decimal";

/** What the checks read of the campaign's real-robot scoring. */
export type Scale = Pick<RealScoring, "stability_min" | "stability_max" | "stability_step" | "max_distance_m">;

export interface EntryText {
  distance: string;
  stability: string;
  fell: boolean;
}

export type CheckedEntry =
  | { ok: true; distance_m: number; stability: number; fell: boolean; preview: string }
  | { ok: false; errors: { distance_m?: string; stability?: string }; preview: string | null };

const g = (n: number) => String(Number(n.toPrecision(12)));

/** The scale in words: "0 to 10 in steps of 0.5" or "0 to 10". */
export function describeScale(scale: Scale): string {
  const range = `${g(scale.stability_min)} to ${g(scale.stability_max)}`;
  return scale.stability_step ? `${range} in steps of ${g(scale.stability_step)}` : range;
}

export function distanceError(text: string, scale: Scale): { error?: string; value?: number; shown?: string } {
  const parsed = parseDecimal(text);
  if (!parsed.ok)
    return { error: parsed.empty ? "Enter the distance walked, in metres (0,8 or 0.8)." : parsed.message };
  if (parsed.value < 0) return { error: "Enter a distance of 0 m or more." };
  if (parsed.value > scale.max_distance_m)
    return { error: `Enter a distance of at most ${g(scale.max_distance_m)} m: more is not plausible for this campaign.` };
  return { value: parsed.value, shown: `${formatRecorded(parsed, 2)} m` };
}

export function stabilityError(text: string, scale: Scale): { error?: string; value?: number; shown?: string } {
  const parsed = parseDecimal(text);
  const scaleText = describeScale(scale);
  if (!parsed.ok) return { error: parsed.empty ? `Enter a stability from ${scaleText}.` : parsed.message };
  if (parsed.value < scale.stability_min || parsed.value > scale.stability_max)
    return { error: `Enter a stability from ${scaleText}.` };
  const step = scale.stability_step;
  if (step && !onStep(parsed.value, scale.stability_min, step))
    return { error: `Enter a stability from ${scaleText} (${g(parsed.value)} is between two steps).` };
  return { value: parsed.value, shown: formatRecorded(parsed) };
}

/** Checks the typed entry; ``preview`` says what will be recorded ("0.80 m, stability 7, did not fall"). */
export function checkEntry(entry: EntryText, scale: Scale): CheckedEntry {
  const d = distanceError(entry.distance, scale);
  const s = stabilityError(entry.stability, scale);
  const fell = entry.fell ? "fell" : "did not fall";
  if (d.value !== undefined && s.value !== undefined)
    return {
      ok: true,
      distance_m: d.value,
      stability: s.value,
      fell: entry.fell,
      preview: `${d.shown}, stability ${s.shown}, ${fell}`,
    };
  const errors: { distance_m?: string; stability?: string } = {};
  if (d.error) errors.distance_m = d.error;
  if (s.error) errors.stability = s.error;
  return { ok: false, errors, preview: null };
}

const LABELS: Record<string, string> = {
  distance_m: "Distance",
  stability: "Stability",
  fell: "Fell",
  note: "Note",
  reason: "Reason",
  idempotency_key: "Entry key",
};


/**
 * A server refusal (422 ``detail``) in words, one message per item: the field is the last
 * element of ``loc``; where ``loc`` names no field, a leading "field: " in the message does.
 */
export function explainDetail(detail: unknown, scale?: Scale): string {
  if (typeof detail === "string") return detail;
  if (!Array.isArray(detail)) return "The server refused the entry.";
  return (detail as Partial<ValidationItem>[])
    .map((item) => {
      let msg = (item.msg ?? "refused").replace(/^(Value|Assertion) error, /, "");
      const last = item.loc?.[item.loc.length - 1];
      let field = typeof last === "string" && last !== "body" ? last : undefined;
      const named = /^([A-Za-z_]\w*): (.+)$/s.exec(msg);
      if (!field && named && named[1]! in LABELS) {
        field = named[1];
        msg = named[2]!;
      }
      const atLeast = /greater than or equal to (-?[\d.]+)/.exec(msg);
      if (field === "distance_m" && atLeast) return `Enter a distance of ${atLeast[1]} m or more.`;
      if (field === "stability" && scale && /greater|less|scale|multiple/.test(msg))
        return `Enter a stability from ${describeScale(scale)} (the server says: ${msg}).`;
      if (/valid number/.test(msg) && field) return `${LABELS[field] ?? field}: enter a number.`;
      return field ? `${LABELS[field] ?? field}: ${msg}` : msg;
    })
    .join(" ");
}
