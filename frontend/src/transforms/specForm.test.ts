import { describe, expect, it } from "vitest";
import { branchForm, formFromSpec, nameForAlgorithm, specFromForm, withTaskKind } from "./specForm";

const spec = {
  name: "PG, paper section 6.1",
  algorithm: "pg",
  eta: 0.05,
  Lambda: 2,
  n_iter: 20,
  split: false,
  task: { kind: "circle", duration_s: 20, speed_m_per_s: null, radius_m: 1 },
  weights: { lambda_L: 1, lambda_P: 1 },
  seed: 1,
  robot_kind: "simulated",
  robot_name: null,
  parameters: [
    { name: "X_tot", lower: 0, upper: 0.1, initial: 0.05, eps: 0.005, learned: true },
    { name: "K_S", lower: 0, upper: 0.6, initial: 0.2, eps: 0.03, learned: false },
  ],
};

describe("specForm", () => {
  it("round-trips a spec, leaving out empty optional fields", () => {
    const { body, problems } = specFromForm(formFromSpec(spec));
    expect(problems).toEqual({});
    expect(body).toMatchObject({ name: spec.name, eta: 0.05, Lambda: 2, split: false, seed: 1 });
    expect(body.task).toEqual({ kind: "circle", duration_s: 20, radius_m: 1 });
    expect(body.parameters).toEqual(spec.parameters);
    expect("robot_name" in body).toBe(false);
  });

  it("shows numbers without float noise", () => {
    const form = formFromSpec({ ...spec, parameters: [{ name: "X_tot", eps: 0.005000000000000001 }] });
    expect(form.parameters[0]!.eps).toBe("0.005");
  });

  it("reads a decimal comma, and names each field it cannot read", () => {
    const form = formFromSpec(spec);
    form.scalars.eta = "0,05";
    form.scalars["task.duration_s"] = "7,5";
    form.scalars.n_iter = "1,000";
    form.scalars.seed = "2.5";
    form.parameters[0]!.eps = "-0,01";
    form.parameters[1]!.upper = "1.000,5";
    const { body, problems } = specFromForm(form);
    expect(body.eta).toBe(0.05);
    expect(body.task).toMatchObject({ duration_s: 7.5 });
    expect((body.parameters as { eps: unknown }[])[0]!.eps).toBe(-0.01);
    expect(Object.keys(problems).sort()).toEqual(["n_iter", "parameters.K_S.upper", "seed"]);
    expect(problems.n_iter).toContain("thousands separator");
    expect(problems.seed).toContain("whole number");
    expect(problems["parameters.K_S.upper"]).toContain("mixes a comma and a point");
  });

  it("sends the real scale only for a real robot", () => {
    const form = formFromSpec({ ...spec, real: { stability_step: 0.5, fall_penalty: 10 } });
    expect(form.scalars["real.stability_step"]).toBe("0.5");
    expect("real" in specFromForm(form).body).toBe(false);
    form.scalars.robot_kind = "real";
    form.scalars["real.fall_penalty"] = "12,5";
    expect(specFromForm(form).body.real).toEqual({ stability_step: 0.5, fall_penalty: 12.5 });
  });

  it("clears task fields the chosen kind does not use", () => {
    const turn = withTaskKind(formFromSpec(spec), "turn");
    expect(turn.scalars["task.radius_m"]).toBe("");
    expect(specFromForm(turn).body.task).toEqual({ kind: "turn", duration_s: 20 });
  });

  it("branches from the best values, unlearning the frozen parameters", () => {
    const form = formFromSpec(spec);
    const branch = branchForm(form, "PG", { X_tot: 0.07, K_S: 0.2 }, ["X_tot"]);
    expect(branch.scalars.name).toBe("PG (branch)");
    expect(branch.parameters[0]).toMatchObject({ initial: "0.07", learned: false });
    expect(branch.parameters[1]).toMatchObject({ initial: "0.2", learned: false });
    expect(form.parameters[0]!.learned).toBe(true);
  });
});

describe("nameForAlgorithm", () => {
  it("follows the algorithm", () => {
    expect(nameForAlgorithm("PG, paper section 6.1", "pgpr")).toBe("PGPR, paper section 6.1");
    expect(nameForAlgorithm("PGPR, paper section 6.1", "pg")).toBe("PG, paper section 6.1");
    expect(nameForAlgorithm("pg run 3", "pgpr")).toBe("PGPR run 3");
    expect(nameForAlgorithm("PGx lab", "pgpr")).toBe("PGx lab");
    expect(nameForAlgorithm("my walk", "pgpr")).toBe("my walk");
  });
});
