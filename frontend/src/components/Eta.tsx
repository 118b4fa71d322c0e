/** Size and time: how many trials a spec makes and about how long on the workers connected (the
 * create form), and a running campaign's ETA (its page, the list). The rule is the server's
 * (backend/services/estimate.py): measured trial times, workers seen within the last lease. */
import { keepPreviousData, useQuery } from "@tanstack/react-query";
import { useDeferredValue } from "react";
import { api, unwrap } from "../api/client";
import { queryKeys } from "../api/queryKeys";
import type { CampaignSpecIn } from "../api/types";

/** "about 40 s", "about 7 min", "about 2 h 05 min". */
export function aboutDuration(seconds: number): string {
  if (seconds < 60) return `about ${Math.max(1, Math.round(seconds))} s`;
  const minutes = Math.round(seconds / 60);
  if (minutes < 60) return `about ${minutes} min`;
  return `about ${Math.floor(minutes / 60)} h ${String(minutes % 60).padStart(2, "0")} min`;
}

const workersText = (n: number) => `${n} worker${n === 1 ? "" : "s"} connected`;

/** The create form's line: "20 trials (12 policy trials + 8 re-walks), about 7 min on 2 workers",
 * and a warning when campaigns of the same set-up and seed exist. */
export function CampaignSize({ spec }: { spec: Record<string, unknown> }) {
  const body = useDeferredValue(JSON.stringify(spec));
  const size = useQuery({
    queryKey: queryKeys.estimate(body),
    queryFn: async () => unwrap(await api.POST("/api/campaigns/estimate", { body: JSON.parse(body) as CampaignSpecIn })),
    placeholderData: keepPreviousData,
    retry: false,
  });
  if (size.isError) return <p className="muted" data-testid="campaign-size">Size: complete the form to see how many trials it makes.</p>;
  const s = size.data;
  if (!s) return null;
  const time =
    s.estimated_s != null
      ? `${aboutDuration(s.estimated_s)} on ${workersText(s.workers)}`
      : s.workers === 0
        ? "no worker connected to run it"
        : `time: once this lab has walked a trial (${workersText(s.workers)})`;
  return (
    <>
      <p className="muted" data-testid="campaign-size" title="trials x the lab's recent time per trial of this length / the workers it can use at once">
        <strong data-testid="campaign-trials">{s.exact ? "" : "up to "}{s.trials} trials</strong> ({s.policies} policy trials + {s.rewalks} re-walks), {time}.
      </p>
      {s.repeats.length > 0 && (
        <p className="notice" role="alert" data-testid="campaign-repeats">
          Campaign{s.repeats.length === 1 ? "" : "s"} {s.repeats.map((id) => `#${id}`).join(", ")} ha{s.repeats.length === 1 ? "s" : "ve"} this
          set-up and this seed: it would walk the very same trials again. For a repeated run, choose another seed.
        </p>
      )}
    </>
  );
}

/** The ETAs of the running campaigns, refreshed every 10 s. */
export function useEtas() {
  return useQuery({
    queryKey: queryKeys.etas,
    queryFn: async () => unwrap(await api.GET("/api/campaigns/eta")),
    refetchInterval: 10_000,
  });
}

export function etaText(eta: { eta_s: number | null; workers: number; remaining_trials: number } | undefined): string | null {
  if (!eta) return null;
  if (eta.eta_s != null) return `ETA ${aboutDuration(eta.eta_s)}`;
  return eta.workers === 0 ? "no worker connected" : null;
}

/** A running campaign's ETA on its page. */
export function EtaLine({ campaignId, running }: { campaignId: number; running: boolean }) {
  const eta = useQuery({
    queryKey: queryKeys.eta(campaignId),
    enabled: running,
    queryFn: async () => unwrap(await api.GET("/api/campaigns/{campaign_id}/eta", { params: { path: { campaign_id: campaignId } } })),
    refetchInterval: 10_000,
  });
  const text = running ? etaText(eta.data) : null;
  if (!text || !eta.data) return null;
  const e = eta.data;
  return (
    <span data-testid="campaign-eta" title={`${e.remaining_trials} trials left, ${e.seconds_per_trial?.toFixed(2) ?? "?"} s a trial (its own), ${e.parallel} at once`}>
      {" · "}{text} ({e.remaining_trials} trials left)
    </span>
  );
}
