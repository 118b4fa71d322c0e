import { describe, expect, it } from "vitest";
import { iteration } from "./fixtures";
import { normalise, parameterPaths } from "./parameterPaths";

const boxes = [
  { name: "X_tot", lower: 0.1, upper: 0.3, learned: true },
  { name: "K_S", lower: -1, upper: 1, learned: false },
];

describe("parameterPaths", () => {
  it("maps each value to its place in the box, 0 at lower and 1 at upper", () => {
    expect(normalise(0.1, boxes[0]!)).toBeCloseTo(0);
    expect(normalise(0.3, boxes[0]!)).toBeCloseTo(1);
    expect(normalise(0.25, boxes[0]!)).toBeCloseTo(0.75);
  });

  it("starts at X^0 and follows X^i after each step, learned parameters only unless asked", () => {
    const its = [
      iteration({ iteration: 2, params: { X_tot: 0.2, K_S: 0.5 }, paramsAfter: { X_tot: 0.3, K_S: 0.5 } }),
      iteration({ iteration: 1, params: { X_tot: 0.15, K_S: 0.5 }, paramsAfter: { X_tot: 0.2, K_S: 0.5 } }),
    ];
    const rows = parameterPaths(boxes, its);
    expect(rows.map((r) => r.iteration)).toEqual([0, 1, 2]);
    expect(rows.map((r) => r.X_tot)).toEqual([0.25, 0.5, 1].map((v) => expect.closeTo(v)));
    expect("K_S" in rows[0]!).toBe(false);
    expect(parameterPaths(boxes, its, { learnedOnly: false })[0]!.K_S).toBeCloseTo(0.75);
    expect(parameterPaths(boxes, [])).toEqual([]);
  });
});
