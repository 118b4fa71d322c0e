/** The campaign list: status, progress, experiments, best fitness; live over SSE. */
import { useState } from "react";
import { Link, useNavigate } from "react-router-dom";
import { useCampaigns, useLive } from "../api/queries";
import { can, useSession } from "../auth";
import { LiveDot, Progress, StatusBadge } from "../components/bits";
import { fmt, fmtDate } from "../components/format";
import { StaleBadge, useStaleFlags } from "../components/Stale";
import { Empty, QueryView } from "../components/States";

export function CampaignsPage() {
  const campaigns = useCampaigns();
  const live = useLive(null);
  const stale = useStaleFlags();
  const { me } = useSession();
  const navigate = useNavigate();
  const [selected, setSelected] = useState<number[]>([]);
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
      <QueryView query={campaigns} what="campaigns">
        {(list) =>
          list.length === 0 ? (
            <Empty title="No campaigns yet.">
              {can.steer(me?.role) ? (
                <>Create one: <Link to="/campaigns/new">start from the paper's set-up</Link>, PG or PGPR.</>
              ) : (
                "A scientist creates campaigns; they appear here as soon as they exist."
              )}
            </Empty>
          ) : (
            <div className="table-wrap">
              <table data-testid="campaign-table">
                <thead>
                  <tr>
                    <th aria-label="select" />
                    <th>Campaign</th>
                    <th>Algorithm</th>
                    <th>Robot</th>
                    <th>Status</th>
                    <th>Progress (iteration)</th>
                    <th className="num">Experiments</th>
                    <th className="num">Best fitness</th>
                    <th>Created</th>
                  </tr>
                </thead>
                <tbody>
                  {list.map((c) => (
                    <tr key={c.id} data-campaign-id={c.id}>
                      <td>
                        <input type="checkbox" aria-label={`select ${c.name}`} checked={selected.includes(c.id)} onChange={() => toggle(c.id)} />
                      </td>
                      <td><Link to={`/campaigns/${c.id}`}>{c.name}</Link></td>
                      <td>{c.algorithm.toUpperCase()}{c.spec.split ? " + split" : ""}</td>
                      <td>{c.robot_kind}</td>
                      <td><StatusBadge status={c.status} />{c.status_reason && <div className="muted">{c.status_reason}</div>}<StaleBadge flag={stale.get(c.id)} /></td>
                      <td data-testid="progress"><Progress done={c.iteration} total={c.n_iter} /></td>
                      <td className="num" data-testid="experiments">{c.experiments}</td>
                      <td className="num" data-testid="best-fitness">{fmt(c.best_fitness)}</td>
                      <td>{fmtDate(c.created_at)}</td>
                    </tr>
                  ))}
                </tbody>
              </table>
            </div>
          )
        }
      </QueryView>
    </section>
  );
}
