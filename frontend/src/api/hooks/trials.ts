/** A campaign's trial lists (filtered, or paged newest first) and one trial's reads. */
import { useQuery, useQueryClient } from "@tanstack/react-query";
import { api, unwrap } from "../client";
import type { TrialPage } from "../liveCache";
import { queryKeys, type TrialQuery } from "../queryKeys";

export function useTrials(id: number, filter: TrialQuery = {}) {
  return useQuery({
    queryKey: queryKeys.trials(id, filter),
    queryFn: async () =>
      unwrap(await api.GET("/api/campaigns/{campaign_id}/trials", { params: { path: { campaign_id: id }, query: filter } })),
  });
}

/** One page of a campaign's trials, newest first, and how many there are in all (X-Total-Count). */
export function pagedTrialsQuery(id: number, limit: number) {
  return {
    queryKey: queryKeys.trialPage(id, limit),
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

export function usePagedTrials(id: number, limit: number) {
  return useQuery({ ...pagedTrialsQuery(id, limit), placeholderData: (previous) => previous });
}

const trialPath = (id: number) => ({ params: { path: { trial_id: id } } });

export function useTrial(id: number) {
  return useQuery({
    queryKey: queryKeys.trial(id),
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}", trialPath(id))),
  });
}

/** A real trial's audit trail (every operator entry), readable by any role. */
export function useTrialScores(id: number, enabled: boolean) {
  return useQuery({
    queryKey: queryKeys.trialScores(id),
    enabled,
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}/scores", trialPath(id))),
  });
}

/** The walk seen from above: intended path, centre-of-mass track and e. */
export function useTrialPath(id: number, enabled: boolean) {
  return useQuery({
    queryKey: queryKeys.trialPath(id),
    enabled,
    staleTime: Infinity,
    queryFn: async () => unwrap(await api.GET("/api/trials/{trial_id}/path", trialPath(id))),
  });
}

/** After a trial's entry changed (a correction): reread the trials and that campaign. */
export function useTrialChanged() {
  const client = useQueryClient();
  return (campaignId: number) => {
    void client.invalidateQueries({ queryKey: queryKeys.allTrials });
    void client.invalidateQueries({ queryKey: queryKeys.campaign(campaignId) });
  };
}
