/** The sim-to-real hand-off (section 6.2): a real campaign for a robot from a finished simulated one.
 * Choose the robot, the run, which parameters are learned and which are split left / right; the
 * server's preview shows the real campaign's spec before anything is made. */
import { useState, type FormEvent } from "react";
import { Link, useNavigate, useParams } from "react-router-dom";
import { ApiError } from "../api/client";
import type { components } from "../api/schema";
import { useCampaign, useHandoff, useHandoffPreview, useLearning, useRobots } from "../api/queries";
import type { Campaign } from "../api/types";
import { can, useSession } from "../auth";
import { problem } from "../components/forms";
import { fmt } from "../components/format";
import { Empty, ErrorState, Loading, QueryView } from "../components/States";
import { NumberInput } from "../components/NumberInput";
import { ScaleFields } from "../components/ScaleFields";
import { formFromSpec, readNumbers, SCALE_PATHS, type Scalars } from "../transforms/specForm";
import { fieldErrors } from "../transforms/validation";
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
  // Numbers as typed (a comma or a point), by body path; the scale starts at the source's (the defaults).
  const [numbers, setNumbers] = useState<Scalars>(() => {
    const scalars = formFromSpec(source.spec).scalars;
    return { n_iter: "6", Lambda: "2", eta: scalars.eta ?? "", "task.duration_s": "20", ...Object.fromEntries(SCALE_PATHS.map((p) => [p, scalars[p] ?? ""])) };
  });
  const setNumber = (path: string, text: string) => setNumbers((n) => ({ ...n, [path]: text }));
  const [name, setName] = useState("");
  const [start, setStart] = useState(true);
  const inService = (robots.data ?? []).filter((r) => r.retired_at === null);
  const chosenRobot = robotId ?? inService[0]?.id ?? null;

  // A number that cannot be read stops the preview and says why at its field; an empty one is the server's default.
  const read = readNumbers(numbers, ["n_iter", "Lambda", "eta", "task.duration_s", ...SCALE_PATHS]);
  const unreadable = Object.keys(read.problems);
  const typed = read.body as Pick<HandoffIn, "n_iter" | "Lambda" | "eta" | "real"> & { task?: { duration_s?: number } };
  const body: HandoffIn = {
    source_campaign_id: source.id,
    run_key: runKey === "" ? null : Number(runKey),
    learn,
    split,
    algorithm,
    n_iter: typed.n_iter,
    Lambda: typed.Lambda,
    eta: typed.eta,
    ...(typed.real ? { real: typed.real } : {}),
    seed: source.seed,
    // noise: the server's default (the generated type marks it required); a real robot has no simulation noise
    ...(typed.task?.duration_s !== undefined ? { task: { kind: "line", duration_s: typed.task.duration_s, noise: "sim" } } : {}),
    ...(name.trim() ? { name: name.trim() } : {}),
    start,
  };
  const preview = useHandoffPreview(chosenRobot, body, unreadable.length === 0);
  const create = useHandoff(chosenRobot);

  if (robots.isPending || learning.isPending) return <Loading what="the robots and the source's runs" />;
  if (robots.error) return <ErrorState error={robots.error} retry={() => void robots.refetch()} />;
  const runs = learning.data?.runs ?? [];
  // The server's refusal of the preview, at the fields it names.
  const refused = preview.error instanceof ApiError && preview.error.status === 422 ? fieldErrors(preview.error.detail) : {};
  const number = (path: string, label: string, hint?: string) => (
    <label data-field={path}>
      {label}
      <NumberInput name={path} integer={path === "n_iter" || path === "Lambda"} hint={hint} error={refused[path]} value={String(numbers[path] ?? "")} onChange={(text) => setNumber(path, text)} />
    </label>
  );
  const spec = preview.data;
  const parameters = spec?.parameters ?? [];
  const names = [...new Set(parameters.map((p) => base(p.name)))];
  const learned = new Set(parameters.filter((p) => p.learned).map((p) => base(p.name)));
  const toggle = (list: string[], item: string) => (list.includes(item) ? list.filter((x) => x !== item) : [...list, item]);

  function submit(event: FormEvent) {
    event.preventDefault();
    if (chosenRobot !== null) create.mutate(body, { onSuccess: (made) => navigate(`/campaigns/${made.id}`) });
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
              {number("n_iter", "Iterations N")}
              {number("Lambda", "Λ (policies per parameter)")}
              {number("eta", "η (step size)")}
              {number("task.duration_s", "Straight walk (s)")}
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
              learned on each side, <code>_left</code> and <code>_right</code>, each side driving its own leg (the simulated gait
              walks the mean of a pair for <code>ss_ratio</code> and <code>X_ds</code>, which both legs share: docs/gait.md, “Per
              leg”).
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
          <div style={{ gridColumn: "1 / -1" }}>
            <ScaleFields values={numbers} errors={refused} onChange={setNumber} />
          </div>
          <fieldset style={{ gridColumn: "1 / -1" }} aria-label="Preview">
            <legend>Preview of the real campaign</legend>
            {unreadable.length > 0 ? (
              <p className="field-error" role="alert">
                Nothing is previewed or sent while {unreadable.length === 1 ? "a number" : `${unreadable.length} numbers`} cannot be read:{" "}
                {Object.entries(read.problems).map(([path, message]) => `${path}: ${message}`).join(" ")}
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
