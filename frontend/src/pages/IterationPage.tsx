/** One iteration: its gradient table (the three average fitnesses per parameter) and its trials. */
import { Link, useParams } from "react-router-dom";
import { useCampaign, useLearning, useLive, useTrials } from "../api/queries";
import type { Iteration } from "../api/types";
import { StatusBadge, TwinNotice } from "../components/bits";
import { fmt } from "../components/format";
import { Empty, QueryView } from "../components/States";
import { TrialTable } from "../components/TrialTable";
import { gradientRows } from "../transforms/gradient";
import { ParameterName } from "../components/ParameterName";

export function IterationPage() {
  const params = useParams();
  const id = Number(params.campaignId);
  const runKey = Number(params.runKey);
  const index = Number(params.iteration);
  const campaign = useCampaign(id);
  const learning = useLearning(id);
  const trials = useTrials(id, { run_key: runKey, iteration: index, purpose: "policy" });
  const rewalks = useTrials(id, { run_key: runKey, iteration: index, purpose: "rewalk" });
  useLive(id);
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <div className="sub"><Link to={`/campaigns/${id}`}>← {campaign.data?.name ?? `campaign ${id}`}</Link></div>
          <h1>Iteration {index}</h1>
          {campaign.data?.robot_twin && <TwinNotice />}
        </div>
      </div>
      <QueryView query={learning} what="the iteration">
        {({ iterations, runs }) => {
          const it = iterations.find((x) => x.run_key === runKey && x.iteration === index);
          if (!it) return <Empty title={`Iteration ${index} does not exist (yet).`}>Go back to the campaign and pick one from its iteration table.</Empty>;
          const run = runs.find((r) => r.run_key === runKey);
          return <GradientSection iteration={it} runName={run?.name ?? "PG"} />;
        }}
      </QueryView>
      <section>
        <h2>Trials of this iteration</h2>
        <QueryView query={trials} what="trials">
          {(list) => (list.length === 0 ? <Empty title="No trials in this iteration." /> : <TrialTable trials={list} kind={campaign.data?.robot_kind} initialSort={OLDEST_FIRST} />)}
        </QueryView>
      </section>
      {(rewalks.data ?? []).length > 0 && (
        <section data-testid="iteration-rewalks">
          <h2>Re-walks of X<sup>{index}</sup></h2>
          <p className="muted">The set after this iteration's step, walked without perturbation on held-out seeds; counted apart from the experiments, never told to the learner.</p>
          <TrialTable trials={rewalks.data ?? []} kind={campaign.data?.robot_kind} testId="rewalk-table" initialSort={OLDEST_FIRST} />
        </section>
      )}
    </section>
  );
}

const favouredClass = (row: ReturnType<typeof gradientRows>[number], group: "minus" | "zero" | "plus") =>
  row.favoured === group ? "num best-group" : "num";

function GradientSection({ iteration, runName }: { iteration: Iteration; runName: string }) {
  const report = iteration.report;
  return (
    <section className="card">
      <h2>Gradient estimate</h2>
      <p className="muted">
        Run {runName} · <StatusBadge status={iteration.status} /> · p<sup>i</sup> = {iteration.n_policies} policies ·
        mean fitness {fmt(iteration.mean_fitness)} · best walk so far {fmt(iteration.best_walk_fitness)} ·
        X<sup>{iteration.iteration}</sup> re-walked: <span data-testid="iteration-x-fitness">{fmt(iteration.x_fitness)}</span>
        {iteration.x_fitness_sd != null && <> ± {fmt(iteration.x_fitness_sd)}</>}
      </p>
      {!report ? (
        <Empty title="The gradient is estimated when all of this iteration's trials are in.">
          Its trials are below; this page updates as they finish.
        </Empty>
      ) : (
        <div className="table-wrap">
          <table data-testid="gradient-table" className="symbols">
            <thead>
              <tr>
                <th>Parameter</th>
                <th className="num">F̄ −ε</th>
                <th className="num">F̄ 0</th>
                <th className="num">F̄ +ε</th>
                <th className="num">∇X<sub>j</sub></th>
                <th className="num">X<sup>i−1</sup></th>
                <th className="num">step</th>
                <th className="num">R<sup>i</sup>(j)</th>
                <th>In J<sup>i</sup> (R &gt; T<sub>r</sub>)</th>
              </tr>
            </thead>
            <tbody>
              {gradientRows(report).map((row) => (
                <tr key={row.name}>
                  <td className="mono"><ParameterName name={row.name} /></td>
                  <td className={favouredClass(row, "minus")}>{fmt(row.fMinus)}</td>
                  <td className={favouredClass(row, "zero")}>{fmt(row.fZero)}</td>
                  <td className={favouredClass(row, "plus")}>{fmt(row.fPlus)}</td>
                  <td className="num">{fmt(row.gradient)}</td>
                  <td className="num">{fmt(report.x_before[row.name], 4)}</td>
                  <td className="num">{row.step === null ? "–" : (row.step >= 0 ? "+" : "") + row.step.toFixed(4)}</td>
                  <td className="num">{fmt(row.relevance)}</td>
                  <td>{row.relevant ? "yes" : "below T_r"}{row.frozen && <strong> · frozen here</strong>}</td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
    </section>
  );
}

/** An iteration's trials in the order they were proposed. */
const OLDEST_FIRST = { key: "id", descending: false } as const;
