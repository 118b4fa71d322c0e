/**
 * Numbers as an operator types them: a comma or a point as the decimal separator ("0,8" and "0.8"
 * are both 0.8). Anything that could be read two ways is refused with a message, never guessed:
 * both separators ("1,234.5", "1.234,5"), a separator twice ("1,2,3"), spaces or apostrophes
 * used to group thousands ("1 234", "1'234"), and a lone separator followed by exactly three
 * digits after a non-zero whole part ("1,234", "12.500"): a thousands separator in one locale and
 * a decimal one in another.
 */

export type Parsed =
  | { ok: true; value: number; /** the number as recorded, with a point */ text: string; decimals: number }
  | { ok: false; empty: boolean; message: string };

const PLAIN = /^([+-]?)(\d*)(?:([.,])(\d*))?$/;

export function parseDecimal(raw: string): Parsed {
  const input = raw.trim();
  if (input === "") return { ok: false, empty: true, message: "Enter a number." };
  const seps = input.replace(/[^.,]/g, "");
  if (seps.includes(".") && seps.includes(","))
    return refuse(`“${input}” mixes a comma and a point; type one decimal separator and no thousands separator (1234.5 or 1234,5).`);
  if (seps.length > 1)
    return refuse(`“${input}” has more than one ${seps[0] === "," ? "comma" : "point"}; type a single decimal separator (1.5 or 1,5).`);
  if (/[\s'’_]/.test(input))
    return refuse(`“${input}” has a space or an apostrophe in it; type the digits without grouping (1234.5).`);
  const match = PLAIN.exec(input);
  if (!match) return refuse(`“${input}” is not a number; type digits with a comma or a point (0,8 or 0.8).`);
  const [, sign = "", whole = "", sep, fraction = ""] = match;
  if (whole === "" && fraction === "") return refuse(`“${input}” is not a number; type digits (0,8 or 0.8).`);
  if (sep !== undefined && fraction === "")
    return refuse(`“${input}” ends with its decimal separator; type the decimals or leave the separator out.`);
  if (sep !== undefined && fraction.length === 3 && /^[1-9]\d{0,2}$/.test(whole))
    return refuse(
      `“${input}” could be ${whole}.${fraction} or ${whole}${fraction} (a thousands separator); type it with one, two or four decimals.`,
    );
  const text = `${sign === "-" ? "-" : ""}${whole === "" ? "0" : whole}${fraction ? `.${fraction}` : ""}`;
  const value = Number(text);
  if (!Number.isFinite(value)) return refuse(`“${input}” is not a number the lab can record.`);
  return { ok: true, value, text, decimals: fraction.length };
}

/** ``parseDecimal``, and for a whole-number field (a seed, Λ, N_iter) a fraction refused too. */
export function readNumber(raw: string, integer = false): Parsed {
  const parsed = parseDecimal(raw);
  if (parsed.ok && integer && !Number.isInteger(parsed.value))
    return refuse(`“${raw.trim()}” is not a whole number; type one without decimals (${Math.round(parsed.value)}).`);
  return parsed;
}

/**
 * A stored number as form text that ``parseDecimal`` reads back to the same value: without float
 * noise (0.005000000000000001 -> "0.005"), never in exponent form, and with a fourth decimal where
 * three after a non-zero whole part would read as a thousands group ("1.234" -> "1.2340").
 */
export function numberText(value: number): string {
  let text = String(Number(value.toPrecision(12)));
  if (/e/i.test(text)) text = Number(value.toPrecision(12)).toFixed(20).replace(/\.?0+$/, "");
  return /^-?[1-9]\d{0,2}\.\d{3}$/.test(text) ? `${text}0` : text;
}

function refuse(message: string): Parsed {
  return { ok: false, empty: false, message };
}

/** The value as it will be recorded, with at least ``minDecimals`` and every decimal typed. */
export function formatRecorded(parsed: { value: number; decimals: number }, minDecimals = 0): string {
  return parsed.value.toFixed(Math.max(minDecimals, parsed.decimals));
}

/** ``value`` lies on ``start + k * step`` (to a float's rounding), as the server checks it. */
export function onStep(value: number, start: number, step: number): boolean {
  const steps = (value - start) / step;
  return Math.abs(steps - Math.round(steps)) <= 1e-9 * Math.max(1, Math.abs(steps));
}
