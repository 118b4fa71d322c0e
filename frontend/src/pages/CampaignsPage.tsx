/** The campaign list: status, progress, experiments, best fitness; live over SSE. */
import { useState } from "react";
import { Link, useNavigate } from "react-router-dom";
import { useCampaigns, useLive } from "../api/queries";
import { can, useSession } from "../auth";
import { LiveDot, Progress, StatusBadge, TwinBadge } from "../components/bits";
import { etaText, useEtas } from "../components/Eta";
import { fmt, fmtDate } from "../components/format";
import { StaleBadge, useStaleFlags } from "../components/Stale";
import { Empty, QueryView } from "../components/States";
import { useUrlView } from "../components/urlView";
import { filterCampaigns, filterFromParams, NO_FILTER, paramsFromFilter, type ListFilter, type Sort } from "../transforms/campaignList";

export function CampaignsPage() {
  const [filter, setView] = useUrlView(filterFromParams, paramsFromFilter);
  const campaigns = useCampaigns(filter.archived);
  const live = useLive(null);
  const stale = useStaleFlags();
  const etas = useEtas();
  const etaOf = (id: number) => etaText(etas.data?.find((e) => e.campaign_id === id));
  const { me } = useSession();
  const navigate = useNavigate();
  const [selected, setSelected] = useState<number[]>([]);
  const setFilter = (change: Partial<ListFilter>) => setView({ ...filter, ...change });
  const toggle = (id: number) =>
    setSelected((ids) => (ids.includes(id) ? ids.filter((x) => x !== id) : [...ids, id]));

  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Campaigns</h1>
          <div className="sub">
            Every learning campaign of the lab. <LiveDot state={live} />
          </div>
        </div>
        <div className="toolbar">
          <button type="button" disabled={selected.length < 2}
            onClick={() => navigate(`/compare?ids=${selected.join(",")}`)}>
            Compare selected ({selected.length})
          </button>
          {can.steer(me?.role) && <Link className="button primary" to="/campaigns/new">New campaign</Link>}
        </div>
      </div>
      <div className="toolbar list-filters" role="search" aria-label="Filter campaigns">
        <input type="search" aria-label="Search by name or id" placeholder="Search by name or #id" value={filter.q} onChange={(e) => setFilter({ q: e.target.value })} />
        <select aria-label="Status" value={filter.status} onChange={(e) => setFilter({ status: e.target.value })}>
          <option value="">any status</option>
          {["draft", "running", "paused", "finished", "cancelled"].map((s) => <option key={s} value={s}>{s}</option>)}
        </select>
        <select aria-label="Algorithm" value={filter.algorithm} onChange={(e) => setFilter({ algorithm: e.target.value })}>
          <option value="">PG and PGPR</option>
          <option value="pg">PG</option>
          <option value="pgpr">PGPR</option>
        </select>
        <select aria-label="Sort" value={filter.sort} onChange={(e) => setFilter({ sort: e.target.value as Sort })}>
          <option value="newest">newest first</option>
          <option value="oldest">oldest first</option>
          <option value="best">best set first</option>
          <option value="name">by name</option>
        </select>
        <label className="inline">
          <input type="checkbox" checked={filter.archived} onChange={(e) => setFilter({ archived: e.target.checked })} /> show archived
        </label>
      </div>
      <QueryView query={campaigns} what="campaigns">
        {(all) => {
          const list = filterCampaigns(all, filter);
          return all.length === 0 ? (
            <Empty title="No campaigns yet.">
              {can.steer(me?.role) ? (
                <>Create one: <Link to="/campaigns/new">start from the paper's set-up</Link>, PG or PGPR.</>
              ) : (
                "A scientist creates campaigns; they appear here as soon as they exist."
              )}
            </Empty>
          ) : list.length === 0 ? (
            <Empty title={`None of the ${all.length} campaigns matches.`}>
              <button type="button" onClick={() => setView(NO_FILTER)}>Clear the filters</button>
            </Empty>
          ) : (
            <div className="table-wrap">
              <table data-testid="campaign-table">
                <thead>
                  <tr>
                    <th aria-label="select" />
                    <th className="num">Id</th>
                    <th>Campaign</th>
                    <th>Algorithm</th>
                    <th className="col-wide">Robot</th>
                    <th>Status</th>
                    <th>Progress (iteration)</th>
                    <th className="num col-wide">Experiments</th>
                    <th className="num" title="the best set: the best X^i by its re-walks on held-out seeds (a real robot's: the best single walk)">Best F</th>
                    <th className="col-wide">Created</th>
                  </tr>
                </thead>
                <tbody>
                  {list.map((c) => (
                    <tr key={c.id} data-campaign-id={c.id} data-archived={c.archived_at ? "yes" : undefined}>
                      <td>
                        <input type="checkbox" aria-label={`select ${c.name}`} checked={selected.includes(c.id)} onChange={() => toggle(c.id)} />
                      </td>
                      <td className="num mono">#{c.id}</td>
                      <td className="wrap campaign-name"><Link to={`/campaigns/${c.id}`}>{c.name}</Link>{c.archived_at && <> <span className="badge" title={`archived ${fmtDate(c.archived_at)}`}>archived</span></>}{c.robot_twin && <> <TwinBadge /></>}</td>
                      <td>{c.algorithm.toUpperCase()}{c.spec.split ? " + split" : ""}</td>
                      <td className="col-wide">{c.robot_kind}</td>
                      <td className="wrap"><StatusBadge status={c.status} />{c.status_reason && <div className="muted">{c.status_reason}</div>}<StaleBadge flag={stale.get(c.id)} /></td>
                      <td data-testid="progress"><Progress done={c.iteration} total={c.n_iter} />{etaOf(c.id) && <div className="muted" data-testid="eta">{etaOf(c.id)}</div>}</td>
                      <td className="num col-wide" data-testid="experiments">{c.experiments}</td>
                      <td className="num">
                        <span data-testid="best-x-fitness" title="the best re-walked X^i">{fmt(c.best_fitness)}</span>
                        <div className="muted" data-testid="best-fitness" title="the best single walk, not re-walked">walk {fmt(c.best_walk_fitness)}</div>
                      </td>
                      <td className="col-wide">{fmtDate(c.created_at)}</td>
                    </tr>
                  ))}
                </tbody>
              </table>
            </div>
          );
        }}
      </QueryView>
    </section>
  );
}
