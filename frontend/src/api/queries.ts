/** The dashboard's reads and writes as react-query hooks, and the live-event subscription. */
import { useMutation, useQueries, useQuery, useQueryClient } from "@tanstack/react-query";
import { useEffect, useState } from "react";
import { api, unwrap } from "./client";
import type { paths } from "./schema";
import { followEvents, type LiveState } from "./live";
import type { CampaignSpecIn } from "./types";

const REFRESH_MS = 400;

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

/** Every policy trial of a run (the learning curve's scatter), re-walks left out. */
export function usePolicyTrials(id: number, runKey: number) {
  return useTrials(id, { run_key: runKey, purpose: "policy", limit: 10_000 });
}

/** A campaign's runs and iterations together: the charts need both. */
function learningQuery(id: number) {
  return {
    queryKey: [...keys.campaign(id), "learning"],
    queryFn: async () => {
      const path = { campaign_id: id };
      const [runs, iterations] = await Promise.all([
        api.GET("/api/campaigns/{campaign_id}/runs", { params: { path } }).then(unwrap),
        api.GET("/api/campaigns/{campaign_id}/iterations", { params: { path } }).then(unwrap),
      ]);
      return { runs, iterations };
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
  return useQuery({
    queryKey: [...keys.campaign(id), "trials", "page", limit],
    placeholderData: (previous) => previous,
    queryFn: async () => {
      const result = await api.GET("/api/campaigns/{campaign_id}/trials", {
        params: { path: { campaign_id: id }, query: { order: "-id", limit } },
      });
      const trials = unwrap(result);
      const total = Number(result.response.headers.get("X-Total-Count") ?? trials.length);
      return { trials, total };
    },
  });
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

export async function createCampaign(spec: CampaignSpecIn, start: boolean, studyId: number | null = null) {
  const query = studyId === null ? { start } : { start, study_id: studyId };
  return api.POST("/api/campaigns", { body: spec, params: { query } });
}

/**
 * Follows the server's live events (of one campaign, or of all with null) and refetches what they
 * touch, so pages update without reloading; returns the connection state for a "live" dot.
 */
export function useLive(campaignId: number | null): LiveState {
  const client = useQueryClient();
  const [state, setState] = useState<LiveState>("connecting");
  useEffect(() => {
    const abort = new AbortController();
    const url = campaignId === null ? "/api/events" : `/api/campaigns/${campaignId}/events`;
    // Many events arrive per iteration (one per trial): refetch at most every REFRESH_MS.
    const touched = new Set<number>();
    let timer: ReturnType<typeof setTimeout> | null = null;
    const flush = () => {
      timer = null;
      void client.invalidateQueries({ queryKey: keys.campaigns });
      for (const id of touched) void client.invalidateQueries({ queryKey: keys.campaign(id) });
      void client.invalidateQueries({ queryKey: keys.trials });
      touched.clear();
    };
    void followEvents(
      url,
      (event) => {
        if (campaignId !== null) touched.add(campaignId);
        try {
          const payload = JSON.parse(event.data) as { campaign_id?: number | null };
          if (typeof payload.campaign_id === "number") touched.add(payload.campaign_id);
        } catch {
          // not JSON (a keep-alive): refresh what this page shows
        }
        timer ??= setTimeout(flush, REFRESH_MS);
      },
      setState,
      abort.signal,
    );
    return () => {
      abort.abort();
      if (timer) clearTimeout(timer);
    };
  }, [campaignId, client]);
  return state;
}

export function exportUrl(id: number, format: "csv" | "json"): string {
  return `/api/campaigns/${id}/export.${format}`;
}
