/** Campaigns side by side: their settings and results, and their curves overlaid. */
import { Link, useSearchParams } from "react-router-dom";
import { parameterBoxes, runSummaries } from "../api/adapters";
import { useCampaigns, useLearningOf, useLive } from "../api/queries";
import type { Campaign, CampaignSpec } from "../api/types";
import { LiveDot, StatusBadge } from "../components/bits";
import { OverlayChart, RewalkOverlayChart, SessionsChart } from "../components/charts";
import { fmt } from "../components/format";
import { Empty, ErrorState, Loading, QueryView } from "../components/States";
import { experimentsRows } from "../transforms/experiments";
import { learningCurve, overlay } from "../transforms/learningCurve";
import { overlayRewalks, rewalkCurve, sessionsBand } from "../transforms/rewalkCurve";
import { differingSettings, setupGroups } from "../transforms/repeats";

const SETTINGS: [keyof Pick<CampaignSpec, "eta" | "Lambda" | "T_r" | "PR_start" | "forgetting">, string][] = [["eta", "η"], ["Lambda", "Λ"], ["T_r", "T_r"], ["PR_start", "PR_start"], ["forgetting", "λ"]];

export function ComparePage() {
  const [search, setSearch] = useSearchParams();
  const ids = (search.get("ids") ?? "").split(",").map(Number).filter((n) => Number.isInteger(n) && n > 0);
  const campaigns = useCampaigns();
  const live = useLive(null);
  const toggle = (id: number) => {
    const next = ids.includes(id) ? ids.filter((x) => x !== id) : [...ids, id];
    setSearch(next.length ? { ids: next.join(",") } : {});
  };
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Compare campaigns</h1>
          <div className="sub">Pick two or more; repeated runs of one set-up (differing only in name and seed) are also shown as mean ± std. <LiveDot state={live} /></div>
        </div>
      </div>
      <QueryView query={campaigns} what="campaigns">
        {(list) =>
          list.length === 0 ? (
            <Empty title="No campaigns to compare yet."><Link to="/campaigns/new">Create a campaign</Link> first.</Empty>
          ) : (
            <>
              <div className="toolbar picker">
                {list.map((c) => (
                  <label key={c.id} className="chip">
                    <input type="checkbox" checked={ids.includes(c.id)} onChange={() => toggle(c.id)} /> #{c.id} {c.name}
                  </label>
                ))}
              </div>
              {ids.length < 2 ? (
                <Empty title="Select at least two campaigns above." />
              ) : (
                <Comparison campaigns={ids.map((id) => list.find((c) => c.id === id)).filter((c): c is Campaign => !!c)} />
              )}
            </>
          )
        }
      </QueryView>
    </section>
  );
}

/** Each series is named "#id name": unique as chart columns, and two campaigns of one name stay apart. */
function seriesName(campaign: Campaign, _all: Campaign[]): string {
  return `#${campaign.id} ${campaign.name}`;
}

function Comparison({ campaigns }: { campaigns: Campaign[] }) {
  const learning = useLearningOf(campaigns.map((c) => c.id));
  const failed = learning.find((q) => q.error);
  if (failed) return <ErrorState error={failed.error} retry={() => void failed.refetch()} />;
  if (learning.some((q) => q.isPending)) return <Loading what="the learning curves" />;
  const series = campaigns.map((campaign, k) => {
    const data = learning[k]!.data!;
    const runs = runSummaries(data.runs, data.iterations.filter((it) => it.status === "closed"));
    const learned = parameterBoxes(campaign).filter((b) => b.learned).length;
    return {
      campaign,
      name: seriesName(campaign, campaigns),
      curve: learningCurve(runs[0]?.iterations ?? []),
      x: runs[0] ? rewalkCurve(runs[0]) : [],
      experiments: experimentsRows(runs.flatMap((r) => r.iterations), campaign.spec.Lambda, learned),
    };
  });
  const names = series.map((s) => s.name);
  // Repeated runs are pooled only within one set-up (the spec but name and seed).
  const repeats = setupGroups(campaigns).map((group) => group.map((c) => series.find((s) => s.campaign.id === c.id)!));
  const differing = differingSettings(campaigns.map((c) => c.spec as unknown as Record<string, unknown>));
  const experiments = overlay(series.map((s) => ({ name: s.name, points: s.experiments })), "used");
  return (
    <>
      <div className="table-wrap" style={{ marginBottom: "1rem" }}>
        <table data-testid="compare-table" className="symbols">
          <thead>
            <tr><th>Campaign</th><th>Algorithm</th><th>Status</th><th className="num">Iterations</th><th className="num">Experiments</th>
              <th className="num" title="X⁰ re-walked">F of X⁰</th><th className="num" title="the best X^i by its re-walks">Best set (re-walked F)</th>
              <th className="num" title="one policy trial, not re-walked">Best single walk</th>
              {SETTINGS.map(([key, label]) => <th key={key} className="num">{label}</th>)}<th className="num">seed</th></tr>
          </thead>
          <tbody>
            {series.map(({ campaign: c, name, x }) => (
              <tr key={c.id}>
                <td><Link to={`/campaigns/${c.id}`}>{name}</Link></td>
                <td>{c.algorithm.toUpperCase()}{c.spec.split ? " + split" : ""}</td>
                <td><StatusBadge status={c.status} /></td>
                <td className="num">{c.iteration} / {c.n_iter}</td>
                <td className="num">{c.experiments}</td>
                <td className="num">{fmt(x[0]?.x)}</td>
                <td className="num" data-testid="compare-best-x">{fmt(c.best_fitness)}</td>
                <td className="num">{fmt(c.best_walk_fitness)}</td>
                {SETTINGS.map(([key]) => <td key={key} className="num">{c.spec[key]}</td>)}
                <td className="num">{c.seed}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
      {differing.length > 0 && (
        <div className="table-wrap" style={{ marginBottom: "1rem" }}>
          <table data-testid="compare-differing">
            <caption>Settings that differ{repeats.length === 0 ? " (no two share a set-up: nothing is pooled as repeated runs)" : ""}</caption>
            <thead><tr><th>Setting</th>{series.map((s) => <th key={s.campaign.id}>{s.name}</th>)}</tr></thead>
            <tbody>
              {differing.map((d) => (
                <tr key={d.path} data-setting={d.path}><td className="mono">{d.path}</td>{d.values.map((v, k) => <td key={k} className="mono">{v}</td>)}</tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
      <div className="grid grid-2">
        <RewalkOverlayChart title="F of X^i re-walked" note="the root run of each campaign; band: ± sd of each X^i's re-walks"
          rows={overlayRewalks(series.map((s) => s.x))} names={names} />
        <OverlayChart title="Best fitness so far" note="the root run of each campaign; the best single walk, not re-walked" rows={overlay(series.map((s) => ({ name: s.name, points: s.curve })), "bestSoFar")} names={names} />
        <OverlayChart title="Mean fitness per iteration" rows={overlay(series.map((s) => ({ name: s.name, points: s.curve })), "mean")} names={names} />
        <OverlayChart title="Experiments used (cumulative)" note="all runs; PGPR's p^i = Λ·|J^i| shrinks as parameters freeze (eq. 4)" rows={experiments} names={names} />
        {repeats.map((curves) => (
          <SessionsChart key={curves[0]!.campaign.id} title={`${curves[0]!.campaign.algorithm.toUpperCase()}: F of X^i re-walked, repeated runs of one set-up (${curves.map((c) => `#${c.campaign.id}`).join(", ")})`}
            testId={`repeats-${curves.map((c) => c.campaign.id).join("-")}`}
            band={sessionsBand(curves.map((c) => c.x))} rows={overlayRewalks(curves.map((c) => c.x))} names={curves.map((c) => c.name)} />
        ))}
      </div>
    </>
  );
}
