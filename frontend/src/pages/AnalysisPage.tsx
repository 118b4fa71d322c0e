/**
 * A campaign's trials for analysis: filtered (iteration, status, fall, an F range) and sorted by
 * any column, the whole view in the URL's query string; of the trials shown, F against a chosen
 * parameter (a scatter) and parallel coordinates of the learned parameters and F. A click on a
 * point or a line opens that trial.
 */
import { useMemo, useState } from "react";
import { Link, useParams } from "react-router-dom";
import { parameterBoxes } from "../api/adapters";
import { useCampaign, useLive, usePagedTrials } from "../api/queries";
import type { Campaign, Trial } from "../api/types";
import { ParameterScatterChart } from "../components/canvasCharts";
import { NumberInput } from "../components/NumberInput";
import { ParallelCoordinates } from "../components/ParallelCoordinates";
import { Empty, QueryView } from "../components/States";
import { TrialTable } from "../components/TrialTable";
import { LiveDot, TwinNotice } from "../components/bits";
import { parameterScatter } from "../transforms/analysis";
import type { ParameterBox } from "../transforms/types";
import { useUrlView } from "../components/urlView";
import { filterTrials, paramsFromTrialFilter, trialFilterFromParams, type TrialFilter } from "../transforms/trialTable";

/** The most trials one read brings (the server's largest page). */
const ALL = 10_000;
/** Rows of the table drawn at once ("Show more" adds as many): a long campaign's thousands never
 * go into the page's DOM in one render; the charts draw them all. */
const ROWS = 200;
const STATUSES = ["queued", "leased", "awaiting_operator", "succeeded", "failed", "invalidated"];

/** The page's view: the table's filters and sort, and the scatter's parameter (`x`). */
const readView = (params: URLSearchParams) => ({ filter: trialFilterFromParams(params), axis: params.get("x") });
const writeView = ({ filter, axis }: { filter: TrialFilter; axis: string | null }) => ({
  ...paramsFromTrialFilter(filter),
  ...(axis ? { x: axis } : {}),
});

export function AnalysisPage() {
  const id = Number(useParams().campaignId);
  const campaign = useCampaign(id);
  const page = usePagedTrials(id, ALL);
  const live = useLive(id);
  const [{ filter, axis }, setUrlView] = useUrlView(readView, writeView);
  const setView = (change: Partial<TrialFilter>, x: string | null = axis) => setUrlView({ filter: { ...filter, ...change }, axis: x });
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <div className="sub"><Link to={`/campaigns/${id}`}>← {campaign.data?.name ?? `campaign ${id}`}</Link></div>
          <h1>Analysis</h1>
          {campaign.data?.robot_twin && <TwinNotice />}
          <div className="sub">Every trial of the campaign: sort by a column, filter, and read F against the parameters. <LiveDot state={live} /></div>
        </div>
      </div>
      <QueryView query={campaign} what="the campaign">
        {(c) => (
          <QueryView query={page} what="trials">
            {({ trials, total }) => {
              const boxes = parameterBoxes(c).filter((b) => b.learned);
              return trials.length === 0 ? (
                <Empty title="No trials yet.">{c.status === "draft" ? "Start the campaign to queue its first iteration." : "Trials appear as the engine proposes them."}</Empty>
              ) : (
                <Analysis trials={trials} total={total} filter={filter} setView={setView} axis={boxes.find((b) => b.name === axis) ?? boxes[0] ?? null}
                  boxes={boxes} kind={c.robot_kind} />
              );
            }}
          </QueryView>
        )}
      </QueryView>
    </section>
  );
}

function Analysis({ trials, total, filter, setView, axis, boxes, kind }: {
  trials: Trial[];
  total: number;
  filter: TrialFilter;
  setView: (change: Partial<TrialFilter>, x?: string | null) => void;
  axis: ParameterBox | null;
  boxes: ParameterBox[];
  kind: Campaign["robot_kind"];
}) {
  const shown = useMemo(() => filterTrials(trials, filter), [trials, filter]);
  const [rows, setRows] = useState(ROWS);
  const policies = useMemo(() => shown.filter((t) => t.purpose === "policy"), [shown]);
  const scatter = useMemo(() => (axis ? parameterScatter(policies, axis.name) : null), [policies, axis]);
  const range = useMemo<[number, number] | null>(() => (axis ? [axis.lower, axis.upper] : null), [axis]);
  const iterations = [...new Set(trials.map((t) => t.iteration))].sort((a, b) => a - b);
  const names = boxes.map((b) => b.name);
  return (
    <>
      <div className="toolbar trial-filters" role="search" aria-label="Filter trials">
        <label>Iteration
          <select aria-label="Iteration" value={filter.iteration} onChange={(e) => setView({ iteration: e.target.value })}>
            <option value="">every iteration</option>
            {iterations.map((i) => <option key={i} value={String(i)}>{i}</option>)}
          </select>
        </label>
        <label>Status
          <select aria-label="Status" value={filter.status} onChange={(e) => setView({ status: e.target.value })}>
            <option value="">any status</option>
            {STATUSES.map((s) => <option key={s} value={s}>{s}</option>)}
          </select>
        </label>
        <label>Fell
          <select aria-label="Fell" value={filter.fell} onChange={(e) => setView({ fell: e.target.value as TrialFilter["fell"] })}>
            <option value="">fell or not</option>
            <option value="yes">fell</option>
            <option value="no">did not fall</option>
          </select>
        </label>
        <label>F at least
          <NumberInput name="f-min" aria-label="F at least" value={filter.fMin} onChange={(text) => setView({ fMin: text })} />
        </label>
        <label>F at most
          <NumberInput name="f-max" aria-label="F at most" value={filter.fMax} onChange={(text) => setView({ fMax: text })} />
        </label>
        <button type="button" onClick={() => setView({ iteration: "", status: "", fell: "", fMin: "", fMax: "" })}>Clear the filters</button>
      </div>
      <p className="muted" data-testid="trials-shown">
        {shown.length} of {trials.length} trials shown{trials.length < total ? ` (the newest ${trials.length} of ${total})` : ""}; the charts draw the {policies.length} policy trials among them.
      </p>
      {axis && scatter && range && (
        <div className="grid grid-2">
          <div>
            <div className="toolbar" style={{ marginBottom: "0.5rem" }}>
              <label className="inline">F against{" "}
                <select aria-label="Parameter of the scatter" value={axis.name} onChange={(e) => setView({}, e.target.value)}>
                  {names.map((name) => <option key={name} value={name}>{name}</option>)}
                </select>
              </label>
            </div>
            <ParameterScatterChart name={axis.name} walked={scatter.walked} fell={scatter.fell} range={range} />
          </div>
          <ParallelCoordinates trials={policies} axes={boxes} />
        </div>
      )}
      <section>
        <h2>Trials</h2>
        {shown.length === 0 ? (
          <Empty title={`None of the ${trials.length} trials matches.`}>
            <button type="button" onClick={() => setView({ iteration: "", status: "", fell: "", fMin: "", fMax: "" })}>Clear the filters</button>
          </Empty>
        ) : (
          <>
            <TrialTable trials={shown.slice(0, rows)} kind={kind} testId="analysis-table" parameters={names} sort={filter.sort} onSort={(sort) => setView({ sort })} />
            {shown.length > rows && (
              <p className="muted">
                The first {rows} of the {shown.length} trials in this order.{" "}
                <button type="button" onClick={() => setRows(rows + ROWS)}>Show {Math.min(ROWS, shown.length - rows)} more</button>
              </p>
            )}
          </>
        )}
      </section>
    </>
  );
}
