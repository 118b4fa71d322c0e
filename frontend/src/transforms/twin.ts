/** A robot twin's registration (docs/real-robot.md, "Twins"): the seed as typed. */

/** The twin's seed: a whole number from 0 (the server draws the twin's profile from it), else null. */
export function twinSeed(text: string): number | null {
  const trimmed = text.trim();
  return /^\d{1,15}$/.test(trimmed) ? Number(trimmed) : null;
}
