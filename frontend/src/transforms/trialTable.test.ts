import { describe, expect, it } from "vitest";
import { filterTrials, NO_TRIAL_FILTER, nextSort, paramsFromTrialFilter, trialFilterFromParams, type TableTrial } from "./trialTable";

const t = (id: number, iteration: number, fitness: number | null, fell: boolean | null, a: number, status = "succeeded"): TableTrial => ({
  id, iteration, policy_index: id % 3, status, fitness, values: { a }, metrics: fell === null ? null : { fell, d_re_m: id / 10 },
});
const trials = [t(1, 1, 0.5, false, 3), t(2, 1, 0.2, true, 1), t(3, 2, 0.8, false, 2), t(4, 2, null, null, 5, "queued")];
const ids = (list: TableTrial[]) => list.map((x) => x.id);

describe("filterTrials", () => {
  it("lists newest first by default", () => {
    expect(ids(filterTrials(trials, NO_TRIAL_FILTER))).toEqual([4, 3, 2, 1]);
  });
  it("filters by iteration, status and fall", () => {
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, iteration: "2" }))).toEqual([4, 3]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, status: "queued" }))).toEqual([4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, fell: "yes" }))).toEqual([2]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, fell: "no" }))).toEqual([3, 1]);
  });
  it("keeps an F range typed with a comma or a point; unscored trials are out of any range", () => {
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, fMin: "0,3" }))).toEqual([3, 1]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, fMin: "0.3", fMax: "0,6" }))).toEqual([1]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, fMax: "1,000" }))).toEqual([4, 3, 2, 1]); // unreadable: no bound
  });
  it("sorts by F, distance, fell or a parameter, nulls last either way", () => {
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "fitness", descending: true } }))).toEqual([3, 1, 2, 4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "fitness", descending: false } }))).toEqual([2, 1, 3, 4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "distance", descending: true } }))).toEqual([3, 2, 1, 4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "fell", descending: true } }))).toEqual([2, 3, 1, 4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "p:a", descending: false } }))).toEqual([2, 3, 1, 4]);
    expect(ids(filterTrials(trials, { ...NO_TRIAL_FILTER, sort: { key: "status", descending: false } }))).toEqual([4, 3, 2, 1]);
  });
});

describe("the URL", () => {
  it("round-trips a filter and leaves the defaults out", () => {
    const filter = { iteration: "2", status: "succeeded", fell: "no" as const, fMin: "0,5", fMax: "", sort: { key: "p:X_tot" as const, descending: true } };
    const params = paramsFromTrialFilter(filter);
    expect(params).toEqual({ iteration: "2", status: "succeeded", fell: "no", fmin: "0,5", sort: "-p:X_tot" });
    expect(trialFilterFromParams(new URLSearchParams(params))).toEqual(filter);
    expect(paramsFromTrialFilter(NO_TRIAL_FILTER)).toEqual({});
    expect(trialFilterFromParams(new URLSearchParams("fell=maybe"))).toEqual(NO_TRIAL_FILTER);
  });
  it("a header click sorts numbers largest first, then flips", () => {
    expect(nextSort(NO_TRIAL_FILTER.sort, "fitness")).toEqual({ key: "fitness", descending: true });
    expect(nextSort({ key: "fitness", descending: true }, "fitness")).toEqual({ key: "fitness", descending: false });
    expect(nextSort(NO_TRIAL_FILTER.sort, "iteration")).toEqual({ key: "iteration", descending: false });
  });
});
