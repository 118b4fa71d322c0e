import { describe, expect, it } from "vitest";
import { filterCampaigns, filterFromParams, NO_FILTER, paramsFromFilter, type ListedCampaign } from "./campaignList";

const c = (id: number, name: string, status: ListedCampaign["status"], algorithm: ListedCampaign["algorithm"], best: number | null): ListedCampaign => ({
  id,
  name,
  status,
  algorithm,
  best_fitness: null,
  best_walk_fitness: best,
});
const list = [c(1, "PG, paper", "finished", "pg", 0.5), c(2, "PGPR, paper", "running", "pgpr", 0.7), c(3, "PG, paper", "paused", "pg", null)];

describe("filterCampaigns", () => {
  it("sorts newest first by default", () => {
    expect(filterCampaigns(list, NO_FILTER).map((x) => x.id)).toEqual([3, 2, 1]);
  });
  it("filters by status and algorithm", () => {
    expect(filterCampaigns(list, { ...NO_FILTER, algorithm: "pg" }).map((x) => x.id)).toEqual([3, 1]);
    expect(filterCampaigns(list, { ...NO_FILTER, status: "running" }).map((x) => x.id)).toEqual([2]);
  });
  it("searches names and ids", () => {
    expect(filterCampaigns(list, { ...NO_FILTER, q: "pgpr" }).map((x) => x.id)).toEqual([2]);
    expect(filterCampaigns(list, { ...NO_FILTER, q: "#3" }).map((x) => x.id)).toEqual([3]);
    expect(filterCampaigns(list, { ...NO_FILTER, q: "pg paper" }).map((x) => x.id)).toEqual([3, 2, 1]);
  });
  it("sorts by the best set's re-walked F where there is one, else by the best single walk", () => {
    const mixed = [{ ...c(1, "a", "finished", "pg", 0.9), best_fitness: 0.6 }, { ...c(2, "b", "finished", "pg", 0.8), best_fitness: 0.7 }, c(3, "real", "finished", "pg", 0.65)];
    expect(filterCampaigns(mixed, { ...NO_FILTER, sort: "best" }).map((x) => x.id)).toEqual([2, 3, 1]);
  });
  it("sorts by best fitness and by name", () => {
    expect(filterCampaigns(list, { ...NO_FILTER, sort: "best" }).map((x) => x.id)).toEqual([2, 1, 3]);
    expect(filterCampaigns(list, { ...NO_FILTER, sort: "name" }).map((x) => x.id)).toEqual([1, 3, 2]);
  });
  it("round-trips through the URL", () => {
    const f = { q: "pg", status: "paused", algorithm: "pg", sort: "best" as const, archived: true };
    expect(paramsFromFilter(f)).toMatchObject({ archived: "1" });
    expect(filterFromParams(new URLSearchParams(paramsFromFilter(f)))).toEqual(f);
    expect(paramsFromFilter(NO_FILTER)).toEqual({});
  });
});
