/** The dashboard's reads and writes as react-query hooks, and the live-event subscription. */
import { useMutation, usePrefetchQuery, useQueries, useQuery, useQueryClient } from "@tanstack/react-query";
import { useEffect, useRef, useState } from "react";
import { api, unwrap } from "./client";
import type { paths } from "./schema";
import { followEvents, type LiveState } from "./live";
import { LiveCache, type Learning, type TrialPage } from "./liveCache";
import { parseLiveEvent, type LiveEvent } from "../transforms/liveEvents";
import type { CampaignSpecIn } from "./types";

const REFRESH_MS = 400;
/** A burst of events (one per trial) is applied together, at most this often. */
const APPLY_MS = 250;

export type CampaignAction = "start" | "pause" | "resume" | "cancel";

export const keys = {
  campaigns: ["campaigns"] as const,
  /** Under "campaigns", so that the live refetch of the campaign list refreshes the studies too. */
  studies: ["campaigns", "studies"] as const,
  study: (id: number) => ["campaigns", "studies", id] as const,
  campaign: (id: number) => ["campaign", id] as const,
  trials: ["trial"] as const,
};

export function useCampaigns() {
  return useQuery({
    queryKey: keys.campaigns,
    queryFn: async () => unwrap(await api.GET("/api/campaigns")),
  });
}

export function useCampaign(id: number) {
  return useQuery({
    queryKey: [...keys.campaign(id), "summary"],
    queryFn: async () =>
      unwrap(await api.GET("/api/campaigns/{campaign_id}", { params: { path: { campaign_id: id } } })),
  });
}

/** The studies (groups of campaigns read together), newest first. */
export function useStudies() {
  return useQuery({
    queryKey: keys.studies,
    queryFn: async () => unwrap(await api.GET("/api/studies")),
  });
}

/** A study with its campaigns. */
export function useStudy(id: number) {
  return useQuery({
    queryKey: keys.study(id),
    queryFn: async () => unwrap(await api.GET("/api/studies/{study_id}", { params: { path: { study_id: id } } })),
  });
}

/** Every policy trial of a campaign as a scatter point: the learning curve (of each run) and the run tree. */
function trialPointsQuery(id: number) {
  return {
    queryKey: [...keys.campaign(id), "points"],
    queryFn: async () =>
      unwrap(await api.GET("/api/campaigns/{campaign_id}/trial-points", { params: { path: { campaign_id: id } } })),
  };
}

export function useTrialPoints(id: number) {
  return useQuery(trialPointsQuery(id));
}

/** Start reading a campaign page's lists with the campaign, not once the learning data is in. */
export function usePrefetchCampaignLists(id: number, pageLimit: number) {
  usePrefetchQuery(trialPointsQuery(id));
  usePrefetchQuery(pagedTrialsQuery(id, pageLimit));
}

/** A campaign's runs and iterations together (the charts need both), and the event they are current to. */
function learningQuery(id: number) {
  return {
    queryKey: [...keys.campaign(id), "learning"],
    queryFn: async (): Promise<Learning> => {
      const path = { campaign_id: id };
      const [runs, listed] = await Promise.all([
        api.GET("/api/campaigns/{campaign_id}/runs", { params: { path } }).then(unwrap),
        api.GET("/api/campaigns/{campaign_id}/iterations", { params: { path } }),
      ]);
      const lastEventId = Number(listed.response.headers.get("X-Last-Event-Id") ?? 0);
      return { runs, iterations: unwrap(listed), lastEventId };
    },
  };
}

export function useLearning(id: number) {
  return useQuery(learningQuery(id));
}

/** The learning data of several campaigns at once (the compare page). */
export function useLearningOf(ids: readonly number[]) {
  return useQueries({ queries: ids.map(learningQuery) });
}

export type TrialQuery = NonNullable<paths["/api/campaigns/{campaign_id}/trials"]["get"]["parameters"]["query"]>;

export function useTrials(id: number, filter: TrialQuery = {}) {
  return useQuery({
    queryKey: [...keys.campaign(id), "trials", filter],
    queryFn: async () =>
      unwrap(
        await api.GET("/api/campaigns/{campaign_id}/trials", {
          params: { path: { campaign_id: id }, query: filter },
        }),
      ),
  });
}

/** One page of a campaign's trials, newest first, and how many there are in all (X-Total-Count). */
export function usePagedTrials(id: number, limit: number) {
  return useQuery({ ...pagedTrialsQuery(id, limit), placeholderData: (previous) => previous });
}

function pagedTrialsQuery(id: number, limit: number) {
  return {
    queryKey: [...keys.campaign(id), "trials", "page", limit],
    queryFn: async (): Promise<TrialPage> => {
      const result = await api.GET("/api/campaigns/{campaign_id}/trials", {
        params: { path: { campaign_id: id }, query: { order: "-id", limit } },
      });
      const trials = unwrap(result);
      const total = Number(result.response.headers.get("X-Total-Count") ?? trials.length);
      return { trials, total };
    },
  };
}

/** A real trial's audit trail (every operator entry), readable by any role. */
export function useTrialScores(id: number, enabled: boolean) {
  return useQuery({
    queryKey: [...keys.trials, id, "scores"],
    enabled,
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}/scores", { params: { path: { trial_id: id } } })),
  });
}

/** The walk seen from above: intended path, centre-of-mass track and e. */
export function useTrialPath(id: number, enabled: boolean) {
  return useQuery({
    queryKey: [...keys.trials, id, "path"],
    enabled,
    staleTime: Infinity,
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}/path", { params: { path: { trial_id: id } } })),
  });
}

export function useTrial(id: number) {
  return useQuery({
    queryKey: [...keys.trials, id],
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}", { params: { path: { trial_id: id } } })),
  });
}

export function useDefaultSpec() {
  return useQuery({
    queryKey: ["defaults"],
    queryFn: async () => unwrap(await api.GET("/api/campaigns/defaults")),
    staleTime: Infinity,
  });
}

/** The lab's example specs (examples/*.yaml), each complete: the create form's starting points. */
export function useExamples() {
  return useQuery({
    queryKey: ["examples"],
    queryFn: async () => unwrap(await api.GET("/api/examples")),
  });
}

export function useCampaignAction(id: number) {
  const client = useQueryClient();
  return useMutation({
    mutationFn: async (action: CampaignAction) =>
      unwrap(
        await api.POST("/api/campaigns/{campaign_id}/{action}", {
          params: { path: { campaign_id: id, action } },
        }),
      ),
    onSuccess: () => {
      void client.invalidateQueries({ queryKey: keys.campaign(id) });
      void client.invalidateQueries({ queryKey: keys.campaigns });
    },
  });
}

/** Creates a campaign (in a study, branched from a parent: its lineage, if given). */
export async function createCampaign(spec: CampaignSpecIn, start: boolean, studyId: number | null = null, parentId: number | null = null) {
  const query = { start, ...(studyId === null ? {} : { study_id: studyId }), ...(parentId === null ? {} : { parent_id: parentId }) };
  return api.POST("/api/campaigns", { body: spec, params: { query } });
}

/**
 * Follows the server's live events (of one campaign, or of all with null) and brings the cache up
 * to date; returns the connection state for a "live" dot. A campaign's events are applied to what
 * the page holds (LiveCache); the campaign list is refetched, at most every REFRESH_MS. `after`:
 * follow the events after this id (a list's lastEventId), none yet (null: wait for it), or from
 * now (undefined). A reconnect resumes after the last event seen.
 */
export function useLive(campaignId: number | null, after?: number | null): LiveState {
  const client = useQueryClient();
  const [state, setState] = useState<LiveState>("connecting");
  // The first cursor of this campaign: a later refetch's lastEventId must not restart the stream.
  const start = useRef({ campaignId, after });
  if (start.current.campaignId !== campaignId || start.current.after === null) start.current = { campaignId, after };
  const waiting = start.current.after === null;
  useEffect(() => {
    if (waiting) return;
    const abort = new AbortController();
    const url = campaignId === null ? "/api/events" : `/api/campaigns/${campaignId}/events`;
    const cache = campaignId === null ? null : new LiveCache(client, campaignId);
    let batch: LiveEvent[] = [];
    let timer: ReturnType<typeof setTimeout> | null = null;
    const flush = () => {
      timer = null;
      const events = batch.splice(0);
      if (cache) cache.apply(events);
      else void client.invalidateQueries({ queryKey: keys.campaigns });
    };
    void followEvents(
      url,
      start.current.after ?? null,
      (event) => {
        const parsed = parseLiveEvent(event);
        if (!parsed) return;
        batch.push(parsed);
        timer ??= setTimeout(flush, cache ? APPLY_MS : REFRESH_MS);
      },
      setState,
      abort.signal,
    );
    return () => {
      abort.abort();
      if (timer) clearTimeout(timer);
      cache?.close();
      batch = [];
    };
  }, [campaignId, client, waiting]);
  return state;
}

export function exportUrl(id: number, format: "csv" | "json"): string {
  return `/api/campaigns/${id}/export.${format}`;
}
