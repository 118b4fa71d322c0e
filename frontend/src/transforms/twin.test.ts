import { describe, expect, it } from "vitest";
import { twinSeed } from "./twin";

describe("twinSeed", () => {
  it("reads a whole number from 0", () => {
    expect(twinSeed("34")).toBe(34);
    expect(twinSeed(" 0 ")).toBe(0);
    expect(twinSeed("123456789012345")).toBe(123456789012345);
  });
  it("refuses anything else", () => {
    for (const text of ["", "-1", "3,4", "3.5", "1e3", "abc", "1234567890123456"]) expect(twinSeed(text)).toBeNull();
  });
});
