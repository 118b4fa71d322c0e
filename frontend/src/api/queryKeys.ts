/**
 * Every react-query key of the dashboard, made here and nowhere else. A campaign's lists sit
 * under `campaign(id)` as `[..., part, ...]` (summary, learning, points, trials), which the live
 * events (liveCache.ts) find, patch and invalidate by part; a trial's reads under `trial(id)`.
 */
import type { paths } from "./schema";

export type TrialQuery = NonNullable<paths["/api/campaigns/{campaign_id}/trials"]["get"]["parameters"]["query"]>;

/** The parts of a campaign's cache, `campaign(id)`'s third element. */
export type CampaignPart = "summary" | "learning" | "points" | "trials";

const campaign = (id: number) => ["campaign", id] as const;
const part = <P extends CampaignPart>(id: number, name: P) => [...campaign(id), name] as const;
const trial = (id: number) => ["trial", id] as const;

export const queryKeys = {
  me: (token: string | null) => ["me", token] as const,
  /** The campaign list; a prefix of the studies, so that the list's live refetch refreshes them too. */
  campaigns: ["campaigns"] as const,
  /** The list with the archived campaigns too (under the list's key: refreshed with it). */
  campaignsWithArchived: ["campaigns", "with-archived"] as const,
  studies: ["campaigns", "studies"] as const,
  study: (id: number) => ["campaigns", "studies", id] as const,
  /** Everything of one campaign (its summary and lists): a campaign event invalidates it whole. */
  campaign,
  part,
  summary: (id: number) => part(id, "summary"),
  learning: (id: number) => part(id, "learning"),
  trialPoints: (id: number) => part(id, "points"),
  trials: (id: number, filter: TrialQuery) => [...part(id, "trials"), filter] as const,
  trialPage: (id: number, limit: number) => [...part(id, "trials"), "page", limit] as const,
  /** Every trial read (`trial(id)` and what hangs under it). */
  allTrials: ["trial"] as const,
  trial,
  trialScores: (id: number) => [...trial(id), "scores"] as const,
  trialPath: (id: number) => [...trial(id), "path"] as const,
  campaignWithRuns: (id: number | null) => ["campaign-with-runs", id] as const,
  /** Size and time (components/Eta.tsx): a spec's estimate, every running campaign's ETA (under
   * the list, so its live refetch refreshes them), one campaign's. */
  estimate: (body: string) => ["estimate", body] as const,
  etas: ["campaigns", "etas"] as const,
  eta: (id: number) => ["eta", id] as const,
  lineage: (id: number) => ["lineage", id] as const,
  outcome: (id: number, status: string) => ["outcome", id, status] as const,
  defaults: ["defaults"] as const,
  examples: ["examples"] as const,
  robots: ["robots"] as const,
  handoffPreview: (robotId: number | null, body: unknown) => ["handoff-preview", robotId, body] as const,
  users: ["admin", "users"] as const,
  tokens: ["admin", "tokens"] as const,
  playbackLink: (trialIds: number[], camera: string | null, offsetM: number) => ["playback-link", trialIds, camera, offsetM] as const,
  operator: {
    all: ["operator"] as const,
    stale: ["operator", "stale"] as const,
    queues: ["operator", "queues"] as const,
    queue: (robotId: number) => ["operator", "queue", robotId] as const,
    trial: (trialId: number) => ["operator", "trial", trialId] as const,
  },
};
