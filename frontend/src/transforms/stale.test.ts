import { describe, expect, it } from "vitest";
import { fmtWaited, parseServerTime, staleByCampaign, type StaleTrial } from "./stale";

const NOW = Date.parse("2026-12-14T12:00:00Z");

function waiting(id: number, campaignId: number, since: string): StaleTrial {
  return { id, campaign_id: campaignId, robot_name: `Nao-${campaignId}`, waiting_since: since };
}

describe("staleByCampaign", () => {
  it("flags each campaign once, with its longest wait", () => {
    const flags = staleByCampaign(
      [waiting(3, 1, "2026-12-14T11:40:00Z"), waiting(7, 2, "2026-12-14T11:59:00+00:00"), waiting(4, 1, "2026-12-14T10:00:00Z")],
      NOW,
    );
    expect([...flags.keys()].sort()).toEqual([1, 2]);
    expect(flags.get(1)).toMatchObject({ trialId: 4, robotName: "Nao-1", waitedS: 7200 });
    expect(flags.get(2)).toMatchObject({ trialId: 7, waitedS: 60 });
  });

  it("reads a time without a zone as UTC and never waits a negative time", () => {
    expect(parseServerTime("2026-12-14T11:00:00").toISOString()).toBe("2026-12-14T11:00:00.000Z");
    expect(parseServerTime("2026-12-14T13:00:00+02:00").toISOString()).toBe("2026-12-14T11:00:00.000Z");
    expect(staleByCampaign([waiting(1, 5, "2026-12-14T12:00:09Z")], NOW).get(5)?.waitedS).toBe(0);
  });

  it("is empty when nothing is stale", () => {
    expect(staleByCampaign([], NOW).size).toBe(0);
  });
});

describe("fmtWaited", () => {
  it("uses the largest units that matter", () => {
    expect(fmtWaited(45.9)).toBe("45 s");
    expect(fmtWaited(17 * 60 + 5)).toBe("17 min");
    expect(fmtWaited(2 * 3600 + 5 * 60)).toBe("2 h 05 min");
    expect(fmtWaited(3 * 86400 + 4 * 3600 + 59)).toBe("3 d 4 h");
  });
});
