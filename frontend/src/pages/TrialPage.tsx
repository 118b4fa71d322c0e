/** One trial: status, metrics, the parameter set it ran, and its walk in viser's 3D playback. */
import { Fragment, useState } from "react";
import { Link, useParams } from "react-router-dom";
import { openPlayback, usePlaybackUrl } from "../api/playback";
import { CameraSelect, type Camera } from "../components/CameraSelect";
import { useCampaign, useLive, useTrial, useTrialChanged, useTrials, useTrialScores } from "../api/queries";
import { realMetrics, simMetrics } from "../api/adapters";
import type { SimMetrics, Trial } from "../api/types";
import { can, useSession } from "../auth";
import { StatusBadge, TwinNotice } from "../components/bits";
import { CommandedPreview } from "../components/CommandedPreview";
import { fmt, fmtDate } from "../components/format";
import { Empty, QueryView } from "../components/States";
import { TopDownPlot } from "../components/TopDownPlot";
import { ViserFrame } from "../components/ViserFrame";
import { fellText } from "../components/TrialTable";
import { useOperatorTrial } from "../operator/api";
import { AuditTrail } from "../operator/AuditTrail";
import { ScoreForm } from "../operator/ScoreForm";
import { ParameterName } from "../components/ParameterName";

/** Two walks side by side this far apart (m): their labels above the start points do not overlap. */
const SIDE_BY_SIDE_M = 1.2;

const METRICS: [keyof SimMetrics, string, number][] = [
  ["fitness", "fitness F", 3],
  ["d_re_m", "distance along the path d_re (m)", 3],
  ["e_m", "final distance from the path e (m)", 3],
  ["L", "L (eq. 6)", 3],
  ["P", "P (eq. 6)", 3],
  ["turned_rad", "turned (rad)", 3],
  ["fall_time_s", "fell at (s)", 2],
  ["sim_time_s", "simulated (s)", 1],
  ["wall_time_s", "wall time (s)", 2],
];

export function TrialPage() {
  const id = Number(useParams().trialId);
  const trial = useTrial(id);
  return (
    <QueryView query={trial} what="the trial">
      {(t) => <TrialView trial={t} />}
    </QueryView>
  );
}

function TrialView({ trial }: { trial: Trial }) {
  const campaign = useCampaign(trial.campaign_id);
  useLive(trial.campaign_id);
  const metrics = simMetrics(trial);
  const real = campaign.data?.robot_kind === "real";
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <div className="sub">
            <Link to={`/campaigns/${trial.campaign_id}`}>← {campaign.data?.name ?? `campaign ${trial.campaign_id}`}</Link>
            {trial.iteration > 0 && (
              <>
                {" · "}
                <Link to={`/campaigns/${trial.campaign_id}/runs/${trial.run_key}/iterations/${trial.iteration}`}>iteration {trial.iteration}</Link>
              </>
            )}
          </div>
          <h1>Trial #{trial.id} <StatusBadge status={trial.status} /></h1>
          {campaign.data?.robot_twin && <TwinNotice />}
          <div className="sub">
            run {trial.run_key} · {trial.purpose === "rewalk" ? <>re-walk {trial.policy_index} of X<sup>{trial.iteration}</sup> (no perturbation, a held-out seed)</> : <>policy {trial.policy_index}</>} · seed {trial.seed} · {trial.attempts} attempt(s), {trial.failures} failed ·
            finished {fmtDate(trial.finished_at)}
          </div>
        </div>
      </div>
      {trial.error && <div className="notice">Last error: {trial.error}</div>}
      <div className="grid grid-2">
        {real ? (
          <RealEntry trial={trial} />
        ) : (
        <div className="card">
          <h2>Metrics</h2>
          {metrics ? (
            <dl className="kv" data-testid="trial-metrics">
              <dt>fell</dt><dd>{fellText(trial)}</dd>
              {METRICS.map(([key, label, digits]) => {
                const value = metrics[key];
                return typeof value === "number" && (
                  <Fragment key={key}>
                    <dt>{label}</dt>
                    <dd>{fmt(value, digits)}</dd>
                  </Fragment>
                );
              })}
            </dl>
          ) : (
            <p className="muted">No result yet: the trial is {trial.status.replace("_", " ")}.</p>
          )}
        </div>
        )}
        <div className="card">
          <h2>Parameter set</h2>
          <table>
            <thead><tr><th>Parameter</th><th className="num">Value</th><th className="num">Perturbation</th></tr></thead>
            <tbody>
              {Object.entries(trial.values).map(([name, value]) => {
                const sign = trial.perturbation[name];
                return (
                  <tr key={name}>
                    <td className="mono"><ParameterName name={name} /></td>
                    <td className="num">{value.toFixed(4)}</td>
                    <td className="num">{sign === undefined ? "fixed" : sign > 0 ? "+ε" : sign < 0 ? "−ε" : "0"}</td>
                  </tr>
                );
              })}
            </tbody>
          </table>
        </div>
      </div>
      {real ? <CommandedPreview trialId={trial.id} /> : campaign.data && <Playback trial={trial} />}
    </section>
  );
}

function Playback({ trial }: { trial: Trial }) {
  const [compareWith, setCompareWith] = useState<number | null>(null);
  const [camera, setCamera] = useState<Camera>("follow");
  // Two queries of two rows each, not the campaign's every trial.
  const top = useTrials(trial.campaign_id, { run_key: trial.run_key, purpose: "policy", order: "-fitness", status: "succeeded", limit: 2 });
  const firsts = useTrials(trial.campaign_id, { run_key: trial.run_key, purpose: "policy", iteration: 1, status: "succeeded", limit: 2 });
  const playback = compareWith === null ? { trialIds: [trial.id], camera } : { trialIds: [trial.id, compareWith], offsetM: SIDE_BY_SIDE_M };
  const src = usePlaybackUrl(playback, trial.status === "succeeded");
  if (trial.status !== "succeeded") {
    return (
      <section className="card" id="playback">
        <h2>3D playback</h2>
        <Empty title="The walk can be played back once the trial has succeeded.">This page shows it as soon as a worker uploads the recording.</Empty>
      </section>
    );
  }
  const isBest = top.data?.[0]?.id === trial.id;
  const best = (top.data ?? []).find((t) => t.id !== trial.id && t.fitness !== null);
  const first = (firsts.data ?? []).find((t) => t.id !== trial.id);
  return (
    <section className="card" id="playback">
      <div className="page-head">
        <h2>3D playback</h2>
        <div className="toolbar">
          {compareWith === null && (
            <CameraSelect value={camera} onChange={setCamera} />
          )}
          <label>Side by side with{" "}
            <select value={compareWith ?? ""} onChange={(e) => setCompareWith(e.target.value ? Number(e.target.value) : null)} aria-label="compare with">
              <option value="">nothing (this walk alone)</option>
              {best && (
                <option value={best.id}>
                  {isBest ? "the run's second-best walk" : "the run's best walk"} (#{best.id}, F = {fmt(best.fitness)})
                </option>
              )}
              {first && <option value={first.id}>a first-iteration walk (#{first.id}, F = {fmt(first.fitness)})</option>}
            </select>
          </label>
          <a className="button" href={src} target="_blank" rel="noreferrer" onClick={(e) => { e.preventDefault(); openPlayback(playback); }}>Open full screen</a>
        </div>
      </div>
      {isBest && <p className="muted" data-testid="best-note">This is the run's best walk (F = {fmt(trial.fitness)}).</p>}
      <div className="playback-row">
        <ViserFrame title={`3D playback of trial ${trial.id}`} src={src} testId="playback-frame" />
        <TopDownPlot trialId={trial.id} />
      </div>
    </section>
  );
}

/** A real trial: what the operator entered, who and when, the audit trail, and the correction. */
function RealEntry({ trial }: { trial: Trial }) {
  const { me } = useSession();
  const operate = can.operate(me?.role);
  const scores = useTrialScores(trial.id, true);
  const correctable = operate && (trial.status === "scored" || trial.status === "succeeded");
  const operatorTrial = useOperatorTrial(correctable ? trial.id : null);
  const [correcting, setCorrecting] = useState(false);
  const [message, setMessage] = useState<string | null>(null);
  const changed = useTrialChanged();
  const entry = realMetrics(trial);
  return (
    <div className="card" aria-label="Operator's entry">
      <h2>Operator's entry</h2>
      {entry ? (
        <dl className="kv" data-testid="trial-metrics">
          <dt>distance walked</dt><dd data-testid="entry-distance">{fmt(entry.distance_m, 2)} m</dd>
          <dt>stability</dt><dd>{entry.stability}</dd>
          <dt>fell</dt><dd>{fellText(trial)}</dd>
          <dt>fitness F</dt><dd>{fmt(trial.fitness, 3)}</dd>
          <dt>entered by</dt><dd>{entry.operator || "–"}</dd>
          <dt>when</dt><dd>{fmtDate(entry.scored_at)}</dd>
          <dt>note</dt><dd>{entry.note || "–"}</dd>
        </dl>
      ) : (
        <p className="muted">
          No entry yet: the trial is {trial.status.replace("_", " ")}.{" "}
          {trial.status === "awaiting_operator" && operate && "Score it on the operator page."}
        </p>
      )}
      {message && <p role="status">{message}</p>}
      {correctable && operatorTrial.data && !correcting && (
        <button type="button" onClick={() => setCorrecting(true)}>Correct this entry…</button>
      )}
      {correcting && operatorTrial.data && (
        <ScoreForm
          trial={operatorTrial.data}
          mode="correct"
          onCancel={() => setCorrecting(false)}
          onDone={(done) => {
            setCorrecting(false);
            setMessage(done.message);
            changed(trial.campaign_id);
          }}
        />
      )}
      <h3>Audit trail</h3>
      <QueryView query={scores} what="the audit trail">
        {(rows) => <AuditTrail scores={rows} trialStatus={trial.status} open />}
      </QueryView>
    </div>
  );
}
