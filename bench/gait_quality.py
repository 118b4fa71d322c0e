"""How well 0X and the search reference walk: falls, speed, path error, clearance, torques,
self-contact, re-walk spread and robustness, in one run.

    python bench/gait_quality.py --json

For each parameter set (0X and the search reference, sim_worker/simulation/parameter_sets.py) on the
circle R = +1 m and -1 m, the line and the turn on the spot: --seeds seeds at 20 s and 60 s (falls,
speed, e, mean path error, mean F, sd F / mean F) with the 20 s walks' diagnostics
(sim_worker/simulation/diagnostics.py); the re-walk spread of F on the circle at each noise level;
the fall rate over --perturbations random changes of every parameter by up to +-5 % of its value and
of its range (on the circle); falls over sole friction 0.5 to 1.2 and with the datasheet's stall
torques (no gear losses) on every task; and the over-turning ratios F(commanded R 0.6 m, scored on 1
m) / F(commanded 1 m) and, on the line, F(commanded R 2 m) / F(straight). Per set also: falls and F
on the circle with every leg servo at each corner of the evidence's range
(sim_worker/simulation/servo.py), falls at `real` noise over --seeds seeds, executed speed against
X_tot / T_tot and footprint length against X_tot on the line, and each leg joint's torque-limit
share, RMS torque over its continuous rating and peak speed over its no-load speed. --campaign-seed
S first runs a fresh PG campaign (examples/paper-pg.yaml, seed S, --campaign-fitness) and evaluates
its learned set ("learned"). Trials run in a process pool, one per core.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from functools import cache
from pathlib import Path
from statistics import fmean
from typing import Any, get_args

import mujoco
import numpy as np
import yaml

from sim_worker.simulation.batch import spread
from sim_worker.simulation.diagnostics import walk_diagnostics
from sim_worker.simulation.gait import GAIT_PARAMETERS, T_TOT_S, resolve_parameters
from sim_worker.simulation.model import load_model
from sim_worker.simulation.parameter_sets import PARAMETER_SETS
from sim_worker.simulation.robot import GEAR_EFFICIENCY, NAO
from sim_worker.simulation.servo import (
    DAMPING_RATIO_RANGE,
    TIME_CONSTANT_RANGE_S,
    JointResponse,
    servo_for_response,
    set_servo,
)
from sim_worker.simulation.tasks import NoiseLevel, Task
from sim_worker.simulation.trial import RECORDING_RATE_HZ, run_trial, setup_trial, simulate
from sim_worker.simulation.walk_load import footprints_x_m

TASKS: dict[str, Task] = {
    "circle+1m": Task(kind="circle", radius_m=1.0),
    "circle-1m": Task(kind="circle", radius_m=-1.0),
    "line": Task(kind="line"),
    "turn": Task(kind="turn", omega_rad_per_s=0.3),
}
FRICTIONS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2)
Job = tuple[str, dict[str, float], dict[str, Any]]


@cache
def stall_model() -> mujoco.MjModel:
    """The scene with the datasheet's stall torques: the torque-speed lines without gear losses."""
    model = copy.deepcopy(load_model())
    model.actuator_forcerange[:] /= GEAR_EFFICIENCY
    model.dof_damping[:] /= GEAR_EFFICIENCY
    return model


SERVO_CORNERS = {
    f"T{t * 1e3:.1f}ms_D{d:.2f}": (t, d) for t in TIME_CONSTANT_RANGE_S for d in DAMPING_RATIO_RANGE
}


@cache
def servo_model(corner: str) -> mujoco.MjModel:
    """The scene with every leg servo at one corner of the evidence's range."""
    time_constant, damping = SERVO_CORNERS[corner]
    model = copy.deepcopy(load_model())
    for joint in NAO.leg_joints:
        servo = servo_for_response(joint, JointResponse(time_constant, damping))
        set_servo(model, [model.actuator(joint).id], servo)
    return model


def run_job(job: Job) -> dict[str, Any]:
    """One trial (or one trial's diagnostics or gait geometry): its figures as a dict."""
    kind, params, spec = job
    task = Task.model_validate(spec["task"])
    resolved = resolve_parameters(params)
    if kind == "diagnostics":
        setup = setup_trial(resolved, task, seed=spec["seed"])
        return walk_diagnostics(setup, resolved, task.omega >= 0.0).model_dump()
    if kind == "geometry":
        return geometry(resolved, task, spec["seed"])
    base = stall_model() if spec.get("stall") else None
    base = servo_model(spec["servo"]) if "servo" in spec else base
    outcome = run_trial(params, task, seed=spec["seed"], friction=spec.get("friction"), base=base)
    return outcome.metrics.model_dump()


def geometry(resolved: dict[str, float], task: Task, seed: int) -> dict[str, Any]:
    """A line walk's executed speed (centre of mass, after the ramp-in) and footprint length (the
    median advance between consecutive landings), against X_tot / T_tot and X_tot."""
    setup = setup_trial(resolved, task, seed=seed)
    walk = simulate(setup.model, setup.start, setup.ctrl)
    end = walk.fall_frame if walk.fall_frame is not None else len(walk.qpos) - 1
    start = round(5.0 * RECORDING_RATE_HZ)
    speed = (walk.com_xy_m[end, 0] - walk.com_xy_m[start, 0]) * RECORDING_RATE_HZ / (end - start)
    time_s = np.arange(1, end + 1) / RECORDING_RATE_HZ
    landings = footprints_x_m(
        setup.model, walk.qpos[1 : end + 1], time_s, resolved["ss_ratio"], True
    )
    footprint = float(np.median(np.diff(landings))) if landings.size > 1 else float("nan")
    return {
        "executed_speed_m_per_s": float(speed),
        "X_tot_over_T_tot_m_per_s": resolved["X_tot"] / T_TOT_S,
        "speed_ratio": float(speed) / (resolved["X_tot"] / T_TOT_S),
        "footprint_length_m": footprint,
        "X_tot_m": resolved["X_tot"],
        "footprint_over_X_tot": footprint / resolved["X_tot"],
        "fell": walk.fall_frame is not None,
    }


def perturbed(
    params: dict[str, float], rng: np.random.Generator, of_range: bool
) -> dict[str, float]:
    """Every parameter moved by a uniform draw of up to +-5 % of its value (or of its range)."""
    moved = {}
    for p in GAIT_PARAMETERS:
        size = (p.upper - p.lower) if of_range else abs(params[p.name])
        moved[p.name] = float(
            np.clip(params[p.name] + rng.uniform(-0.05, 0.05) * size, p.lower, p.upper)
        )
    return moved


def summary(rows: list[dict[str, Any]], task: Task) -> dict[str, Any]:
    fitness = [r["fitness"] for r in rows]
    return {
        "falls": sum(r["fell"] for r in rows),
        "speed_m_per_s": fmean(r["d_re_m"] / r["sim_time_s"] for r in rows)
        if task.kind != "turn"
        else None,
        "turn_rate_rad_per_s": fmean(r["turned_rad"] / r["sim_time_s"] for r in rows)
        if task.kind == "turn"
        else None,
        "e_m": fmean(r["e_m"] for r in rows),
        "mean_path_error_m": fmean(r["mean_path_error_m"] for r in rows),
        "F": fmean(fitness),
        "rewalk_sd_over_mean_F": spread(fitness),
    }


def plan(params: dict[str, float], seeds: int, perturbations: int) -> dict[str, list[Job]]:
    """Every group of jobs for one parameter set, by the key its figure is reported under."""
    groups: dict[str, list[Job]] = {}
    for name, task in TASKS.items():
        for duration in (20.0, 60.0):
            timed = task.model_copy(update={"duration_s": duration}).model_dump()
            groups[f"{name}/{duration:g}s"] = [
                ("trial", params, {"task": timed, "seed": s}) for s in range(seeds)
            ]
        groups[f"{name}/diagnostics"] = [
            ("diagnostics", params, {"task": task.model_dump(), "seed": s}) for s in range(seeds)
        ]
        groups[f"{name}/friction"] = [
            ("trial", params, {"task": task.model_dump(), "seed": 0, "friction": f})
            for f in FRICTIONS
        ]
        groups[f"{name}/stall"] = [
            ("trial", params, {"task": task.model_dump(), "seed": 0, "stall": True})
        ]
    circle = TASKS["circle+1m"]
    level: NoiseLevel
    for level in ("none", "sim", "real"):
        noisy = circle.model_copy(update={"noise": level}).model_dump()
        groups[f"noise/{level}"] = [
            ("trial", params, {"task": noisy, "seed": s}) for s in range(seeds)
        ]
    groups["servo_range"] = [
        ("trial", params, {"task": circle.model_dump(), "seed": 0, "servo": corner})
        for corner in SERVO_CORNERS
    ]
    groups["geometry/line"] = [
        ("geometry", params, {"task": TASKS["line"].model_dump(), "seed": 0})
    ]
    rng = np.random.default_rng(2009)
    for label, of_range in (("value", False), ("range", True)):
        groups[f"perturbed/{label}"] = [
            ("trial", perturbed(params, rng, of_range), {"task": circle.model_dump(), "seed": 0})
            for _ in range(perturbations)
        ]
    groups["overturn/circle"] = [
        (
            "trial",
            params,
            {"task": circle.model_copy(update={"command_radius_m": r}).model_dump(), "seed": 0},
        )
        for r in (0.6, 1.0)
    ]
    line = TASKS["line"]
    groups["overturn/line"] = [
        (
            "trial",
            params,
            {"task": line.model_copy(update={"command_radius_m": r}).model_dump(), "seed": 0},
        )
        for r in (2.0, None)
    ]
    return groups


def evaluate(params: dict[str, float], results: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """The named figures of one parameter set from its groups' results."""
    report: dict[str, Any] = {"params": params}
    z_sw = resolve_parameters(params)["Z_sw"]
    for name, task in TASKS.items():
        diagnostics = results[f"{name}/diagnostics"]

        def worst(key: str, rows: list[dict[str, Any]] = diagnostics) -> float:
            return max(r[key] for r in rows)

        report[name] = {
            "20s": summary(results[f"{name}/20s"], task),
            "60s": summary(results[f"{name}/60s"], task),
            "median_swing_clearance_over_Z_sw": min(
                r["median_swing_clearance_m"] for r in diagnostics
            )
            / z_sw,
            "share_any_leg_joint_at_torque_limit": worst("share_any_leg_joint_at_torque_limit"),
            "share_knee_at_torque_limit": worst("share_knee_at_torque_limit"),
            "max_share_of_a_leg_joint_over_continuous": worst(
                "max_share_of_a_leg_joint_over_continuous"
            ),
            "max_rms_torque_over_continuous": worst("max_rms_torque_over_continuous"),
            "share_any_self_contact": worst("share_any_self_contact"),
            "max_torso_tilt_rad": worst("max_torso_tilt_rad"),
            "falls_over_friction_0.5_to_1.2": sum(r["fell"] for r in results[f"{name}/friction"]),
            "falls_with_stall_torques": sum(r["fell"] for r in results[f"{name}/stall"]),
        }
    report["rewalk_sd_over_mean_F_by_noise"] = {
        level: spread(r["fitness"] for r in results[f"noise/{level}"])
        for level in ("none", "sim", "real")
    }
    report |= servo_and_load(results)
    for label in ("value", "range"):
        rows = results[f"perturbed/{label}"]
        report[f"fall_rate_perturbed_5pct_of_{label}"] = sum(r["fell"] for r in rows) / len(rows)
    tight, asked = results["overturn/circle"]
    report["overturn_circle_F_cmd_0.6m_over_F_cmd_1m"] = tight["fitness"] / asked["fitness"]
    curved, straight = results["overturn/line"]
    report["overturn_line_F_cmd_2m_over_F_straight"] = curved["fitness"] / straight["fitness"]
    return report


EVIDENCE_GROUPS = (
    "circle+1m/20s",
    "servo_range",
    "noise/real",
    "geometry/line",
    "line/diagnostics",
)


def evidence(params: dict[str, float], results: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """The figures of issue 20's evidence run (--evidence-only)."""
    report: dict[str, Any] = {"params": params}
    report["circle+1m"] = {"20s": summary(results["circle+1m/20s"], TASKS["circle+1m"])}
    report |= servo_and_load(results)
    return report


def servo_and_load(results: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """Falls at `real` noise and across the servo range, line geometry, per-joint loads."""
    report: dict[str, Any] = {}
    real = results["noise/real"]
    report["falls_at_real_noise"] = sum(r["fell"] for r in real)
    report["real_noise_F"] = [fmean(r["fitness"] for r in real), spread(r["fitness"] for r in real)]
    report["servo_range_circle"] = {
        corner: {"fell": r["fell"], "F": r["fitness"]}
        for corner, r in zip(SERVO_CORNERS, results["servo_range"], strict=True)
    }
    report["falls_across_servo_range"] = sum(r["fell"] for r in results["servo_range"])
    report["line_geometry"] = results["geometry/line"][0]
    line_diagnostics = results["line/diagnostics"]
    report["line_share_any_leg_joint_at_torque_limit"] = max(
        r["share_any_leg_joint_at_torque_limit"] for r in line_diagnostics
    )
    report["leg_joints_line"] = {
        joint: {
            key: max(r[f"{key}_by_joint"][i] for r in line_diagnostics)
            for key in (
                "share_at_torque_limit",
                "rms_torque_over_continuous",
                "peak_speed_over_no_load",
            )
        }
        for i, joint in enumerate(NAO.leg_joints)
    }
    return report


def run_groups(groups: dict[str, list[Job]], workers: int) -> dict[str, list[dict[str, Any]]]:
    flat = [(key, job) for key, jobs in groups.items() for job in jobs]
    run: Callable[[Iterable[Job]], Iterable[dict[str, Any]]]
    with ProcessPoolExecutor(workers) as pool:
        run = lambda jobs: pool.map(run_job, jobs, chunksize=4)  # noqa: E731
        outcomes = list(run(job for _, job in flat))
    results: dict[str, list[dict[str, Any]]] = {key: [] for key in groups}
    for (key, _), outcome in zip(flat, outcomes, strict=True):
        results[key].append(outcome)
    return results


def fresh_campaign(seed: int, fitness: str, noise: str, workers: int) -> dict[str, Any]:
    """A PG campaign with the paper's settings (examples/paper-pg.yaml), seed ``seed``, scored by
    ``fitness`` and walked at ``noise``: its root run's figures (bench/paper_campaigns.py),
    on-bound parameters included."""
    from paper_campaigns import EXAMPLES, check_fitness, load_spec, root_result, run_campaign

    task = yaml.safe_load((EXAMPLES / "paper-pg.yaml").read_text())["task"] | {"noise": noise}
    # re-walks are held out (they never steer the learning): left out here to save walks
    overrides = {"weights": {"fitness": fitness}, "rewalks": 0, "task": task}
    spec = load_spec("paper-pg.yaml", seed, overrides)
    result = root_result(spec, run_campaign(spec, workers))
    x0 = {p.name: p.initial for p in spec.complete_parameters() if p.initial is not None}
    result["x0_check_fitness"] = check_fitness(spec, x0)
    result["fitness_name"] = fitness
    result["noise"] = noise
    result["on_bound"] = spec.on_bound(result["final_values"])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--perturbations", type=int, default=50)
    parser.add_argument(
        "--sets",
        default="0X,search-reference",
        help="names in sim_worker/simulation/parameter_sets.py",
    )
    parser.add_argument(
        "--params",
        type=Path,
        action="append",
        default=[],
        help="also a JSON file of parameter values (e.g. a campaign's best_values), by its stem",
    )
    parser.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    parser.add_argument("--campaign-seed", type=int, help="run a fresh PG campaign first")
    parser.add_argument("--campaign-fitness", default="paper", choices=("paper", "robot-safe"))
    parser.add_argument(
        "--campaign-noise",
        default="sim",
        choices=get_args(NoiseLevel),
        help="the noise level the campaign learns (and its check walks are walked) at",
    )
    parser.add_argument(
        "--evidence-only",
        action="store_true",
        help="only the circle, servo range, real noise, line geometry and line diagnostics",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    report: dict[str, Any] = {"seeds": args.seeds, "perturbations": args.perturbations}
    sets = {name: dict(PARAMETER_SETS[name]) for name in args.sets.split(",") if name}
    sets |= {path.stem: resolve_parameters(json.loads(path.read_text())) for path in args.params}
    if args.campaign_seed is not None:
        report["campaign"] = fresh_campaign(
            args.campaign_seed, args.campaign_fitness, args.campaign_noise, args.workers
        )
        sets["learned"] = resolve_parameters(report["campaign"]["final_values"])
    for name, params in sets.items():
        groups = plan(params, args.seeds, args.perturbations)
        if args.evidence_only:
            groups = {k: v for k, v in groups.items() if k in EVIDENCE_GROUPS}
            report[name] = evidence(params, run_groups(groups, args.workers))
        else:
            report[name] = evaluate(params, run_groups(groups, args.workers))
    f_0x = report.get("0X", {}).get("circle+1m", {}).get("20s", {}).get("F")
    f_ref = report.get("search-reference", {}).get("circle+1m", {}).get("20s", {}).get("F")
    if f_0x and f_ref:
        report["circle_F_0X_over_reference"] = f_0x / f_ref
    print(json.dumps(report, indent=None if args.json else 2))


if __name__ == "__main__":
    main()
