/** The sim-to-real hand-off (section 6.2): a real campaign for a robot from a finished simulated one.
 * Choose the robot, the run, which parameters are learned and which are split left / right; the
 * server's preview shows the real campaign's spec before anything is made. */
import { keepPreviousData, useMutation, useQuery } from "@tanstack/react-query";
import { useState, type FormEvent } from "react";
import { Link, useNavigate, useParams } from "react-router-dom";
import { api, unwrap } from "../api/client";
import type { components } from "../api/schema";
import { useCampaign, useLearning } from "../api/queries";
import type { Campaign } from "../api/types";
import { can, useSession } from "../auth";
import { fmt } from "../components/format";
import { Empty, ErrorState, Loading, QueryView } from "../components/States";
import { parseDecimal } from "../transforms/decimal";
import { problem, useRobots } from "./RobotsPage";
import { ParameterName } from "../components/ParameterName";
import { describeBest } from "../components/Outcome";

type HandoffIn = components["schemas"]["HandoffIn"];

const base = (name: string) => name.replace(/_(left|right)$/, "");

export function HandoffPage() {
  const id = Number(useParams().campaignId);
  const campaign = useCampaign(id);
  const { me } = useSession();
  if (!can.steer(me?.role)) return <Empty title="The hand-off needs the scientist role.">Ask an admin to grant it.</Empty>;
  return (
    <QueryView query={campaign} what="the campaign">
      {(c) =>
        c.robot_kind !== "simulated" || c.status !== "finished" ? (
          <Empty title={`Campaign #${c.id} cannot be handed off: it is a ${c.status} ${c.robot_kind} campaign.`}>
            Only a finished simulated campaign hands its best parameters to a real robot.{" "}
            <Link to={`/campaigns/${c.id}`}>Back to the campaign</Link>
          </Empty>
        ) : (
          <HandoffForm source={c} />
        )
      }
    </QueryView>
  );
}

function HandoffForm({ source }: { source: Campaign }) {
  const navigate = useNavigate();
  const robots = useRobots();
  const learning = useLearning(source.id);
  const [robotId, setRobotId] = useState<number | null>(null);
  const [runKey, setRunKey] = useState<string>("");
  const [learn, setLearn] = useState<string[] | null>(null); // null: the run's relevant ones
  const [split, setSplit] = useState<string[]>([]);
  const [algorithm, setAlgorithm] = useState<"pg" | "pgpr">("pg");
  const [nIter, setNIter] = useState("6");
  const [lambda, setLambda] = useState("2");
  const [duration, setDuration] = useState("20");
  const [eta, setEta] = useState(String(source.spec.eta ?? ""));
  const [name, setName] = useState("");
  const [start, setStart] = useState(true);
  const inService = (robots.data ?? []).filter((r) => r.retired_at === null);
  const chosenRobot = robotId ?? inService[0]?.id ?? null;

  // Numbers as typed (a comma or a point); one that cannot be read stops the preview and says why.
  const numbers = { n_iter: nIter, Lambda: lambda, eta, duration_s: duration };
  const parsed = Object.fromEntries(Object.entries(numbers).map(([k, v]) => [k, parseDecimal(v)]));
  const unreadable = Object.entries(parsed).flatMap(([k, p]) => (p.ok ? [] : [`${k}: ${p.message}`]));
  const value = (k: keyof typeof numbers) => {
    const p = parsed[k];
    return p && p.ok ? p.value : Number.NaN;
  };
  const body: HandoffIn = {
    source_campaign_id: source.id,
    run_key: runKey === "" ? null : Number(runKey),
    learn,
    split,
    algorithm,
    n_iter: value("n_iter"),
    Lambda: value("Lambda"),
    eta: value("eta"),
    seed: source.seed,
    // noise: the server's default (the generated type marks it required); a real robot has no simulation noise
    task: { kind: "line", duration_s: value("duration_s"), noise: "sim" },
    ...(name.trim() ? { name: name.trim() } : {}),
    start,
  };
  const preview = useQuery({
    queryKey: ["handoff-preview", chosenRobot, body],
    enabled: chosenRobot !== null && unreadable.length === 0,
    placeholderData: keepPreviousData,
    retry: false,
    queryFn: async () =>
      unwrap(await api.POST("/api/robots/{robot_id}/handoff/preview", { params: { path: { robot_id: chosenRobot! } }, body })),
  });
  const create = useMutation({
    mutationFn: async () =>
      unwrap(await api.POST("/api/robots/{robot_id}/handoff", { params: { path: { robot_id: chosenRobot! } }, body })),
    onSuccess: (made) => navigate(`/campaigns/${made.id}`),
  });

  if (robots.isPending || learning.isPending) return <Loading what="the robots and the source's runs" />;
  if (robots.error) return <ErrorState error={robots.error} retry={() => void robots.refetch()} />;
  const runs = learning.data?.runs ?? [];
  const spec = preview.data;
  const parameters = spec?.parameters ?? [];
  const names = [...new Set(parameters.map((p) => base(p.name)))];
  const learned = new Set(parameters.filter((p) => p.learned).map((p) => base(p.name)));
  const toggle = (list: string[], item: string) => (list.includes(item) ? list.filter((x) => x !== item) : [...list, item]);

  function submit(event: FormEvent) {
    event.preventDefault();
    if (chosenRobot !== null) create.mutate();
  }

  return (
    <section className="page">
      <div className="page-head">
        <div>
          <div className="sub">
            <Link to={`/campaigns/${source.id}`}>← #{source.id} {source.name}</Link>
          </div>
          <h1>Hand off to a real robot</h1>
          <div className="sub">
            A real-robot campaign that starts from the best parameters of campaign #{source.id}, scored by an operator (paper,
            section 6.2).
          </div>
        </div>
      </div>
      {inService.length === 0 ? (
        <Empty title="No robot is in service.">
          Register one on the <Link to="/robots">Robots</Link> page first.
        </Empty>
      ) : (
        <form className="grid grid-2" onSubmit={submit} aria-label="Hand-off">
          <fieldset>
            <legend>Robot and start</legend>
            <div className="form-grid">
              <label>
                Robot
                <select name="robot" value={chosenRobot ?? ""} onChange={(e) => setRobotId(Number(e.target.value))}>
                  {inService.map((r) => (
                    <option key={r.id} value={r.id}>
                      {r.name}
                    </option>
                  ))}
                </select>
              </label>
              <label>
                Start from run
                <select name="run" value={runKey} onChange={(e) => setRunKey(e.target.value)}>
                  <option value="">the best set</option>
                  {runs
                    .filter((r) => r.best !== null)
                    .map((r) => (
                      <option key={r.run_key} value={r.run_key}>
                        {r.name} ({describeBest(r.best)})
                      </option>
                    ))}
                </select>
              </label>
              <label>
                Algorithm
                <select name="algorithm" value={algorithm} onChange={(e) => setAlgorithm(e.target.value as "pg" | "pgpr")}>
                  <option value="pg">PG</option>
                  <option value="pgpr">PGPR</option>
                </select>
              </label>
              <label>
                Iterations N
                <input name="n_iter" inputMode="numeric" value={nIter} onChange={(e) => setNIter(e.target.value)} />
              </label>
              <label>
                Λ (policies per parameter)
                <input name="Lambda" inputMode="numeric" value={lambda} onChange={(e) => setLambda(e.target.value)} />
              </label>
              <label>
                η (step size)
                <input name="eta" inputMode="decimal" value={eta} onChange={(e) => setEta(e.target.value)} />
              </label>
              <label>
                Straight walk (s)
                <input name="duration_s" inputMode="decimal" value={duration} onChange={(e) => setDuration(e.target.value)} />
              </label>
              <label style={{ gridColumn: "1 / -1" }}>
                Name <span className="hint">(empty: named from what it runs)</span>
                <input name="name" value={name} placeholder={spec?.name ?? ""} onChange={(e) => setName(e.target.value)} />
              </label>
            </div>
          </fieldset>
          <fieldset>
            <legend>Parameters</legend>
            <p className="muted">
              Learned: {learn === null ? "those the run kept relevant at its end (J at its last iteration)" : "as ticked"}. Split:
              learned on each side, <code>_left</code> and <code>_right</code>.
            </p>
            <div className="table-wrap">
              <table>
                <thead>
                  <tr>
                    <th>Parameter</th>
                    <th>Learn</th>
                    <th>Split L/R</th>
                  </tr>
                </thead>
                <tbody>
                  {names.map((n) => (
                    <tr key={n}>
                      <td className="mono">{n}</td>
                      <td>
                        <input
                          type="checkbox"
                          aria-label={`learn ${n}`}
                          checked={learned.has(n)}
                          onChange={() => setLearn(toggle(learn ?? [...learned], n))}
                        />
                      </td>
                      <td>
                        <input type="checkbox" aria-label={`split ${n}`} checked={split.includes(n)} onChange={() => setSplit(toggle(split, n))} />
                      </td>
                    </tr>
                  ))}
                </tbody>
              </table>
            </div>
          </fieldset>
          <fieldset style={{ gridColumn: "1 / -1" }} aria-label="Preview">
            <legend>Preview of the real campaign</legend>
            {unreadable.length > 0 ? (
              <p className="field-error" role="alert">
                {unreadable.join(" ")}
              </p>
            ) : preview.error ? (
              <p className="field-error" role="alert">
                {problem(preview.error)}
              </p>
            ) : !spec ? (
              <Loading what="the preview" />
            ) : (
              <>
                <p data-testid="handoff-preview">
                  <strong>{spec.name}</strong>: {spec.algorithm.toUpperCase()}, {spec.n_iter} iterations, Λ = {spec.Lambda}, on{" "}
                  {spec.robot_name}; a straight walk of {spec.task?.duration_s} s; learns{" "}
                  {parameters.filter((p) => p.learned).map((p) => p.name).join(", ") || "nothing"}.
                </p>
                <div className="table-wrap">
                  <table>
                    <thead>
                      <tr>
                        <th>Parameter</th>
                        <th className="num">Start X⁰</th>
                        <th className="num">Lower</th>
                        <th className="num">Upper</th>
                        <th className="num" style={{ textTransform: "none" }}>ε</th>
                        <th>Learned</th>
                      </tr>
                    </thead>
                    <tbody>
                      {parameters.map((p) => (
                        <tr key={p.name}>
                          <td className="mono"><ParameterName name={p.name} /></td>
                          <td className="num">{fmt(p.initial, 4)}</td>
                          <td className="num">{fmt(p.lower, 4)}</td>
                          <td className="num">{fmt(p.upper, 4)}</td>
                          <td className="num">{fmt(p.eps, 4)}</td>
                          <td>{p.learned ? "yes" : "fixed"}</td>
                        </tr>
                      ))}
                    </tbody>
                  </table>
                </div>
              </>
            )}
            <div className="form-actions" style={{ marginTop: "0.75rem" }}>
              <label className="inline">
                <input type="checkbox" checked={start} onChange={(e) => setStart(e.target.checked)} /> start it at once
              </label>
              <button type="submit" className="primary" disabled={create.isPending || !spec || preview.isError || unreadable.length > 0}>
                Create the real campaign
              </button>
              {create.error && (
                <span className="field-error" role="alert">
                  {problem(create.error)}
                </span>
              )}
            </div>
          </fieldset>
        </form>
      )}
    </section>
  );
}
