import { describe, expect, it } from "vitest";
import { differingSettings, repeatsOf, setupGroups } from "./repeats";

const spec = (extra: Record<string, unknown>) => ({
  name: "PG",
  seed: 1,
  algorithm: "pg",
  eta: 0.05,
  task: { kind: "circle", duration_s: 20 },
  parameters: [{ name: "X_tot", learned: true }],
  ...extra,
});

describe("repeatsOf", () => {
  it("finds the campaigns that differ only in name and seed, the campaign itself first", () => {
    const all = [
      { id: 1, spec: spec({}) },
      { id: 2, spec: spec({ name: "PG again", seed: 2 }) },
      { id: 3, spec: spec({ eta: 0.1 }) },
      { id: 4, spec: spec({ task: { kind: "circle", duration_s: 10 } }) },
      { id: 5, spec: spec({ parameters: [{ name: "X_tot", learned: false }] }) },
      { id: 6, spec: { ...spec({ seed: 9 }), algorithm: "pg" } },
    ];
    expect(repeatsOf(all[1]!, all).map((c) => c.id)).toEqual([2, 1, 6]);
    expect(repeatsOf(all[2]!, all).map((c) => c.id)).toEqual([3]);
  });

  it("ignores key order but not a nested seed-like field", () => {
    const a = { id: 1, spec: { b: 1, a: { seed: 1 } } };
    const b = { id: 2, spec: { a: { seed: 1 }, b: 1 } };
    const c = { id: 3, spec: { a: { seed: 2 }, b: 1 } };
    expect(repeatsOf(a, [a, b, c]).map((x) => x.id)).toEqual([1, 2]);
  });
});

describe("setupGroups and differingSettings", () => {
  const a = { id: 1, spec: spec({}) };
  const b = { id: 2, spec: spec({ seed: 2 }) };
  const short = { id: 3, spec: spec({ task: { kind: "circle", duration_s: 5 } }) };
  it("pools only the campaigns of one set-up", () => {
    expect(setupGroups([a, short, b]).map((g) => g.map((c) => c.id))).toEqual([[1, 2]]);
    expect(setupGroups([a, short])).toEqual([]);
  });
  it("names the settings that differ, parameters by name", () => {
    const other = spec({ parameters: [{ name: "X_tot", learned: false }], seed: 4 });
    expect(differingSettings([a.spec, short.spec, other])).toEqual([
      { path: "parameters.X_tot.learned", values: ["true", "true", "false"] },
      { path: "seed", values: ["1", "1", "4"] },
      { path: "task.duration_s", values: ["20", "5", "20"] },
    ]);
  });
});
