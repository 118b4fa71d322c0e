import { describe, expect, it } from "vitest";
import type { Iteration, Trial, TrialPointRow } from "../api/types";
import { applyIterationEvents, applyPointEvents, applyTrialEvents, mergeNewPoints, mergeNewTrials, newestTrialId, parseLiveEvent, type IterationEvent, type TrialEvent } from "./liveEvents";

const trial = (id: number, over: Partial<Trial> = {}): Trial => ({
  id, campaign_id: 1, run_key: 0, iteration: 1, policy_index: id, proposal: 0, status: "queued", values: {}, perturbation: {},
  seed: id, attempts: 0, failures: 0, worker_id: null, lease_expires_at: null, metrics: null, fitness: null, error: null,
  counted: false, purpose: "policy", created_at: "2026-01-01T00:00:00Z", finished_at: null, ...over,
});

const walked = (trialId: number, fitness: number, id = 100 + trialId): TrialEvent => ({
  id, campaign_id: 1, created_at: "2026-01-01T00:00:01Z", kind: "trial", trial_id: trialId, run: 0, iteration: 1,
  policy_index: trialId, purpose: "policy", status: "succeeded", fitness, error: null,
  metrics: {
    fell: false, fall_time_s: null, d_re_m: 1, e_m: 0.1, mean_path_error_m: 0.05, L: 2, P: 0.5, fitness,
    turned_rad: 0, sim_time_s: 2, wall_time_s: 0.5, fitness_name: "paper", drive_cost: null,
  },
  attempts: 1, failures: 0, counted: true, finished_at: "2026-01-01T00:00:01Z",
});

describe("live events", () => {
  it("patch the rows they name with their last state, and keep the list when none is named", () => {
    const list = [trial(1), trial(2)];
    const next = applyTrialEvents(list, [walked(2, 0.5), walked(2, 0.75, 200)]);
    expect(next[0]).toBe(list[0]);
    expect(next[1]).toMatchObject({ id: 2, status: "succeeded", fitness: 0.75, counted: true, attempts: 1 });
    expect(applyTrialEvents(list, [walked(9, 1)])).toBe(list);
  });

  it("merge new trials as the server lists them: by filter, order and limit", () => {
    const fresh = [trial(3), trial(4, { purpose: "rewalk" }), trial(5)];
    expect(mergeNewTrials([trial(2), trial(1)], fresh, { order: "-id", limit: 3 })).toEqual({
      trials: [trial(5), trial(4, { purpose: "rewalk" }), trial(3)], added: 3,
    });
    expect(mergeNewTrials([trial(1)], fresh, { purpose: "policy", limit: 10 })?.trials.map((t) => t.id)).toEqual([1, 3, 5]);
    expect(mergeNewTrials([trial(1)], fresh, { order: "-fitness" })).toBeNull();
  });

  it("close an iteration with its report's figures", () => {
    const open: Iteration = {
      id: 7, run_key: 0, iteration: 1, status: "open", n_policies: 2, mean_fitness: null, best_walk_fitness: null,
      experiments: null, report: null, opened_at: "2026-01-01T00:00:00Z", closed_at: null, x_fitness: null, x_fitness_sd: null,
    };
    const closed: IterationEvent = {
      id: 9, campaign_id: 1, created_at: "2026-01-01T00:01:00Z", kind: "iteration", run: 0, iteration: 1, status: "closed",
      n_policies: 2, mean_fitness: 0.5, best_walk_fitness: 0.8, experiments: 2,
      report: {
        run_id: 0, iteration: 1, n_policies: 2, x_before: { X_tot: 0.04 }, x_after: { X_tot: 0.05 }, mean_fitness: 0.5,
        f_minus: {}, f_zero: {}, f_plus: {}, gradient: {}, relevance: {}, relevant: ["X_tot"], frozen_now: [],
        best_fitness: 0.8, best_values: { X_tot: 0.05 }, experiments: 2, split_into: null, threshold: {}, estimated: {},
      },
    };
    const [next] = applyIterationEvents([open], [closed], [
      { id: 10, campaign_id: 1, created_at: "2026-01-01T00:02:00Z", kind: "rewalk", run: 0, iteration: 1, x_fitness: 0.6, x_fitness_sd: 0.1 },
    ]);
    expect(next).toMatchObject({ id: 7, status: "closed", mean_fitness: 0.5, best_walk_fitness: 0.8, experiments: 2, closed_at: closed.created_at, x_fitness: 0.6 });
  });

  it("read only well-formed events", () => {
    expect(parseLiveEvent({ event: "trial", data: JSON.stringify(walked(1, 1)), id: "101" })?.kind).toBe("trial");
    expect(parseLiveEvent({ event: "message", data: "not json", id: null })).toBeNull();
    expect(parseLiveEvent({ event: "x", data: '{"kind":"other","id":1}', id: "1" })).toBeNull();
  });
});

describe("scatter points", () => {
  const point = (id: number, over: Partial<TrialPointRow> = {}): TrialPointRow => ({
    id, run_key: 0, iteration: 1, policy_index: id, fitness: null, fell: false, ...over,
  });
  const fall = (trialId: number): TrialEvent => {
    const e = walked(trialId, 0.1);
    return { ...e, metrics: e.metrics && { ...e.metrics, fell: true } };
  };

  it("take the trial events' last fitness and fall, and keep the list when none is named", () => {
    const list = [point(1), point(2)];
    const next = applyPointEvents(list, [walked(2, 0.5), fall(2)]);
    expect(next[0]).toBe(list[0]);
    expect(next[1]).toEqual(point(2, { fitness: 0.1, fell: true }));
    expect(applyPointEvents(next, [walked(2, 0.75)])[1]).toEqual(point(2, { fitness: 0.75, fell: false }));
    expect(applyPointEvents(list, [walked(9, 1)])).toBe(list);
  });

  it("append the new policy trials they lack, re-walks left out", () => {
    const list = [point(1)];
    const fresh = [trial(1), trial(2, { purpose: "rewalk" }), trial(3, { iteration: 2, policy_index: 0 })];
    expect(mergeNewPoints(list, fresh)).toEqual({ points: [point(1), point(3, { iteration: 2, policy_index: 0 })], added: 1 });
    expect(mergeNewPoints(list, [trial(1)]).points).toBe(list);
    expect(newestTrialId([list, [trial(7)]])).toBe(7);
  });
});
