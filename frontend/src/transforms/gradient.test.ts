import { describe, expect, it } from "vitest";
import { gradientRows } from "./gradient";

const report = {
  x_before: { X_tot: 0.05, Z_sw: 0.02, K_R: 0.03 },
  x_after: { X_tot: 0.055, Z_sw: 0.02, K_R: 0.028 },
  f_minus: { X_tot: 1.2, Z_sw: 1.3, K_R: null },
  f_zero: { X_tot: 1.3, Z_sw: 1.5, K_R: 1.4 },
  f_plus: { X_tot: 1.6, Z_sw: 1.35, K_R: 1.1 },
  gradient: { X_tot: 0.4, Z_sw: 0, K_R: 0 },
  relevance: { X_tot: 0.4, Z_sw: 0.01, K_R: null },
  relevant: ["X_tot", "K_R"],
  frozen_now: ["Z_sw"],
};

describe("gradientRows", () => {
  it("gives the three group averages, the component, the step and relevance per parameter", () => {
    const rows = gradientRows(report);
    expect(rows.map((r) => r.name)).toEqual(["X_tot", "Z_sw", "K_R"]);
    const [xTot, zSw, kR] = rows;
    expect(xTot).toMatchObject({ fMinus: 1.2, fZero: 1.3, fPlus: 1.6, gradient: 0.4, favoured: "plus", relevant: true, frozen: false });
    expect(xTot!.step).toBeCloseTo(0.005);
    expect(zSw).toMatchObject({ favoured: "zero", gradient: 0, step: 0, relevance: 0.01, relevant: false, frozen: true });
    expect(kR).toMatchObject({ fMinus: null, favoured: "zero", relevance: null, relevant: true });
    expect(kR!.step).toBeCloseTo(-0.002);
  });
});
