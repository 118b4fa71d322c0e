import { describe, expect, it } from "vitest";
import { setToLoad } from "./loadSet";

describe("setToLoad", () => {
  it("rounds to what a person types and marks only what changed", () => {
    const rows = setToLoad({ X_tot: 0.0612345678, K_R: 0.024, ss_ratio: 0.6025 }, { X_tot: 0.0574, K_R: 0.024, ss_ratio: 0.6025 });
    expect(rows).toEqual([
      { name: "X_tot", shown: "0.06123", changed: true, before: "0.0574" },
      { name: "K_R", shown: "0.024", changed: false, before: "0.024" },
      { name: "ss_ratio", shown: "0.6025", changed: false, before: "0.6025" },
    ]);
  });

  it("adds digits where four would hide a change, and ignores float noise", () => {
    const [small] = setToLoad({ Z_sw: 0.0200004 }, { Z_sw: 0.02 });
    expect(small).toMatchObject({ changed: true, shown: "0.0200004", before: "0.02" });
    const [noise] = setToLoad({ Z_sw: 0.1 + 0.2 }, { Z_sw: 0.3 });
    expect(noise).toMatchObject({ changed: false, shown: "0.3" });
  });

  it("marks nothing on a first run, and a parameter the last run did not have", () => {
    expect(setToLoad({ X_tot: 0.06 }, null)).toEqual([{ name: "X_tot", shown: "0.06", changed: false, before: null }]);
    expect(setToLoad({ X_tot_left: 0.06 }, { X_tot: 0.06 })[0]).toMatchObject({ changed: true, before: null });
  });

  it("never reads as a thousands group in either locale", () => {
    expect(setToLoad({ K_R: 1.2344999 }, null)[0]!.shown).toBe("1.2340");
  });
});
