import { describe, expect, it } from "vitest";
import { chartTheme, currentScheme, onBackground } from "./theme";

describe("the charts' theme", () => {
  it("is the light scheme's where there is no document nor media query", () => {
    expect(currentScheme()).toBe("light");
    const theme = chartTheme();
    expect(theme.ink).toBe("#111827");
    expect(theme.card).toBe("#ffffff");
  });
  it("draws a black parameter (K_R) in the ink colour, any other as it is", () => {
    const dark = { ...chartTheme(), ink: "#e5e7eb" };
    expect(onBackground("#000000", dark)).toBe("#e5e7eb");
    expect(onBackground("#0072B2", dark)).toBe("#0072B2");
  });
});
