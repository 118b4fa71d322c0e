/** Trials with their status and fitness, and the columns that fit the campaign: a simulated walk's
 * metrics and playback, or a real trial's operator entry (distance, stability, fell, who, when). */
import { Link } from "react-router-dom";
import { realMetrics, simMetrics } from "../api/adapters";
import type { Campaign, Trial } from "../api/types";
import { StatusBadge } from "./bits";
import { fmt, fmtDate } from "./format";

/** "yes (at 3.2 s)" when the simulator timed the fall, "yes" when it did not, "no", or "–" before a result. */
export function fellText(trial: Trial): string {
  if (!trial.metrics) return "–";
  if (!trial.metrics.fell) return "no";
  const at = simMetrics(trial)?.fall_time_s ?? null;
  return at === null ? "yes" : `yes (${fmt(at, 1)} s)`;
}

export function TrialTable({
  trials,
  best,
  kind = "simulated",
  testId = "trial-table",
}: {
  trials: Trial[];
  best?: number | null;
  kind?: Campaign["robot_kind"];
  testId?: string;
}) {
  const real = kind === "real";
  return (
    <div className="table-wrap">
      <table data-testid={testId} className="trial-table">
        <thead>
          <tr>
            <th>Trial</th>
            <th className="num">Run</th>
            <th className="num">Iteration</th>
            <th className="num">Policy</th>
            <th>Status</th>
            {!real && <th className="num">Attempts</th>}
            <th className="num">Fitness</th>
            {real ? (
              <>
                <th className="num" title="measured by the operator">Distance (m)</th>
                <th className="num">Stability</th>
                <th>Fell</th>
                <th>Operator</th>
                <th>Scored</th>
                <th>Note</th>
              </>
            ) : (
              <>
                <th className="num" title="distance walked along the path (m)">d_re (m)</th>
                <th className="num" title="final distance from the path (m)">e (m)</th>
                <th className="num">L</th>
                <th className="num">P</th>
                <th>Fell</th>
                <th>Playback</th>
              </>
            )}
          </tr>
        </thead>
        <tbody>
          {trials.map((t) => {
            const sim = simMetrics(t);
            const entry = realMetrics(t);
            return (
            <tr key={t.id} data-purpose={t.purpose} data-trial-id={t.id}
              className={[best !== undefined && t.fitness !== null && t.fitness === best && t.purpose !== "rewalk" ? "highlight" : "", t.purpose === "rewalk" ? "rewalk" : ""].join(" ").trim()}>
              <td><Link to={`/trials/${t.id}`}>#{t.id}</Link></td>
              <td className="num">{t.run_key}</td>
              <td className="num">{t.iteration}</td>
              <td className="num">{t.purpose === "rewalk" ? <span title={`X^${t.iteration} itself on a held-out seed, counted apart from the experiments`}>re-walk {t.policy_index}</span> : t.policy_index}</td>
              <td><StatusBadge status={t.status} />{t.error && <span className="muted" title={t.error}> ⚠</span>}</td>
              {!real && <td className="num">{t.attempts}</td>}
              <td className="num">{fmt(t.fitness)}</td>
              {real ? (
                <>
                  <td className="num">{fmt(entry?.distance_m, 2)}</td>
                  <td className="num">{entry?.stability ?? "–"}</td>
                  <td>{fellText(t)}</td>
                  <td>{entry?.operator || "–"}</td>
                  <td>{fmtDate(entry?.scored_at)}</td>
                  <td className="wrap">{entry?.note ?? ""}</td>
                </>
              ) : (
                <>
                  <td className="num">{fmt(sim?.d_re_m)}</td>
                  <td className="num">{fmt(sim?.e_m)}</td>
                  <td className="num">{fmt(sim?.L)}</td>
                  <td className="num">{fmt(sim?.P)}</td>
                  <td>{fellText(t)}</td>
                  <td>{t.status === "succeeded" ? <Link to={`/trials/${t.id}#playback`}>▶ 3D</Link> : "–"}</td>
                </>
              )}
            </tr>
            );
          })}
        </tbody>
      </table>
    </div>
  );
}
