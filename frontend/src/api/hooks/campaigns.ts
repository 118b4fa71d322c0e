/** A campaign's reads and writes: the list, one campaign, its learning lists and scatter, its controls, the create form's sources. */
import { usePrefetchQuery, useQueries, useQuery } from "@tanstack/react-query";
import { api, unwrap } from "../client";
import type { Learning } from "../liveCache";
import { queryKeys } from "../queryKeys";
import type { CampaignSpecIn } from "../types";
import { pagedTrialsQuery } from "./trials";
import { useWrite } from "./write";

export type CampaignAction = "start" | "pause" | "resume" | "cancel";

const path = (id: number) => ({ params: { path: { campaign_id: id } } });

/** The campaign list; with `archived`, the archived campaigns too (`?archived=true`). */
export function useCampaigns(archived = false) {
  return useQuery({
    queryKey: archived ? queryKeys.campaignsWithArchived : queryKeys.campaigns,
    queryFn: async () => unwrap(await api.GET("/api/campaigns", { params: { query: { archived } } })),
  });
}

export function useCampaign(id: number) {
  return useQuery({ queryKey: queryKeys.summary(id), queryFn: async () => unwrap(await api.GET("/api/campaigns/{campaign_id}", path(id))) });
}

/** A campaign with its runs (a branch's parent: its spec and best sets), none for null. */
export function useCampaignWithRuns(id: number | null) {
  return useQuery({
    queryKey: queryKeys.campaignWithRuns(id),
    enabled: id !== null,
    queryFn: async () => {
      const [campaign, runs, outcome] = await Promise.all([
        api.GET("/api/campaigns/{campaign_id}", path(id!)).then(unwrap),
        api.GET("/api/campaigns/{campaign_id}/runs", path(id!)).then(unwrap),
        api.GET("/api/campaigns/{campaign_id}/outcome", path(id!)).then(unwrap),
      ]);
      return { campaign, runs, outcome };
    },
  });
}

/** Every policy trial of a campaign as a scatter point: the learning curve (of each run) and the run tree. */
function trialPointsQuery(id: number) {
  return {
    queryKey: queryKeys.trialPoints(id),
    queryFn: async () => unwrap(await api.GET("/api/campaigns/{campaign_id}/trial-points", path(id))),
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
    queryKey: queryKeys.learning(id),
    queryFn: async (): Promise<Learning> => {
      const [runs, listed] = await Promise.all([
        api.GET("/api/campaigns/{campaign_id}/runs", path(id)).then(unwrap),
        api.GET("/api/campaigns/{campaign_id}/iterations", path(id)),
      ]);
      const lastEventId = Number(listed.response.headers.get("X-Last-Event-Id") ?? 0);
      return { runs, iterations: unwrap(listed), lastEventId };
    },
  };
}

export function useLearning(id: number) {
  return useQuery(learningQuery(id));
}

/** The learning data of several campaigns at once (the compare page, a study, a campaign's repeats). */
export function useLearningOf(ids: readonly number[]) {
  return useQueries({ queries: ids.map(learningQuery) });
}

export function useCampaignAction(id: number) {
  return useWrite(
    async (action: CampaignAction) => unwrap(await api.POST("/api/campaigns/{campaign_id}/{action}", { params: { path: { campaign_id: id, action } } })),
    queryKeys.campaign(id),
    queryKeys.campaigns,
  );
}

/** Creates a campaign; the answer as it comes (the form shows a 422's messages at their fields). */
/** Creates a campaign (in a study, branched from a parent: its lineage, if given). */
export async function createCampaign(spec: CampaignSpecIn, start: boolean, studyId: number | null = null, parentId: number | null = null) {
  const query = { start, ...(studyId === null ? {} : { study_id: studyId }), ...(parentId === null ? {} : { parent_id: parentId }) };
  return api.POST("/api/campaigns", { body: spec, params: { query } });
}

export function useDefaultSpec() {
  return useQuery({
    queryKey: queryKeys.defaults,
    queryFn: async () => unwrap(await api.GET("/api/campaigns/defaults")),
    staleTime: Infinity,
  });
}

/** The lab's example specs (examples/*.yaml), each complete: the create form's starting points. */
export function useExamples() {
  return useQuery({ queryKey: queryKeys.examples, queryFn: async () => unwrap(await api.GET("/api/examples")) });
}

export function exportUrl(id: number, format: "csv" | "json"): string {
  return `/api/campaigns/${id}/export.${format}`;
}
