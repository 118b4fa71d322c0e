/** Studies: groups of campaigns read together (the reproduction's sessions), and one study's page. */
import { useState } from "react";
import { Link, useParams } from "react-router-dom";
import { runSummaries } from "../api/adapters";
import { useCreateStudy, useLearningOf, useLive, useStudies, useStudy } from "../api/queries";
import type { Campaign } from "../api/types";
import { can, useSession } from "../auth";
import { LiveDot, Progress, StatusBadge } from "../components/bits";
import { SessionsChart } from "../components/charts";
import { ActionForm } from "../components/forms";
import { fmt, fmtDate, plural } from "../components/format";
import { Empty, ErrorState, Loading, QueryView } from "../components/States";
import { overlayRewalks, rewalkCurve, sessionsBand, type SessionsPoint, type XPoint } from "../transforms/rewalkCurve";

export function StudiesPage() {
  const studies = useStudies();
  const { me } = useSession();
  const live = useLive(null);
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Studies</h1>
          <div className="sub">Groups of campaigns read together: repeated sessions of a set-up and their mean ± sd. <LiveDot state={live} /></div>
        </div>
      </div>
      {can.steer(me?.role) && <CreateStudy />}
      <QueryView query={studies} what="the studies">
        {(rows) =>
          rows.length === 0 ? (
            <Empty title="No study yet.">
              A scientist creates one here (or <code>stridelab reproduce</code> does); campaigns join it when made with <code>POST /api/campaigns?study_id=N</code>.
            </Empty>
          ) : (
            <div className="table-wrap">
              <table data-testid="study-list">
                <thead><tr><th className="num">Id</th><th>Name</th><th>Description</th><th className="num">Campaigns</th><th>Created</th></tr></thead>
                <tbody>
                  {rows.map((s) => (
                    <tr key={s.id} data-study-id={s.id}>
                      <td className="num">#{s.id}</td>
                      <td><Link to={`/studies/${s.id}`}>{s.name}</Link></td>
                      <td className="wrap">{s.description}</td>
                      <td className="num">{s.campaign_ids.length}</td>
                      <td>{fmtDate(s.created_at)}</td>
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

function CreateStudy() {
  const create = useCreateStudy();
  const [name, setName] = useState("");
  const [description, setDescription] = useState("");
  return (
    <ActionForm label="Create a study" heading submit="Create study" mutation={create} variables={{ name: name.trim(), description }}
      check={() => (name.trim() === "" ? "Enter the study's name (e.g. Section 6.1.1, PG)." : null)}
      done={(study) => {
        setName("");
        setDescription("");
        return `Created study #${study.id}, ${study.name}.`;
      }}>
      <label>Name<input name="study-name" value={name} onChange={(e) => setName(e.target.value)} maxLength={200} /></label>
      <label>Description<input name="study-description" value={description} onChange={(e) => setDescription(e.target.value)} /></label>
    </ActionForm>
  );
}

/** The set-up a session belongs to within a study: sessions are averaged only within one. */
export function setupOf(campaign: Pick<Campaign, "algorithm" | "spec">): string {
  return `${campaign.algorithm.toUpperCase()}${campaign.spec.split ? " + split" : ""}`;
}

export function StudyPage() {
  const id = Number(useParams().studyId);
  const study = useStudy(id);
  const live = useLive(null);
  const steer = can.steer(useSession().me?.role);
  return (
    <QueryView query={study} what="the study">
      {(s) => (
        <section className="page">
          <div className="page-head">
            <div>
              <div className="sub"><Link to="/studies">← Studies</Link></div>
              <h1>{s.name}</h1>
              <div className="sub">study #{s.id} · {s.campaigns.length} campaigns · created {fmtDate(s.created_at)} · <LiveDot state={live} /></div>
              {s.description && <p>{s.description}</p>}
            </div>
            {steer && <Link className="button" to={`/campaigns/new?study=${s.id}`}>New campaign in this study</Link>}
          </div>
          {s.campaigns.length === 0 ? (
            <Empty title="This study has no campaigns yet.">Make campaigns in it with <code>POST /api/campaigns?study_id={s.id}</code>.</Empty>
          ) : (
            <>
              <Sessions campaigns={s.campaigns} />
              <CampaignTable campaigns={s.campaigns} />
            </>
          )}
        </section>
      )}
    </QueryView>
  );
}

interface Group {
  setup: string;
  campaigns: Campaign[];
  curves: XPoint[][];
  band: SessionsPoint[];
}

function Sessions({ campaigns }: { campaigns: Campaign[] }) {
  const learning = useLearningOf(campaigns.map((c) => c.id));
  const failed = learning.find((q) => q.error);
  if (failed) return <ErrorState error={failed.error} retry={() => void failed.refetch()} />;
  if (learning.some((q) => q.isPending)) return <Loading what="the sessions' curves" />;
  const groups = new Map<string, Group>();
  campaigns.forEach((campaign, k) => {
    const data = learning[k]!.data!;
    const root = runSummaries(data.runs, data.iterations.filter((it) => it.status === "closed"))[0];
    const setup = setupOf(campaign);
    const group = groups.get(setup) ?? { setup, campaigns: [], curves: [], band: [] };
    group.campaigns.push(campaign);
    group.curves.push(root ? rewalkCurve(root) : []);
    groups.set(setup, group);
  });
  for (const group of groups.values()) group.band = sessionsBand(group.curves);
  const list = [...groups.values()];
  if (list.every((g) => g.band.length === 0)) {
    return <Empty title="No re-walked X^i yet.">The curves fill in as each campaign's X⁰ and X^i are re-walked; this page updates by itself.</Empty>;
  }
  return (
    <>
      <div className="grid grid-2">
        {list.map((g) => (
          <SessionsChart key={g.setup} title={`${g.setup}: F of X^i re-walked, ${plural(g.campaigns.length, "session")}`} testId={`sessions-${g.setup}`}
            band={g.band} rows={overlayRewalks(g.curves)} names={g.campaigns.map((c) => `#${c.id} ${c.name}`)} />
        ))}
      </div>
      <section className="card scroll-x">
        <h2>Mean ± sd across sessions</h2>
        <p className="muted">F of X^i re-walked, per iteration over the sessions of each set-up that have it (sample sd, n − 1).</p>
        <table data-testid="sessions-table">
          <thead>
            <tr><th className="num">Iteration</th>{list.map((g) => <th key={g.setup} className="num">{g.setup} (n)</th>)}</tr>
          </thead>
          <tbody>
            {[...new Set(list.flatMap((g) => g.band.map((b) => b.iteration)))].sort((a, b) => a - b).map((i) => (
              <tr key={i} data-iteration={i}>
                <td className="num">{i}</td>
                {list.map((g) => {
                  const b = g.band.find((p) => p.iteration === i);
                  return (
                    <td key={g.setup} className="num" data-setup={g.setup}>
                      {b ? (
                        <>
                          <span data-testid="sessions-mean">{fmt(b.mean)}</span> ± <span data-testid="sessions-sd">{b.sessions > 1 ? fmt(b.sd) : "–"}</span>{" "}
                          <span className="muted">({b.sessions})</span>
                        </>
                      ) : "–"}
                    </td>
                  );
                })}
              </tr>
            ))}
          </tbody>
        </table>
      </section>
    </>
  );
}

function CampaignTable({ campaigns }: { campaigns: Campaign[] }) {
  return (
    <section>
      <h2>Campaigns</h2>
      <div className="table-wrap">
        <table data-testid="study-campaigns">
          <thead>
            <tr><th className="num">Id</th><th>Name</th><th>Algorithm</th><th>Status</th><th className="num">Progress</th><th className="num">Experiments</th>
              <th className="num" title="the best X^i by its re-walks">Best set (re-walked F)</th><th className="num">seed</th></tr>
          </thead>
          <tbody>
            {campaigns.map((c) => (
              <tr key={c.id} data-campaign-id={c.id}>
                <td className="num">#{c.id}</td>
                <td><Link to={`/campaigns/${c.id}`}>{c.name}</Link></td>
                <td>{setupOf(c)}</td>
                <td><StatusBadge status={c.status} /></td>
                <td className="num"><Progress done={c.iteration} total={c.n_iter} /></td>
                <td className="num" data-testid="experiments">{c.experiments}</td>
                <td className="num" data-testid="best-x">{fmt(c.best_fitness)}</td>
                <td className="num">{c.seed}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </section>
  );
}
