/**
 * Step 1 of the operator page: a trial's parameter set as a person types it (4 significant
 * digits, more only where fewer would hide a change), each value marked when it differs from the
 * set the robot ran last (``on_robot``). The JSON file keeps every digit.
 */
import { numberText } from "./decimal";

export interface SetRow {
  name: string;
  /** the value to type, rounded */
  shown: string;
  /** it differs from the robot's last run (or that run had no such parameter) */
  changed: boolean;
  /** the robot's last run's value, rounded as ``shown``; null when there is none */
  before: string | null;
}

const DIGITS = 4;

/** Beyond a float's rounding: a change the robot's software would see. */
const differs = (a: number, b: number) => Math.abs(a - b) > 1e-9 * Math.max(1, Math.abs(a), Math.abs(b));

const rounded = (value: number, digits: number) => numberText(Number(value.toPrecision(digits)));

export function setToLoad(parameters: Record<string, number>, before: Record<string, number> | null): SetRow[] {
  return Object.entries(parameters).map(([name, value]) => {
    const old = before?.[name];
    if (old === undefined) return { name, shown: rounded(value, DIGITS), changed: before !== null, before: null };
    let digits = DIGITS;
    const changed = differs(value, old);
    while (changed && digits < 12 && rounded(value, digits) === rounded(old, digits)) digits += 1;
    return { name, shown: rounded(value, digits), changed, before: rounded(old, digits) };
  });
}
