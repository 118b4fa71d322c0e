import { describe, expect, it } from "vitest";
import { formatRecorded, numberText, onStep, parseDecimal, readNumber } from "./decimal";

const value = (text: string) => {
  const parsed = parseDecimal(text);
  if (!parsed.ok) throw new Error(parsed.message);
  return parsed.value;
};

describe("parseDecimal", () => {
  it("reads a comma and a point alike", () => {
    expect(value("0,8")).toBe(0.8);
    expect(value("0.8")).toBe(0.8);
    expect(value("6,5")).toBe(6.5);
    expect(value(" 1,5 ")).toBe(1.5);
    expect(value("7")).toBe(7);
    expect(value(",5")).toBe(0.5);
    expect(value("0,125")).toBe(0.125);
    expect(value("1,2345")).toBe(1.2345);
    expect(value("1234")).toBe(1234);
    expect(value("-1,5")).toBe(-1.5);
  });

  it.each(["1,234.5", "1.234,5", "1,2,3", "1.2.3", "1 234", "1'234", "1,234", "12.500", "abc", "1e3", "1,", ",", "", "0x10", "--1"])(
    "refuses %j",
    (text) => {
      const parsed = parseDecimal(text);
      expect(parsed.ok).toBe(false);
      if (!parsed.ok) expect(parsed.message.length).toBeGreaterThan(5);
    },
  );

  it("says what is wrong", () => {
    const mixed = parseDecimal("1,234.5");
    expect(!mixed.ok && mixed.message).toContain("mixes a comma and a point");
    const grouped = parseDecimal("1,234");
    expect(!grouped.ok && grouped.message).toContain("1.234 or 1234");
    expect(parseDecimal("  ")).toEqual({ ok: false, empty: true, message: "Enter a number." });
  });

  it("keeps the text as recorded, with a point", () => {
    const parsed = parseDecimal("0,80");
    expect(parsed.ok && parsed.text).toBe("0.80");
    expect(parsed.ok && formatRecorded(parsed, 2)).toBe("0.80");
    const fine = parseDecimal("0,125");
    expect(fine.ok && formatRecorded(fine, 2)).toBe("0.125");
    const whole = parseDecimal("2");
    expect(whole.ok && formatRecorded(whole, 2)).toBe("2.00");
  });
});

describe("onStep", () => {
  it("checks the scale's step", () => {
    expect(onStep(7.5, 0, 0.5)).toBe(true);
    expect(onStep(7.3, 0, 0.5)).toBe(false);
    expect(onStep(0.3, 0, 0.1)).toBe(true);
    expect(onStep(3, 1, 2)).toBe(true);
    expect(onStep(2, 1, 2)).toBe(false);
  });
});

describe("readNumber", () => {
  it("refuses a fraction where a whole number is asked", () => {
    expect(readNumber("3", true)).toMatchObject({ ok: true, value: 3 });
    const half = readNumber("2,5", true);
    expect(!half.ok && half.message).toContain("not a whole number");
    expect(readNumber("2,5")).toMatchObject({ ok: true, value: 2.5 });
  });
});

describe("numberText", () => {
  it.each([0.005000000000000001, 1.234, 12.5, -1.571, 0.135, 1e-7, 2.5e-9, 1234.567, 20, -0.0125])(
    "writes %d so that the reader reads it back",
    (value) => {
      const text = numberText(value);
      expect(text).not.toMatch(/e/i);
      const back = parseDecimal(text);
      expect(back.ok && back.value).toBeCloseTo(value, 15);
    },
  );

  it("adds a fourth decimal only where three would read as a thousands group", () => {
    expect(numberText(1.234)).toBe("1.2340");
    expect(numberText(0.135)).toBe("0.135");
    expect(numberText(0.005000000000000001)).toBe("0.005");
  });
});
