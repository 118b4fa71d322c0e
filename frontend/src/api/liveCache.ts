/**
 * One campaign's live events applied to the react-query cache: each event carries its row's new
 * state, so a page patches what it holds, fetches only the rows created since (`?after=`), and
 * never rereads a whole campaign for a trial. A list fetched while events arrive gets those
 * events again when it lands (its snapshot may predate them).
 */
import type { Query, QueryClient } from "@tanstack/react-query";
import {
  applyIterationEvents,
  applyPointEvents,
  applyRunRewalks,
  applyTrialEvents,
  mergeNewPoints,
  mergeNewTrials,
  newestTrialId,
  type LiveEvent,
  type TrialEvent,
  type TrialFilter,
} from "../transforms/liveEvents";
import { api, unwrap } from "./client";
import { queryKeys, type CampaignPart } from "./queryKeys";
import type { Iteration, Run, Trial, TrialPointRow } from "./types";

export interface Learning {
  runs: Run[];
  iterations: Iteration[];
  /** The last event before the lists were read (X-Last-Event-Id): follow the stream after it. */
  lastEventId: number;
}
export interface TrialPage {
  trials: Trial[];
  total: number;
}
type TrialData = Trial[] | TrialPage;
/** The parts of a campaign's cache that live events patch: trial lists, the scatter's points, runs and iterations. */
type Part = Exclude<CampaignPart, "summary">;
const PARTS: readonly Part[] = ["trials", "points", "learning"];

/** A trial status after which a fresh trial of the same policy is queued. */
const REPROPOSED = new Set(["failed", "invalidated"]);

const listOf = (data: TrialData): Trial[] => (Array.isArray(data) ? data : data.trials);

export class LiveCache {
  private readonly pending = new Map<string, LiveEvent[]>();
  private readonly unsubscribe: () => void;
  private delta: Promise<void> | null = null;
  private deltaAgain = false;
  /** Events that came while new rows were being read: applied again to them. */
  private duringDelta: LiveEvent[] = [];

  constructor(
    private readonly client: QueryClient,
    private readonly campaignId: number,
  ) {
    // A list that was fetching when events came: apply them again to what it fetched.
    this.unsubscribe = client.getQueryCache().subscribe((event) => {
      if (event.type !== "updated") return;
      const waiting = this.pending.get(event.query.queryHash);
      if (!waiting || event.query.state.fetchStatus === "fetching") return;
      this.pending.delete(event.query.queryHash);
      if (event.action.type === "success") this.patch(event.query, waiting);
    });
  }

  close(): void {
    this.unsubscribe();
  }

  private get prefix() {
    return queryKeys.campaign(this.campaignId);
  }

  private queries(...parts: readonly Part[]): Query[] {
    return parts.flatMap((part) => this.client.getQueryCache().findAll({ queryKey: queryKeys.part(this.campaignId, part) }));
  }

  /** The trials (whole, or as points) that the lists hold. */
  private held(lists: readonly Query[]): { id: number }[][] {
    return lists.map((q) => (q.queryKey[2] === "points" ? (q.state.data as TrialPointRow[]) : listOf(q.state.data as TrialData)));
  }

  /** Apply one batch of events (oldest first). */
  apply(events: readonly LiveEvent[]): void {
    if (events.length === 0) return;
    const client = this.client;
    if (this.delta) this.duringDelta.push(...events);
    if (events.some((e) => e.kind === "campaign")) {
      // Start, pause, resume, cancel, finish: rare, and they touch many rows (a cancel).
      void client.invalidateQueries({ queryKey: this.prefix });
      void client.invalidateQueries({ queryKey: queryKeys.campaigns });
      return;
    }
    void client.invalidateQueries({ queryKey: queryKeys.summary(this.campaignId) });
    for (const query of this.queries(...PARTS)) this.patch(query, events, true);
    const trials = events.filter((e): e is TrialEvent => e.kind === "trial");
    for (const e of trials) void client.invalidateQueries({ queryKey: queryKeys.trial(e.trial_id), exact: true });
    const iterations = events.some((e) => e.kind === "iteration");
    if (iterations) void client.invalidateQueries({ queryKey: queryKeys.campaigns, exact: true });
    const newest = newestTrialId(this.held(this.queries("trials", "points").filter((q) => q.state.data !== undefined)));
    if (iterations || trials.some((e) => e.trial_id > newest || REPROPOSED.has(e.status))) this.fetchNew(iterations);
  }

  /** Apply `events` to one cached query; remember them when it is fetching. */
  private patch(query: Query, events: readonly LiveEvent[], remember = false): void {
    if (remember && query.state.fetchStatus === "fetching") {
      this.pending.set(query.queryHash, [...(this.pending.get(query.queryHash) ?? []), ...events]);
    }
    const data = query.state.data;
    if (data === undefined) return;
    const part = query.queryKey[2];
    const trials = events.filter((e) => e.kind === "trial");
    if (part === "trials") {
      this.client.setQueryData<TrialData>(query.queryKey, (old) =>
        old === undefined ? old : Array.isArray(old) ? applyTrialEvents(old, trials) : { ...old, trials: applyTrialEvents(old.trials, trials) },
      );
    } else if (part === "points") {
      this.client.setQueryData<TrialPointRow[]>(query.queryKey, (old) => old && applyPointEvents(old, trials));
    } else if (part === "learning") {
      const changes = events.filter((e) => e.kind === "iteration");
      const rewalks = events.filter((e) => e.kind === "rewalk");
      this.client.setQueryData<Learning>(query.queryKey, (old) =>
        old === undefined
          ? old
          : { ...old, runs: applyRunRewalks(old.runs, rewalks), iterations: applyIterationEvents(old.iterations, changes, rewalks) },
      );
    }
  }

  /** Read the rows created since the lists were read (`?after=`), once at a time. */
  private fetchNew(iterations: boolean): void {
    if (this.delta) {
      this.deltaAgain = true;
      return;
    }
    this.delta = (iterations ? Promise.all([this.newIterations(), this.newTrials()]) : this.newTrials())
      .catch(() => this.client.invalidateQueries({ queryKey: this.prefix }))
      .then(() => {
        this.delta = null;
        const missed = this.duringDelta.splice(0);
        for (const query of this.queries(...PARTS)) this.patch(query, missed);
        if (this.deltaAgain) {
          this.deltaAgain = false;
          this.fetchNew(true);
        }
      });
  }

  private async newTrials(): Promise<void> {
    const lists = this.queries("trials", "points").filter((q) => q.state.data !== undefined);
    if (lists.length === 0) return;
    const after = newestTrialId(this.held(lists));
    const fresh = unwrap(
      await api.GET("/api/campaigns/{campaign_id}/trials", {
        params: { path: { campaign_id: this.campaignId }, query: { after, order: "id", limit: 10_000 } },
      }),
    );
    for (const query of lists) {
      if (query.queryKey[2] === "points") {
        const merged = mergeNewPoints(query.state.data as TrialPointRow[], fresh);
        if (merged.added > 0) this.client.setQueryData<TrialPointRow[]>(query.queryKey, merged.points);
        continue;
      }
      const [, , , filter, limit] = query.queryKey as [string, number, string, TrialFilter | "page", number?];
      const asked: TrialFilter = filter === "page" ? { order: "-id", limit } : filter;
      const data = query.state.data as TrialData;
      const merged = mergeNewTrials(listOf(data), fresh, asked);
      if (merged === null) void this.client.invalidateQueries({ queryKey: query.queryKey, exact: true });
      else if (merged.added > 0)
        this.client.setQueryData<TrialData>(query.queryKey, (old) =>
          old === undefined || Array.isArray(old) ? merged.trials : { trials: merged.trials, total: old.total + merged.added },
        );
    }
  }

  private async newIterations(): Promise<void> {
    const [query] = this.queries("learning");
    const held = query?.state.data as Learning | undefined;
    if (!query || !held) return;
    const path = { campaign_id: this.campaignId };
    const after = Math.max(0, ...held.iterations.map((it) => it.id));
    const [runs, fresh] = await Promise.all([
      api.GET("/api/campaigns/{campaign_id}/runs", { params: { path } }).then(unwrap),
      api.GET("/api/campaigns/{campaign_id}/iterations", { params: { path, query: { after } } }).then(unwrap),
    ]);
    this.client.setQueryData<Learning>(query.queryKey, (old) => {
      if (old === undefined) return old;
      const known = new Set(old.iterations.map((it) => it.id));
      const iterations = [...old.iterations, ...fresh.filter((it) => !known.has(it.id))];
      iterations.sort((a, b) => a.run_key - b.run_key || a.iteration - b.iteration);
      return { ...old, runs, iterations };
    });
  }
}
