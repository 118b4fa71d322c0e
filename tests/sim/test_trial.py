"""Simulated trials in real MuJoCo: the default gait walks robustly; falls; determinism; CLI."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mujoco import rollout
from typer.testing import CliRunner

from backend.cli import app
from sim_worker.simulation.gait import (
    DEFAULT_PARAMETERS,
    GAIT_PARAMETERS,
    ParameterError,
    resolve_parameters,
)
from sim_worker.simulation.metrics import FitnessWeights, TrialMetrics, score
from sim_worker.simulation.model import load_model
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import (
    commanded_recording,
    control_sequence,
    fallen,
    initial_state,
    run_trial,
)

CIRCLE = Task(kind="circle", radius_m=1.0)
LINE = Task(kind="line")
TURN = Task(kind="turn", omega_rad_per_s=0.3)


def assert_walks(task: Task, metrics: TrialMetrics) -> None:
    """A 20 s task walked: no fall, 2 m along the path (the circle followed to within half its
    radius: 0X is hand-tuned and improvable, docs/gait.md), or a quarter turn on the spot."""
    assert not metrics.fell, f"fell at {metrics.fall_time_s} s"
    if task.kind == "circle":
        assert metrics.d_re_m >= 2.0 and metrics.e_m <= 0.5 * abs(task.radius), metrics
    elif task.kind == "line":
        assert metrics.d_re_m >= 2.0, metrics
    else:
        assert math.copysign(1.0, task.omega) * metrics.turned_rad >= math.pi / 2, metrics


@pytest.mark.parametrize(
    "task",
    [
        CIRCLE,
        Task(kind="circle", radius_m=-1.0),
        LINE,
        TURN,
        Task(kind="turn", omega_rad_per_s=-0.3),
    ],
)
def test_default_gait_walks_each_task(task: Task) -> None:
    assert_walks(task, run_trial({}, task, seed=0).metrics)


def perturbed(name: str, factor: float) -> dict[str, float]:
    box = next(p for p in GAIT_PARAMETERS if p.name == name)
    return {name: float(np.clip(DEFAULT_PARAMETERS[name] * factor, box.lower, box.upper))}


@pytest.mark.parametrize("factor", [0.95, 1.05])
@pytest.mark.parametrize("name", [p.name for p in GAIT_PARAMETERS])
def test_default_gait_survives_each_parameter_moved_5_percent(name: str, factor: float) -> None:
    for task in (CIRCLE, LINE, TURN):
        assert_walks(task, run_trial(perturbed(name, factor), task, seed=1).metrics)


@pytest.mark.parametrize("friction", [0.7, 0.8, 1.0])
def test_default_gait_walks_on_soles_of_friction_0_7_to_1(friction: float) -> None:
    for task in (CIRCLE, LINE, TURN):
        assert_walks(task, run_trial({}, task, seed=2, friction=friction).metrics)


@pytest.mark.parametrize("task", [LINE, TURN])
def test_simulated_joints_stay_under_their_no_load_speeds(task: Task) -> None:
    """The torque-speed line bounds the speed: no joint moves faster than its motor's no-load
    speed through its gears."""
    model = load_model()
    params = resolve_parameters({})
    ctrl = control_sequence(model, params, task.gait_command(params["X_tot"]), 5000)
    states, _ = rollout.rollout(
        model, mujoco.MjData(model), initial_state(model, ctrl[0], 0.0), ctrl[None]
    )
    qvel = states[0, :, 1 + model.nq : 1 + model.nq + model.nv]
    for name, drive in NAO.drives.items():
        speed = np.abs(qvel[:, model.joint(name).dofadr[0]]).max()
        assert speed < drive.no_load_speed_rad_per_s, name


# A full parameter set (independent of the defaults) and two bad variants of it found by a scan.
BASE_SET = {
    "ss_ratio": 0.60, "X_tot": 0.040, "X_sw0": -0.0275, "X_ds": 0.005, "Z_st": 0.185,
    "Z_sw": 0.020, "Y_ft": 0.110, "Y_ss": 0.030, "Y_ds": 0.020, "K_R": 0.050, "K_S": 0.15,
}  # fmt: skip
FALLS_EARLY = BASE_SET | {"X_tot": 0.08}  # overstrides: falls after about 3.2 s
FALLS_LATE = BASE_SET | {"Y_ds": 0.04}  # sways too far: falls after about 6.9 s


def test_falls_are_detected_and_a_late_fall_scores_better_than_an_early_one() -> None:
    early = run_trial(FALLS_EARLY, LINE, seed=0)
    late = run_trial(FALLS_LATE, LINE, seed=0)
    for outcome in (early, late):
        metrics, recording = outcome.metrics, outcome.recording
        assert metrics.fell and metrics.fall_time_s is not None
        assert recording.fall_time_s == metrics.fall_time_s == metrics.sim_time_s
        fall_frame = round(metrics.fall_time_s * recording.rate_hz)
        assert fallen(recording.qpos[fall_frame : fall_frame + 1])[0]
        assert not fallen(recording.qpos[:fall_frame]).any()
        # the physics ran on for a second after the fall, and the robot lies on the floor
        assert recording.duration_s == pytest.approx(metrics.fall_time_s + 1.0, abs=0.03)
        assert recording.qpos[-1, 2] < 0.15
    early_s, late_s = early.metrics.fall_time_s, late.metrics.fall_time_s
    assert early_s is not None and late_s is not None and early_s < late_s
    assert late.metrics.fitness > early.metrics.fitness


def test_scoring_the_same_walk_with_a_later_fall_gives_a_higher_fitness() -> None:
    walk = run_trial({}, LINE, seed=0)
    fitness = [
        score(
            LINE,
            com_xy_m=walk.recording.com_xy_m[: round(t * 50) + 1],
            turned_rad=0.0,
            fall_time_s=t,
            weights=FitnessWeights(),
            wall_time_s=0.0,
        ).fitness
        for t in (2.0, 6.0, 10.0, 14.0, 18.0)
    ]
    assert fitness == sorted(fitness) and fitness[0] < fitness[-1]
    assert fitness[-1] < walk.metrics.fitness  # and not falling beats all of them


def test_same_seed_and_parameters_give_bit_identical_metrics() -> None:
    task = Task(kind="circle", radius_m=1.0, duration_s=6.0)
    first = run_trial({"Z_sw": 0.025}, task, seed=7)
    again = run_trial({"Z_sw": 0.025}, task, seed=7)
    other_seed = run_trial({"Z_sw": 0.025}, task, seed=8)
    strip = {"wall_time_s"}
    assert first.metrics.model_dump(exclude=strip) == again.metrics.model_dump(exclude=strip)
    assert np.array_equal(first.recording.qpos, again.recording.qpos)
    assert first.metrics.d_re_m != other_seed.metrics.d_re_m  # the seed does vary the walk


def test_a_parameter_outside_its_box_is_refused_before_simulating() -> None:
    with pytest.raises(ParameterError, match="X_tot") as caught:
        run_trial({"X_tot": 0.5}, LINE, seed=0)
    assert caught.value.parameter == "X_tot"


def test_recording_holds_the_walk_at_50_hz_and_survives_serialisation() -> None:
    outcome = run_trial({}, Task(kind="line", duration_s=4.0), seed=0)
    recording = outcome.recording
    assert recording.rate_hz == 50.0 and recording.n_frames == 201
    assert recording.qpos.shape[1] == 7 + len(recording.joint_names) == 29
    # the base moved forward along x, and the centre of mass path ends where the metrics say
    assert recording.qpos[-1, 0] - recording.qpos[0, 0] > 0.2
    walked_x_m = recording.com_xy_m[-1, 0] - recording.com_xy_m[0, 0]
    assert walked_x_m == pytest.approx(outcome.metrics.d_re_m)
    data = recording.to_bytes()
    assert len(data) < 200_000
    restored = Recording.from_bytes(data)
    np.testing.assert_allclose(restored.qpos, recording.qpos, atol=1e-5)


def test_recordings_stored_in_format_1_still_decode() -> None:
    recording = run_trial({}, Task(kind="line", duration_s=1.0), seed=0).recording
    header = {"format_version": 1, "rate_hz": recording.rate_hz, "kind": "simulated"}
    header |= {"joint_names": list(recording.joint_names), "fall_time_s": None}
    header |= {"model_name": recording.model_name, "meta": {"seed": 0}}
    quanta = np.rint(recording.qpos / 1e-5).astype(np.int64)
    buffer = io.BytesIO()  # the .npz layout that format 1 wrote (deflated, int32 deltas)
    np.savez_compressed(
        buffer,
        header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
        qpos_deltas=np.diff(quanta, axis=0, prepend=0).astype(np.int32),
        com_xy_mm=np.rint(recording.com_xy_m * 1e3).astype(np.int32),
        intended_path_xy_mm=np.rint(recording.intended_path_xy_m * 1e3).astype(np.int32),
    )
    restored = Recording.from_bytes(buffer.getvalue())
    np.testing.assert_allclose(restored.qpos, recording.qpos, atol=1e-5)
    np.testing.assert_allclose(restored.com_xy_m, recording.com_xy_m, atol=1e-3)
    assert restored.joint_names == recording.joint_names and restored.meta == {"seed": 0}
    assert Recording.from_bytes(restored.to_bytes()).n_frames == recording.n_frames
    with pytest.raises(ValueError, match="unsupported recording format 7"):
        Recording.from_bytes(
            recording.to_bytes().replace(b'"format_version": 2', b'"format_version": 7')
        )


def test_commanded_recording_replays_the_targets_along_the_intended_path() -> None:
    task = Task(kind="circle", radius_m=-1.0, duration_s=5.0)
    recording = commanded_recording({}, task)
    assert recording.kind == "commanded" and recording.fall_time_s is None
    assert recording.n_frames == 251
    np.testing.assert_allclose(recording.com_xy_m[-1], task.intended_pose(np.array([5.0]))[0, :2])
    knee = recording.joint_names.index("LKneePitch") + 7
    assert np.ptp(recording.qpos[50:, knee]) > 0.05  # the legs step


def test_cli_trial_prints_the_metrics_as_json() -> None:
    result = CliRunner().invoke(
        app,
        ["trial", "--task", "line", "--speed", "0.12", "--duration", "3", "--seed", "4", "--json"],
    )
    assert result.exit_code == 0, result.output
    printed = json.loads(result.stdout)
    expected = run_trial({}, Task(kind="line", speed_m_per_s=0.12, duration_s=3.0), seed=4).metrics
    assert printed["fell"] is False and printed["fall_time_s"] is None
    for key in ("d_re_m", "e_m", "L", "P", "fitness", "turned_rad", "sim_time_s"):
        assert printed[key] == getattr(expected, key)
    assert printed["wall_time_s"] > 0


def test_cli_refuses_a_parameter_outside_its_box(tmp_path: Path) -> None:
    params = tmp_path / "params.json"
    params.write_text(json.dumps({"Y_ft": 0.5}))
    result = CliRunner().invoke(app, ["trial", "--params", str(params), "--json"])
    assert result.exit_code != 0
    assert "Y_ft" in result.output and "box" in result.output


def test_fitness_weights_combine_length_and_precision() -> None:
    task = Task(kind="line", duration_s=3.0)
    plain = run_trial({}, task, seed=0).metrics
    weighted = run_trial(
        {}, task, seed=0, weights=FitnessWeights(lambda_L=0.5, lambda_P=2.0)
    ).metrics
    assert weighted.fitness == pytest.approx(0.5 * plain.L + 2.0 * plain.P)
    assert pytest.approx(plain.d_re_m / task.speed) == plain.L
