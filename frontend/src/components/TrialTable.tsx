/** Trials with their status, fitness, metrics and a link to each one's page and 3D playback. */
import { Link } from "react-router-dom";
import type { Trial } from "../api/types";
import { StatusBadge } from "./bits";
import { fmt } from "./format";

const metric = (trial: Trial, key: string): number | null => {
  const value = trial.metrics?.[key];
  return typeof value === "number" ? value : null;
};

export function TrialTable({ trials, best }: { trials: Trial[]; best?: number | null }) {
  return (
    <div className="table-wrap">
      <table data-testid="trial-table">
        <thead>
          <tr>
            <th>Trial</th>
            <th className="num">Run</th>
            <th className="num">Iteration</th>
            <th className="num">Policy</th>
            <th>Status</th>
            <th className="num">Attempts</th>
            <th className="num">Fitness</th>
            <th className="num" title="distance walked along the path (m)">d_re (m)</th>
            <th className="num" title="mean distance from the path (m)">e (m)</th>
            <th className="num">L</th>
            <th className="num">P</th>
            <th>Fell</th>
            <th>Playback</th>
          </tr>
        </thead>
        <tbody>
          {trials.map((t) => (
            <tr key={t.id} className={best !== undefined && t.fitness !== null && t.fitness === best ? "highlight" : ""}>
              <td><Link to={`/trials/${t.id}`}>#{t.id}</Link></td>
              <td className="num">{t.run_key}</td>
              <td className="num">{t.iteration}</td>
              <td className="num">{t.policy_index}</td>
              <td><StatusBadge status={t.status} />{t.error && <span className="muted" title={t.error}> ⚠</span>}</td>
              <td className="num">{t.attempts}</td>
              <td className="num">{fmt(t.fitness)}</td>
              <td className="num">{fmt(metric(t, "d_re_m"))}</td>
              <td className="num">{fmt(metric(t, "e_m"))}</td>
              <td className="num">{fmt(metric(t, "L"))}</td>
              <td className="num">{fmt(metric(t, "P"))}</td>
              <td>{t.metrics ? (t.metrics.fell ? `yes (${fmt(metric(t, "fall_time_s"), 1)} s)` : "no") : "–"}</td>
              <td>{t.status === "succeeded" ? <Link to={`/trials/${t.id}#playback`}>▶ 3D</Link> : "–"}</td>
            </tr>
          ))}
        </tbody>
      </table>
    </div>
  );
}
