/** A finished campaign's outcome, the parameter set to put on the robot, as one card with its
 * download; and a best set in words. */
import { useQuery } from "@tanstack/react-query";
import { useState } from "react";
import { api, download, unwrap } from "../api/client";
import { queryKeys } from "../api/queryKeys";
import type { BestSet, Campaign } from "../api/types";
import { fmt } from "./format";

/** "X^3 of run 1, re-walked F 1.234 ± 0.050" or "final X^6, its policies' mean F 0.987". */
export function describeBest(best: BestSet | null): string {
  if (best === null) return "no best set yet";
  const where = `X^${best.iteration}${best.run_key ? ` of run ${best.run_name}` : ""}`;
  if (best.rule === "best_rewalked") return `${where}, re-walked F ${fmt(best.fitness)} ± ${fmt(best.fitness_sd)}`;
  const mean = best.policies_mean_fitness;
  return `final ${where}${mean === null ? "" : `, its policies' mean F ${fmt(mean)}`}`;
}

export function OutcomeCard({ campaign }: { campaign: Campaign }) {
  const finished = campaign.status === "finished";
  const outcome = useQuery({
    queryKey: queryKeys.outcome(campaign.id, campaign.status),
    enabled: finished,
    queryFn: async () => unwrap(await api.GET("/api/campaigns/{campaign_id}/outcome", { params: { path: { campaign_id: campaign.id } } })),
  });
  const [failed, setFailed] = useState<string | null>(null);
  if (!finished || !outcome.data) return null;
  const best = outcome.data;
  const why =
    best.rule === "best_rewalked"
      ? "the X^i whose re-walks on held-out seeds scored the best mean F (not the luckiest single walk)"
      : "no re-walks measure an X^i here, so it is the final X^i, where the learning ended";
  return (
    <section className="card outcome" aria-label="Outcome" data-testid="outcome">
      <h2>Outcome: the set to put on the robot</h2>
      <p>
        <strong data-testid="outcome-where">{describeBest(best)}</strong> <span className="muted">— {why}.</span>
      </p>
      <div className="table-wrap">
        <table data-testid="outcome-table">
          <thead><tr><th>Parameter</th><th className="num">Value</th></tr></thead>
          <tbody>
            {Object.entries(best.parameters).map(([name, value]) => (
              <tr key={name} data-parameter={name}><td className="mono">{name}</td><td className="num mono">{value.toPrecision(6)}</td></tr>
            ))}
          </tbody>
        </table>
      </div>
      <div className="form-actions" style={{ marginTop: "0.75rem" }}>
        <button
          type="button"
          onClick={() =>
            void download(`/api/campaigns/${campaign.id}/outcome.json`, `campaign-${campaign.id}-outcome.json`).catch(() =>
              setFailed("The download failed: the server cannot be reached. Try again."),
            )
          }
        >
          Download the outcome (JSON)
        </button>
        {failed && <span className="field-error" role="alert">{failed}</span>}
      </div>
    </section>
  );
}
