/** One campaign: its learning, parameters, relevance, run tree, experiments, iterations and trials. */
import { memo, useDeferredValue, useMemo, useState } from "react";
import { Link, useParams } from "react-router-dom";
import { parameterBoxes, runSummaries, trialPoint } from "../api/adapters";
import { useCampaign, useCampaigns, useLearning, useLearningOf, useLive, usePagedTrials, usePrefetchCampaignLists, useTrialPoints } from "../api/queries";
import type { Campaign, Iteration, Run } from "../api/types";
import { LiveDot, Progress, StatusBadge, TwinNotice } from "../components/bits";
import { ExperimentsChart, ParameterPathMultiples, RelevanceMultiples, RewalkCurveChart } from "../components/canvasCharts";
import { BandChart, OverlayChart, SessionsChart } from "../components/charts";
import { Controls } from "../components/Controls";
import { fmt, fmtDate, fmtPercent } from "../components/format";
import { StaleBanner, useStaleFlags } from "../components/Stale";
import { Empty, QueryView } from "../components/States";
import { EtaLine } from "../components/Eta";
import { CampaignEdit, Lineage } from "../components/Housekeeping";
import { OutcomeCard } from "../components/Outcome";
import { TrialTable } from "../components/TrialTable";
import { experimentsRows, savedFraction } from "../transforms/experiments";
import { learningCurve, meanStdBand, overlay } from "../transforms/learningCurve";
import { overlayRewalks, rewalkCurve, sessionsBand, trialScatter } from "../transforms/rewalkCurve";
import { parameterPaths } from "../transforms/parameterPaths";
import { branchFreezes, frozenParameters, relevanceRows } from "../transforms/relevance";
import { repeatsOf } from "../transforms/repeats";
import { runTree } from "../transforms/runTree";
import type { RunSummary } from "../transforms/types";

export function CampaignPage() {
  const id = Number(useParams().campaignId);
  const campaign = useCampaign(id);
  usePrefetchCampaignLists(id, TRIALS_PAGE);
  // Follow the events after the lists' cursor, so that none falls between a read and the stream.
  const live = useLive(id, useLearning(id).data?.lastEventId ?? null);
  const stale = useStaleFlags();
  return (
    <QueryView query={campaign} what="the campaign">
      {(c) => (
        <section className="page">
          <div className="page-head">
            <div>
              <h1>{c.name}</h1>
              <div className="sub">
                <StatusBadge status={c.status} /> {c.algorithm.toUpperCase()}
                {c.spec.split ? " with run splitting" : ""} · {c.robot_kind} robot · seed {c.seed} ·{" "}
                <span data-testid="campaign-fitness" title="the fitness that scores this campaign's walks">{c.fitness_name} fitness</span> · created{" "}
                {fmtDate(c.created_at)}
                {c.study_id != null && <> · <Link to={`/studies/${c.study_id}`} data-testid="campaign-study">study #{c.study_id}</Link></>}
                <EtaLine campaignId={c.id} running={c.status === "running"} />
                {" · "}<LiveDot state={live} />
              </div>
              <Lineage campaign={c} />
              {c.tags.length > 0 && <div className="tags" data-testid="campaign-tags">{c.tags.map((t) => <span key={t} className="badge">{t}</span>)}</div>}
              {c.notes && <p className="notes" data-testid="campaign-notes">{c.notes}</p>}
              {c.robot_twin && <TwinNotice />}
              {c.archived_at && <div className="notice" data-testid="campaign-archived">Archived: hidden from the campaign list, kept.</div>}
              {c.status_reason && <div className="notice">{c.status_reason}</div>}
              <StaleBanner flag={stale.get(c.id)} />
            </div>
            <Controls campaign={c} />
          </div>
          <CampaignEdit campaign={c} />
          <Learning campaign={c} />
        </section>
      )}
    </QueryView>
  );
}

function Stats({ campaign, run }: { campaign: Campaign; run: RunSummary | undefined }) {
  const k = parameterBoxes(campaign).filter((b) => b.learned).length;
  const Lambda = campaign.spec.Lambda;
  const first = run?.iterations[0];
  const bestX = campaign.best_fitness ?? null;
  const bestRun = summaryLabel(campaign.best_run);
  return (
    <div className="stats">
      <div className="stat"><div className="label">Progress</div><div className="value" data-testid="campaign-progress"><Progress done={campaign.iteration} total={campaign.n_iter} /></div></div>
      <div className="stat"><div className="label">Experiments used</div><div className="value" data-testid="experiments-used">{campaign.experiments}</div>
        <div className="muted">PG would use {Lambda * k * campaign.n_iter} (Λ·k·N_iter)</div></div>
      <div className="stat" title="the best X^i by its re-walks on held-out seeds: the set this campaign found">
        <div className="label">Best set (re-walked F)</div>
        <div className="value" data-testid="campaign-best-x">{fmt(bestX)}</div>
        <div className="muted">
          {bestX === null
            ? campaign.rewalks === 0 ? "no re-walks (a real robot)" : "once X⁰'s re-walks are in"
            : <>X<sup>{campaign.best_iteration}</sup>{bestRun}</>}
        </div>
        {Object.keys(campaign.best_on_bound).length > 0 && (
          <div className="notice" data-testid="campaign-on-bound" title="a learned parameter that ended on an edge of its box: the box, not the walk, stopped it">
            on a bound: {Object.entries(campaign.best_on_bound).map(([name, edge]) => `${name} (${edge})`).join(", ")}
          </div>
        )}
        {campaign.best_values && (
          <details className="best-set"><summary>values</summary>
            <span className="mono wrap" data-testid="campaign-best-x-values">
              {Object.entries(campaign.best_values).map(([name, v]) => `${name}=${fmt(v, 4)}`).join(", ")}
            </span>
          </details>
        )}
      </div>
      <div className="stat" title="the highest fitness of any one policy trial: a single, possibly lucky walk">
        <div className="label">Best single walk</div><div className="value" data-testid="campaign-best">{fmt(campaign.best_walk_fitness)}</div>
        <div className="muted">one walk, not re-walked</div></div>
      <div className="stat"><div className="label">Initial F of X⁰ (re-walked)</div>
        <div className="value" data-testid="campaign-x0">{fmt(run?.x0Fitness)}{run?.x0FitnessSd != null && <small> ± {fmt(run.x0FitnessSd)}</small>}</div>
        <div className="muted">first policies' mean {fmt(first?.meanFitness)}</div></div>
      <div className="stat"><div className="label">Learned parameters</div><div className="value">k = {k}</div>
        <div className="muted">p = Λ·k = {Lambda * k} policies / iteration</div></div>
    </div>
  );
}

const summaryLabel = (run: number | null | undefined) => (run ? ` of run ${run}` : "");

function Learning({ campaign }: { campaign: Campaign }) {
  const learning = useLearning(campaign.id);
  const [runKey, setRunKey] = useState<number | null>(null);
  return (
    <QueryView query={learning} what="the learning data">
      {({ runs, iterations }) => {
        const summaries = summariesOf(runs, iterations);
        const run = summaries.find((r) => r.id === runKey) ?? summaries[0];
        return (
          <>
            <Stats campaign={campaign} run={run} />
            <OutcomeCard campaign={campaign} />
            {summaries.length > 1 && (
              <div className="toolbar" style={{ marginBottom: "1rem" }}>
                <label>Run shown:{" "}
                  <select value={run?.id} onChange={(e) => setRunKey(Number(e.target.value))} aria-label="run shown">
                    {summaries.map((r) => <option key={r.id} value={r.id}>{r.label}</option>)}
                  </select>
                </label>
              </div>
            )}
            {!run || run.iterations.length === 0 ? (
              <Empty title={campaign.status === "draft" ? "This campaign has not started." : "No iteration has finished yet."}>
                {campaign.status === "draft"
                  ? "Press Start: its first iteration's trials go to the simulation workers."
                  : campaign.status === "running"
                    ? "The charts fill in as soon as the first iteration's trials are all in; this page updates by itself."
                    : "Resume the campaign to go on learning."}
              </Empty>
            ) : (
              <RunCharts campaign={campaign} run={run} runs={summaries} />
            )}
            <RepeatsSection campaign={campaign} />
            {summaries.length > 1 && <RunTreeSection campaignId={campaign.id} runs={runs} summaries={summaries} />}
            <IterationsSection campaign={campaign} iterations={iterations} runKey={run?.id ?? 0} />
            <TrialsSection campaign={campaign} />
          </>
        );
      }}
    </QueryView>
  );
}

/** The runs' summaries, kept while the runs and iterations are (a trial event changes neither). */
const summaryCache = new WeakMap<Iteration[], { runs: Run[]; summaries: RunSummary[] }>();
function summariesOf(runs: Run[], iterations: Iteration[]): RunSummary[] {
  const held = summaryCache.get(iterations);
  if (held?.runs === runs) return held.summaries;
  const summaries = runSummaries(runs, iterations.filter((it) => it.status === "closed"));
  summaryCache.set(iterations, { runs, summaries });
  return summaries;
}

type ChartsProps = { campaign: Campaign; run: RunSummary; runs: RunSummary[] };

/** The charts redraw when their run changes, not when the campaign's counters do (live). */
const RunCharts = memo(RunChartsOf, (a: ChartsProps, b: ChartsProps) =>
  a.run === b.run && a.runs === b.runs && a.campaign.id === b.campaign.id && a.campaign.spec === b.campaign.spec && a.campaign.algorithm === b.campaign.algorithm && a.campaign.robot_kind === b.campaign.robot_kind);

function RunChartsOf({ campaign, run, runs }: ChartsProps) {
  const boxes = parameterBoxes(campaign);
  const learned = boxes.filter((b) => b.learned).map((b) => b.name);
  const frozen = [...frozenParameters(run.iterations), ...branchFreezes(run, runs)].sort((a, b) => a.iteration - b.iteration);
  const experiments = experimentsRows(run.iterations, campaign.spec.Lambda, learned.length);
  const saved = savedFraction(experiments);
  return (
    <>
      <div className="grid grid-2">
        <CampaignCurve campaign={campaign} run={run} />
        <ExperimentsChart rows={experiments} usedName={`used by ${run.label}`} />
      </div>
      <ParameterPathMultiples rows={parameterPaths(boxes, run.iterations)} names={learned} />
      <RelevanceMultiples rows={relevanceRows(run.iterations)} names={learned} threshold={campaign.spec.T_r} frozen={frozen} />
      <section className="card">
        <h2>Frozen parameters (Table 2)</h2>
        {frozen.length === 0 ? (
          <p className="muted">
            {campaign.algorithm === "pg" && !campaign.spec.split
              ? "Plain PG learns every parameter throughout; the relevance chart shows which ones PGPR would freeze."
              : "No parameter has fallen below T_r yet (relevance is only acted on from iteration PR_start)."}
          </p>
        ) : (
          <p data-testid="frozen-list">
            {frozen.map((f) => (
              <span key={`${f.name}-${f.branch ?? ""}`} className="frozen">
                {f.name} = {fmt(f.value)} ({f.iteration}){f.branch && ` → ${f.branch}`}
              </span>
            ))}
            {" "}· N = {experiments.at(-1)?.used} experiments ({saved > 0 ? "-" : ""}{fmtPercent(saved)} against PG)
          </p>
        )}
      </section>
    </>
  );
}

/** The run's re-walked X^i with its band, over every policy trial of the run. */
function CampaignCurve({ campaign, run }: { campaign: Campaign; run: RunSummary }) {
  // Redrawn at low priority (interruptible, after the tables), so a burst of events never blocks.
  const trials = useDeferredValue(useTrialPoints(campaign.id).data);
  const scatter = useMemo(() => trialScatter((trials ?? []).map(trialPoint), run.id), [trials, run.id]);
  const points = useMemo(() => rewalkCurve(run), [run]);
  return <RewalkCurveChart points={points} walked={scatter.walked} fell={scatter.fell} rewalks={campaign.rewalks} />;
}

/** Fig. 8's repeated sessions: campaigns of this set-up with other seeds, as mean ± std bands. */
function RepeatsSection({ campaign }: { campaign: Campaign }) {
  const campaigns = useCampaigns();
  const repeats = repeatsOf(campaign, campaigns.data ?? []);
  const learning = useLearningOf(repeats.length > 1 ? repeats.map((c) => c.id) : []);
  if (repeats.length < 2 || learning.some((q) => !q.data)) return null;
  const curves = repeats.map((c, k) => {
    const data = learning[k]!.data!;
    const root = runSummaries(data.runs, data.iterations.filter((it) => it.status === "closed"))[0];
    return {
      name: `seed ${c.seed}${c.id === campaign.id ? " (this)" : ""}`,
      points: learningCurve(root?.iterations ?? []),
      x: root ? rewalkCurve(root) : [],
    };
  });
  return (
    <section>
      <h2>Repeated runs: {repeats.length} campaigns of this set-up, other seeds</h2>
      <div className="grid grid-2">
        <SessionsChart band={sessionsBand(curves.map((c) => c.x))} rows={overlayRewalks(curves.map((c) => c.x))} names={curves.map((c) => c.name)} testId="repeats-x-curve" title="F of X^i re-walked, repeated runs" />
        <BandChart title="Mean fitness per iteration" band={meanStdBand(curves.map((c) => c.points), "mean")} runs={overlay(curves, "mean")} />
      </div>
    </section>
  );
}

function RunTreeSection({ campaignId, runs, summaries }: { campaignId: number; runs: Run[]; summaries: RunSummary[] }) {
  const trials = useTrialPoints(campaignId);
  const nodes = runTree(summaries, trials.data ?? []);
  const rows = overlay(nodes.map((n) => ({ name: n.run.label, points: n.curve })), "mean");
  return (
    <section className="grid grid-2">
      <OverlayChart title="Split runs: mean fitness per iteration" note="each branch from the iteration it split off" rows={rows} names={nodes.map((n) => n.run.label)} />
      <div className="card scroll-x">
        <h2>Run tree (Table 3)</h2>
        <table>
          <thead><tr><th>Run</th><th className="num">Split at</th><th>Fixed</th><th className="num">F₀</th><th className="num" title="the best of the run's own trials">Max fitness</th><th className="num">Iterations</th></tr></thead>
          <tbody>
            {nodes.map((n) => {
              const row = runs.find((r) => r.run_key === n.run.id);
              return (
                <tr key={n.run.id}>
                  <td style={{ paddingLeft: `${0.6 + n.depth * 1.2}rem` }}>{n.depth > 0 ? "└ " : ""}{n.run.label}</td>
                  <td className="num">{n.run.splitIteration ?? "–"}</td>
                  <td className="mono wrap">{Object.entries(row?.frozen ?? {}).map(([k, v]) => `${k}=${fmt(v)}`).join(", ") || "–"}</td>
                  <td className="num">{fmt(n.firstFitness)}</td>
                  <td className="num">{fmt(n.maxFitness)}</td>
                  <td className="num">{row?.iteration ?? n.curve.length}{row?.finished ? " ✓" : ""}</td>
                </tr>
              );
            })}
          </tbody>
        </table>
      </div>
    </section>
  );
}

/** Rows of the iteration table drawn with the page; the rest follow at low priority. */
const FIRST_ITERATIONS = 40;

function IterationsSection({ campaign, iterations: all, runKey }: { campaign: Campaign; iterations: Iteration[]; runKey: number }) {
  const own = useMemo(() => all.filter((it) => it.run_key === runKey), [all, runKey]);
  // The newest rows at once, all of them in an interruptible render after: a long campaign's
  // hundreds of rows never hold up the page (nor a batch of live events) in one task.
  const iterations = useDeferredValue(own, own.slice(-FIRST_ITERATIONS));
  if (iterations.length === 0) return null;
  return (
    <section>
      <h2>Iterations</h2>
      <div className="table-wrap">
        <table data-testid="iteration-table">
          <thead><tr><th>Iteration</th><th>Status</th><th className="num">Policies p<sup>i</sup></th><th className="num" title="X^i re-walked on held-out seeds: mean ± sd">F of X<sup>i</sup></th><th className="num">Mean fitness</th><th className="num" title="the run's best single walk so far">Best walk so far</th><th className="num">Experiments</th><th>Frozen here</th><th /></tr></thead>
          <tbody>
            {[...iterations].reverse().map((it) => (
              <tr key={it.id}>
                <td>{it.iteration}</td>
                <td><StatusBadge status={it.status} /></td>
                <td className="num">{it.n_policies}</td>
                <td className="num">{fmt(it.x_fitness)}{it.x_fitness_sd != null && <span className="muted"> ± {fmt(it.x_fitness_sd)}</span>}</td>
                <td className="num">{fmt(it.mean_fitness)}</td>
                <td className="num">{fmt(it.best_walk_fitness)}</td>
                <td className="num">{it.experiments ?? "–"}</td>
                <td>{it.report?.frozen_now.join(", ") || "–"}</td>
                <td><Link to={`/campaigns/${campaign.id}/runs/${it.run_key}/iterations/${it.iteration}`}>gradient &amp; trials →</Link></td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </section>
  );
}

const TRIALS_PAGE = 40;

function TrialsSection({ campaign }: { campaign: Campaign }) {
  const [limit, setLimit] = useState(TRIALS_PAGE);
  const page = usePagedTrials(campaign.id, limit);
  return (
    <section>
      <h2>Trials <Link className="h2-link" to={`/campaigns/${campaign.id}/analysis`} data-testid="analysis-link">sort, filter and chart every trial →</Link></h2>
      <QueryView query={page} what="trials">
        {({ trials, total }) =>
          trials.length === 0 ? (
            <Empty title="No trials yet.">{campaign.status === "draft" ? "Start the campaign to queue its first iteration." : "Trials appear as the engine proposes them."}</Empty>
          ) : (
            <>
              <TrialTable trials={trials} best={campaign.best_walk_fitness} kind={campaign.robot_kind} />
              {total > TRIALS_PAGE && (
                <p className="muted">
                  {trials.length >= total ? `All ${total} trials.` : `The latest ${trials.length} of ${total} trials; each iteration's page lists its own.`}{" "}
                  {trials.length < total && (
                    <button type="button" onClick={() => setLimit(limit + TRIALS_PAGE * 5)}>Show {Math.min(TRIALS_PAGE * 5, total - trials.length)} more</button>
                  )}
                  {limit > TRIALS_PAGE && <button type="button" onClick={() => setLimit(TRIALS_PAGE)}>Show fewer</button>}
                </p>
              )}
            </>
          )
        }
      </QueryView>
    </section>
  );
}
