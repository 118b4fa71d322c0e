/**
 * The create-campaign form's state and the spec body it sends. Numbers are kept as the text the
 * user typed and read by the one locale-safe reader (``readNumber``: a comma or a point); a text
 * that cannot be read is a problem at its field, and the form sends nothing until it is fixed.
 */
import { numberText, readNumber } from "./decimal";

export interface ParameterRow {
  name: string;
  learned: boolean;
  lower: string;
  upper: string;
  initial: string;
  eps: string;
}

/** Every scalar field of the spec by its body path ("task.radius_m"), as text or a flag. */
export type Scalars = Record<string, string | boolean>;

export interface SpecForm {
  scalars: Scalars;
  parameters: ParameterRow[];
}

/** The spec's scalar fields by body path; the form renders these (and only these) inputs. */
export const SCALAR_PATHS = [
  "name", "algorithm", "split", "seed", "robot_kind", "robot_name",
  "eta", "eta_mode", "Lambda", "n_iter",
  "relevance", "T_r", "null_quantile", "null_draws", "PR_start", "forgetting", "rewalks",
  "one_freeze_per_iteration", "min_policies",
  "task.kind", "task.duration_s", "task.speed_m_per_s", "task.radius_m", "task.omega_rad_per_s",
  "weights.fitness", "weights.lambda_L", "weights.lambda_P",
] as const;

/** A real robot's scoring scale (``real``: RealScoring), sent with a real-robot campaign only. */
export const SCALE_PATHS = [
  "real.stability_min", "real.stability_max", "real.stability_step",
  "real.distance_weight_per_m", "real.stability_weight", "real.fall_penalty", "real.max_distance_m",
] as const;

const TEXT_PATHS = new Set(["name", "algorithm", "robot_kind", "robot_name", "eta_mode", "relevance", "task.kind", "weights.fitness"]);

/** The fields that take whole numbers. */
export const INTEGER_PATHS = new Set(["seed", "Lambda", "n_iter", "null_draws", "PR_start", "rewalks", "min_policies"]);

/** A value as form text; numbers as ``numberText`` writes them, which the reader reads back. */
const text = (value: unknown): string => {
  if (value === null || value === undefined) return "";
  return typeof value === "number" ? numberText(value) : String(value);
};

function read(spec: Record<string, unknown>, path: string): unknown {
  return path.split(".").reduce<unknown>((node, key) => (node as Record<string, unknown> | undefined)?.[key], spec);
}

export function formFromSpec(spec: Record<string, unknown>): SpecForm {
  const scalars: Scalars = {};
  for (const path of [...SCALAR_PATHS, ...SCALE_PATHS]) {
    const value = read(spec, path);
    scalars[path] = typeof value === "boolean" ? value : text(value);
  }
  const parameters = ((spec.parameters as Record<string, unknown>[] | undefined) ?? []).map((p) => ({
    name: text(p.name),
    learned: p.learned !== false,
    lower: text(p.lower),
    upper: text(p.upper),
    initial: text(p.initial),
    eps: text(p.eps),
  }));
  return { scalars, parameters };
}

function put(body: Record<string, unknown>, path: string, value: unknown): void {
  const keys = path.split(".");
  let node = body;
  for (const key of keys.slice(0, -1)) node = (node[key] ??= {}) as Record<string, unknown>;
  node[keys.at(-1)!] = value;
}

/** A request body and the fields whose text cannot be read (path -> why), where nothing is sent. */
export interface ReadForm {
  body: Record<string, unknown>;
  problems: Record<string, string>;
}

/**
 * The numbers at ``paths`` of ``values`` as a nested body ("task.duration_s" -> {task: {duration_s}}):
 * an empty field is left out (the server's default), a text ``readNumber`` refuses is a problem.
 */
export function readNumbers(values: Scalars, paths: readonly string[], into: ReadForm = { body: {}, problems: {} }): ReadForm {
  for (const path of paths) {
    const value = values[path];
    if (typeof value !== "string" || value.trim() === "") continue;
    const parsed = readNumber(value, INTEGER_PATHS.has(path));
    if (parsed.ok) put(into.body, path, parsed.value);
    else into.problems[path] = parsed.message;
  }
  return into;
}

/** The request body (empty optional fields left out, so the server fills its defaults) and its problems. */
export function specFromForm(form: SpecForm): ReadForm {
  const read: ReadForm = { body: {}, problems: {} };
  for (const path of SCALAR_PATHS) {
    const value = form.scalars[path];
    if (typeof value === "boolean") put(read.body, path, value);
    else if (TEXT_PATHS.has(path) && value !== undefined && value.trim() !== "") put(read.body, path, value.trim());
  }
  readNumbers(form.scalars, SCALAR_PATHS.filter((path) => !TEXT_PATHS.has(path)), read);
  if (form.scalars.robot_kind === "real") readNumbers(form.scalars, SCALE_PATHS, read);
  read.body.parameters = form.parameters.map((p) => {
    const row: Scalars = { lower: p.lower, upper: p.upper, initial: p.initial, eps: p.eps };
    const cells = readNumbers(row, ["lower", "upper", "initial", "eps"]);
    for (const [key, message] of Object.entries(cells.problems)) read.problems[`parameters.${p.name}.${key}`] = message;
    return { name: p.name, learned: p.learned, ...cells.body };
  });
  return read;
}

/** The fields a task kind uses (the server refuses the others). */
export const TASK_FIELDS: Record<string, string[]> = {
  circle: ["task.speed_m_per_s", "task.radius_m"],
  line: ["task.speed_m_per_s"],
  turn: ["task.omega_rad_per_s"],
};

/** Clears the task fields the chosen kind does not use, so the body stays valid. */
export function withTaskKind(form: SpecForm, kind: string): SpecForm {
  const scalars: Scalars = { ...form.scalars, "task.kind": kind };
  for (const path of ["task.speed_m_per_s", "task.radius_m", "task.omega_rad_per_s"]) {
    if (!(TASK_FIELDS[kind] ?? []).includes(path)) scalars[path] = "";
  }
  return { ...form, scalars };
}

/**
 * A branch: the parent's spec, started from `bestValues`, with `frozen` parameters no longer learned
 * (a split run's fixed ones), under a new name.
 */
export function branchForm(
  parent: SpecForm,
  parentName: string,
  bestValues: Record<string, number>,
  frozen: readonly string[],
): SpecForm {
  return {
    scalars: { ...parent.scalars, name: `${parentName} (branch)` },
    parameters: parent.parameters.map((p) => ({
      ...p,
      initial: bestValues[p.name] !== undefined ? numberText(bestValues[p.name]!) : p.initial,
      learned: p.learned && !frozen.includes(p.name),
    })),
  };
}

/**
 * The name after a switch of algorithm, while the name was not typed by hand: a leading "PG" or
 * "PGPR" becomes the new algorithm's ("PG, paper section 6.1" -> "PGPR, paper section 6.1"); a
 * name without one is left alone.
 */
export function nameForAlgorithm(name: string, algorithm: string): string {
  return name.replace(/^(PGPR|PG)(?![A-Za-z0-9])/i, algorithm.toUpperCase());
}
