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

/** The compared campaigns grouped by set-up (only groups of two or more: repeated runs), in the
 * order first seen. Different set-ups are never pooled. */
export function setupGroups<T extends { id: number; spec: Record<string, unknown> }>(campaigns: readonly T[]): T[][] {
  const groups = new Map<string, T[]>();
  for (const c of campaigns) {
    const key = setupKey(c.spec);
    groups.set(key, [...(groups.get(key) ?? []), c]);
  }
  return [...groups.values()].filter((g) => g.length >= 2);
}

/** A spec's settings as "path" -> text, parameters by name ("parameters.X_tot.learned"). */
function settingsOf(value: unknown, path = ""): Map<string, string> {
  const out = new Map<string, string>();
  if (Array.isArray(value) && value.every((v) => v && typeof v === "object" && "name" in v)) {
    for (const item of value as Record<string, unknown>[]) {
      const { name, ...rest } = item;
      for (const [k, v] of settingsOf(rest, `${path}.${String(name)}`)) out.set(k, v);
    }
  } else if (value !== null && typeof value === "object" && !Array.isArray(value)) {
    for (const [key, v] of Object.entries(value as Record<string, unknown>)) {
      if (path === "" && key === "name") continue;
      for (const [k, text] of settingsOf(v, path ? `${path}.${key}` : key)) out.set(k, text);
    }
  } else {
    out.set(path, JSON.stringify(value ?? null));
  }
  return out;
}

/** The settings whose values differ between the specs (the name aside), sorted by path, with
 * each spec's value ("—" where a spec has none). */
export function differingSettings(specs: readonly Record<string, unknown>[]): { path: string; values: string[] }[] {
  const each = specs.map((s) => settingsOf(s));
  const paths = new Set(each.flatMap((m) => [...m.keys()]));
  return [...paths]
    .filter((p) => new Set(each.map((m) => m.get(p) ?? "—")).size > 1)
    .sort()
    .map((path) => ({ path, values: each.map((m) => m.get(path) ?? "—") }));
}
