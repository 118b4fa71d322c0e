/** Repeated runs: campaigns of the same set-up that differ only in their name and seed. */

const IGNORED = new Set(["name", "seed"]);

/** A canonical text of a spec without the fields a repeat may change (key order ignored). */
function setupKey(value: unknown, top = true): string {
  if (Array.isArray(value)) return `[${value.map((v) => setupKey(v, false)).join(",")}]`;
  if (value !== null && typeof value === "object") {
    const entries = Object.entries(value as Record<string, unknown>)
      .filter(([key]) => !(top && IGNORED.has(key)))
      .sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0));
    return `{${entries.map(([k, v]) => `${JSON.stringify(k)}:${setupKey(v, false)}`).join(",")}}`;
  }
  return JSON.stringify(value ?? null);
}

/** The campaigns (this one included, first) whose spec matches `spec` but for name and seed. */
export function repeatsOf<T extends { id: number; spec: Record<string, unknown> }>(campaign: T, all: readonly T[]): T[] {
  const key = setupKey(campaign.spec);
  return [campaign, ...all.filter((c) => c.id !== campaign.id && setupKey(c.spec) === key)];
}
