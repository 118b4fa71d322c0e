/** Create a campaign: every field of the spec, defaults from the server, errors at their fields. */
import { useEffect, useMemo, useState, type FormEvent, type ReactNode } from "react";
import { Link, useNavigate, useSearchParams } from "react-router-dom";
import { createCampaign, useCampaignWithRuns, useDefaultSpec, useExamples, useRobots } from "../api/queries";
import type { CampaignSpec, CampaignSpecIn } from "../api/types";
import { can, useSession } from "../auth";
import { NumberInput } from "../components/NumberInput";
import { ParameterName } from "../components/ParameterName";
import { ScaleFields } from "../components/ScaleFields";
import { Empty, ErrorState, Loading } from "../components/States";
import { CampaignSize } from "../components/Eta";
import { branchForm, formFromSpec, INTEGER_PATHS, nameForAlgorithm, specFromForm, TASK_FIELDS, withTaskKind, type SpecForm } from "../transforms/specForm";
import { FORM, fieldErrors } from "../transforms/validation";

type Errors = Record<string, string>;

/** The form's starting point: the server's defaults (the paper's PG set-up), or a branch's parent. */
function useStartingForm(fromId: number | null) {
  const defaults = useDefaultSpec();
  const parent = useCampaignWithRuns(fromId);
  const branched = useMemo(() => {
    if (!parent.data) return undefined;
    const { campaign, runs, outcome } = parent.data;
    // The campaign's best set (its outcome): the best re-walked X^i, or without re-walks the final X^i.
    const run = runs.find((r) => r.run_key === outcome.run_key);
    return branchForm(formFromSpec(campaign.spec), campaign.name, outcome.parameters, Object.keys(run?.frozen ?? {}));
  }, [parent.data]);
  // One form object per fetched spec: the editor resets to `initial` when it changes, so a re-render
  // must not hand it a new (equal) object and wipe what was typed.
  const fromDefaults = useMemo(() => defaults.data && formFromSpec(defaults.data), [defaults.data]);
  if (fromId !== null) return { form: branched, error: parent.error, retry: parent.refetch };
  return { form: fromDefaults, error: defaults.error, retry: defaults.refetch };
}

export function NewCampaignPage() {
  const [search] = useSearchParams();
  const fromId = search.get("from") ? Number(search.get("from")) : null;
  const { me } = useSession();
  const start = useStartingForm(fromId);
  if (!can.steer(me?.role)) return <Empty title="Creating campaigns needs the scientist role.">Ask an admin to grant it.</Empty>;
  if (start.error) return <ErrorState error={start.error} retry={() => void start.retry()} />;
  if (!start.form) return <Loading what="the default set-up" />;
  const study = search.get("study") ? Number(search.get("study")) : null;
  return <SpecEditor initial={start.form} branchOf={fromId} studyId={study !== null && Number.isInteger(study) && study > 0 ? study : null} />;
}

function SpecEditor({ initial, branchOf, studyId }: { initial: SpecForm; branchOf: number | null; studyId: number | null }) {
  const navigate = useNavigate();
  const [form, setForm] = useState(initial);
  const [errors, setErrors] = useState<Errors>({});
  const [startNow, setStartNow] = useState(true);
  const [busy, setBusy] = useState(false);
  // Set when numbers typed cannot be read: nothing was sent (else the errors are the server's).
  const [unsent, setUnsent] = useState(false);
  // The name follows the algorithm until it is typed by hand (or an example or a branch sets it).
  const [nameTyped, setNameTyped] = useState(false);
  const robots = useRobots(form.scalars.robot_kind === "real");
  useEffect(() => setForm(initial), [initial]);

  const set = (path: string, value: string | boolean) => {
    if (path === "name") setNameTyped(true);
    setForm((f) => {
      if (path === "task.kind") return withTaskKind(f, String(value));
      const scalars = { ...f.scalars, [path]: value };
      if (path === "algorithm" && !nameTyped) scalars.name = nameForAlgorithm(String(f.scalars.name ?? ""), String(value));
      return { ...f, scalars };
    });
  };
  const setParam = (index: number, key: string, value: string | boolean) =>
    setForm((f) => ({ ...f, parameters: f.parameters.map((p, k) => (k === index ? { ...p, [key]: value } : p)) }));
  const examples = useExamples();
  const loadExample = (spec: CampaignSpec) => {
    setErrors({});
    setNameTyped(false);
    setForm(formFromSpec(spec));
  };

  async function submit(event: FormEvent) {
    event.preventDefault();
    const read = specFromForm(form);
    setUnsent(Object.keys(read.problems).length > 0);
    setErrors(read.problems);
    if (Object.keys(read.problems).length > 0) return;
    setBusy(true);
    try {
      const result = await createCampaign(read.body as CampaignSpecIn, startNow, studyId, branchOf);
      if (result.data) {
        navigate(`/campaigns/${result.data.id}`);
        return;
      }
      const detail = (result.error as { detail?: unknown } | undefined)?.detail;
      setErrors(result.response.status === 422 ? fieldErrors(detail, form.parameters.map((p) => p.name)) : { [FORM]: String(detail ?? result.response.statusText) });
    } catch {
      setErrors({ [FORM]: "The server cannot be reached: is `make run` still running?" });
    } finally {
      setBusy(false);
    }
  }

  const field = (path: string, label: ReactNode, hint?: string) =>
    path === "name" ? (
      <Field path={path} label={label} hint={hint} error={errors[path]}>
        <input name={path} type="text" value={String(form.scalars[path] ?? "")} onChange={(e) => set(path, e.target.value)} aria-invalid={!!errors[path]} />
      </Field>
    ) : (
      <Field path={path} label={label}>
        <NumberInput name={path} integer={INTEGER_PATHS.has(path)} hint={hint} error={errors[path]} value={String(form.scalars[path] ?? "")} onChange={(text) => set(path, text)} />
      </Field>
    );
  const select = (path: string, label: ReactNode, options: [string, string][]) => (
    <Field path={path} label={label} error={errors[path]}>
      <select name={path} value={String(form.scalars[path] ?? "")} onChange={(e) => set(path, e.target.value)} aria-invalid={!!errors[path]}>
        {options.map(([value, text]) => <option key={value} value={value}>{text}</option>)}
      </select>
    </Field>
  );
  const taskKind = String(form.scalars["task.kind"] ?? "circle");
  const shownErrors = new Set([...Object.keys(form.scalars).filter((path) => !path.startsWith("real.") || form.scalars.robot_kind === "real"), ...form.parameters.flatMap((p) => ["name", "lower", "upper", "initial", "eps", "learned"].map((k) => `parameters.${p.name}.${k}`))]);
  const elsewhere = Object.entries(errors).filter(([key]) => key !== FORM && !shownErrors.has(key));
  const learnedCount = form.parameters.filter((p) => p.learned).length;

  return (
    <form className="page" onSubmit={submit} noValidate>
      <div className="page-head">
        <div>
          <h1>{branchOf ? "Branch a campaign" : "New campaign"}</h1>
          <div className="sub">
            {branchOf ? <>From <Link to={`/campaigns/${branchOf}`}>campaign {branchOf}</Link>: its set-up, starting at its best re-walked set.</> : "Defaults: the paper's section 6.1 set-up (k = 8 learned parameters, Λ = 2, N_iter = 20, a circle)."}
            {studyId !== null && <> In <Link to={`/studies/${studyId}`}>study #{studyId}</Link>.</>}
          </div>
        </div>
        {!branchOf && (
          <div className="toolbar">
            <span className="muted">Start from an example:</span>
            {examples.isPending && <span className="spinner" aria-label="loading the examples" />}
            {examples.isError && <span className="field-error">The examples cannot be loaded ({examples.error.message}); the defaults stay.</span>}
            {examples.data?.map((example) => (
              <button key={example.file} type="button" title={`examples/${example.file}`} onClick={() => loadExample(example.spec)}>
                {example.name}
              </button>
            ))}
          </div>
        )}
      </div>
      {(errors[FORM] || elsewhere.length > 0 || Object.keys(errors).length > 0) && (
        <div className="state state-error" role="alert" style={{ marginBottom: "1rem" }}>
          <strong>{unsent ? "Nothing was sent: some numbers cannot be read" : "The server refused the campaign"}{Object.keys(errors).length > 1 ? `: ${Object.keys(errors).length} problems` : ""}.</strong>
          <div className="state-next">{errors[FORM] ?? "Fix the fields marked in red below and create it again."}</div>
          {elsewhere.map(([key, msg]) => <div key={key} className="field-error">{key}: {msg}</div>)}
        </div>
      )}
      <fieldset>
        <legend>Campaign</legend>
        <div className="form-grid">
          {field("name", "Name")}
          {select("algorithm", "Algorithm", [["pg", "PG (section 4.1)"], ["pgpr", "PGPR (section 4.2, Fig. 5)"]])}
          <Field path="split" label="Split runs" hint="section 6.1.2: fork a branch at each freeze" error={errors.split}>
            <input type="checkbox" name="split" checked={form.scalars.split === true} onChange={(e) => set("split", e.target.checked)} />
          </Field>
          {field("seed", "Seed", "same seed, same campaign")}
          {select("robot_kind", "Robot", [["simulated", "simulated (MuJoCo)"], ["real", "real NAO (operator scores)"]])}
          {form.scalars.robot_kind === "real" && (
            <Field path="robot_name" label="Robot name" error={errors.robot_name}>
              <select name="robot_name" value={String(form.scalars.robot_name ?? "")} onChange={(e) => set("robot_name", e.target.value)} aria-invalid={!!errors.robot_name}>
                <option value="">choose a robot…</option>
                {(robots.data ?? []).filter((r) => r.retired_at === null).map((r) => <option key={r.id} value={r.name}>{r.name}</option>)}
              </select>
              {robots.data && robots.data.filter((r) => r.retired_at === null).length === 0 && (
                <span className="hint">No robot is registered: <Link to="/robots">register one on the Robots page</Link>.</span>
              )}
            </Field>
          )}
        </div>
      </fieldset>
      <fieldset>
        <legend>Learning</legend>
        <div className="form-grid">
          {field("eta", "Step size η", "Fig. 5 line 19")}
          {select("eta_mode", "η is", [["fraction", "a fraction of each range Δj"], ["absolute", "absolute (parameter units)"]])}
          {field("Lambda", "Λ", `p = Λ·k = ${Number(form.scalars.Lambda) * learnedCount || "?"} policies`)}
          {field("n_iter", "N_iter", "iterations")}
          {field("rewalks", "Re-walks of each X^i", "held-out seeds, counted apart; empty: 4 simulated, 0 real")}
        </div>
      </fieldset>
      <fieldset>
        <legend>Relevance (PGPR and split mode; docs/engine.md)</legend>
        <div className="form-grid">
          {select("relevance", "Relevance rule", [["null-quantile", "null-quantile: against the campaign's own permutation null (any fitness scale)"], ["fixed", "fixed T_r (the paper's form, fitness units)"]])}
          {form.scalars.relevance === "fixed"
            ? field("T_r", "Relevance threshold T_r", "PGPR freezes at or below it, in fitness units")
            : [field("null_quantile", "Null quantile", "freeze at or below this quantile of the null, in ]0, 1["), field("null_draws", "Null draws", "permutations per iteration")]}
          {field("PR_start", "PR_start", "no freeze before this iteration")}
          {field("forgetting", "Forgetting factor λ", "in ]0, 1[")}
        </div>
        <div className="sub">Guards that depart from Fig. 5 (off in the paper's examples):</div>
        <div className="form-grid">
          <label className="chip">
            <input type="checkbox" name="one_freeze_per_iteration" checked={form.scalars.one_freeze_per_iteration === true} onChange={(e) => set("one_freeze_per_iteration", e.target.checked)} /> at most one freeze per iteration
          </label>
          {field("min_policies", "Policy floor", "at least this many policies per iteration (0: none)")}
        </div>
      </fieldset>
      <fieldset>
        <legend>Task and fitness</legend>
        <div className="form-grid">
          {select("task.kind", "Task", [["circle", "walk a circle"], ["line", "walk a straight line"], ["turn", "turn on the spot"]])}
          {field("task.duration_s", "Duration (s)")}
          {(TASK_FIELDS[taskKind] ?? []).includes("task.speed_m_per_s") && field("task.speed_m_per_s", "Speed (m/s)", "empty: the default")}
          {(TASK_FIELDS[taskKind] ?? []).includes("task.radius_m") && field("task.radius_m", "Radius (m)", "signed: + turns left")}
          {(TASK_FIELDS[taskKind] ?? []).includes("task.omega_rad_per_s") && field("task.omega_rad_per_s", "Yaw rate (rad/s)", "signed")}
          {select("weights.fitness", "Fitness", [["paper", "the paper's F = λ_L·L + λ_P·P"], ["robot-safe", "robot-safe: a fall fails, drive and clearance costs (docs/fitness.md)"]])}
          {field("weights.lambda_L", "Weight λ_L", "eq. 6: F = λ_L·L + λ_P·P")}
          {field("weights.lambda_P", "Weight λ_P")}
        </div>
      </fieldset>
      {form.scalars.robot_kind === "real" && (
        <ScaleFields values={form.scalars} errors={errors} onChange={(path, text) => set(path, text)} />
      )}
      <fieldset>
        <legend>Parameters (k = {learnedCount} learned)</legend>
        <table className="params-table symbols" data-testid="parameter-table">
          <thead><tr><th>Learned</th><th>Parameter</th><th>Lower</th><th>Upper</th><th>Initial X⁰</th><th>ε</th></tr></thead>
          <tbody>
            {form.parameters.map((p, index) => {
              const error = (key: string) => errors[`parameters.${p.name}.${key}`];
              return (
                <tr key={p.name} data-parameter={p.name}>
                  <td><input type="checkbox" aria-label={`learn ${p.name}`} checked={p.learned} onChange={(e) => setParam(index, "learned", e.target.checked)} /></td>
                  <td className="mono"><ParameterName name={p.name} />{error("name") && <p className="field-error">{error("name")}</p>}</td>
                  {(["lower", "upper", "initial", "eps"] as const).map((key) => (
                    <td key={key}>
                      <NumberInput name={`parameters.${p.name}.${key}`} aria-label={`${p.name} ${key}`} value={p[key]}
                        onChange={(text) => setParam(index, key, text)} error={error(key)} />
                    </td>
                  ))}
                </tr>
              );
            })}
          </tbody>
        </table>
      </fieldset>
      <CampaignSize spec={specFromForm(form).body} />
      <div className="form-actions">
        <button type="submit" className="primary" disabled={busy}>{busy ? "Creating…" : "Create campaign"}</button>
        <label className="chip"><input type="checkbox" checked={startNow} onChange={(e) => setStartNow(e.target.checked)} /> start it at once</label>
        <Link to="/">Cancel</Link>
      </div>
    </form>
  );
}

function Field({ path, label, hint, error, children }: { path: string; label: ReactNode; hint?: string; error?: string; children: ReactNode }) {
  return (
    <label data-field={path}>
      {label}
      {children}
      {hint && <span className="hint">{hint}</span>}
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
  );
}
