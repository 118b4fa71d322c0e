"""The emulated operator of a robot twin (backend/reproduction/emulated_operator.py): its stated
rules on hand-made recordings, and its entries, corrections and invalid runs through the operator
API of a live lab, found unchanged in the audit trail and the engine's history."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from statistics import fmean

import numpy as np
import pytest

from backend.client import Client
from backend.core.config import Settings
from backend.db.enums import Role
from backend.reproduction import emulated_operator as op
from backend.reproduction.section62 import Arm, audit, served
from backend.schemas.spec import RealScoring
from realrobot.support import real_spec
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.tasks import Task

LINE = Task(kind="line", duration_s=4.0)
RATE_HZ = 50.0
STRIDELAB = str(Path(sys.executable).with_name("stridelab"))


@dataclass(frozen=True)
class At:
    run_key: int
    iteration: int
    policy_index: int
    proposal: int


def recording(x_m: np.ndarray, roll_rad: np.ndarray, fall_time_s: float | None = None) -> Recording:
    """A torso moving along x with the given roll (no pitch, no yaw)."""
    n = len(x_m)
    qpos = np.zeros((n, 7))
    qpos[:, 0] = x_m
    qpos[:, 2] = 0.31
    qpos[:, 3] = np.cos(roll_rad / 2)
    qpos[:, 4] = np.sin(roll_rad / 2)
    return Recording(
        rate_hz=RATE_HZ,
        qpos=qpos,
        joint_names=(),
        com_xy_m=np.zeros((n, 2)),
        intended_path_xy_m=np.zeros((2, 2)),
        fall_time_s=fall_time_s,
    )


def test_distance_is_the_displacement_along_the_line_up_to_the_fall() -> None:
    x = np.linspace(0.0, 1.0, 201)
    seen = op.observe(recording(x, np.zeros(201)), LINE)
    assert seen.distance_m == pytest.approx(1.0) and seen.sway_deg == 0.0
    assert (seen.stumbles, seen.near_falls, seen.fell) == (0, 0, False)
    fallen = op.observe(recording(x, np.zeros(201), fall_time_s=2.0), LINE)
    assert fallen.fell and fallen.distance_m == pytest.approx(0.5)


def test_stability_takes_off_sway_stumbles_and_near_falls_as_stated() -> None:
    scale = RealScoring()
    t = np.arange(201) / RATE_HZ
    # a sway of 2 deg RMS: a sine of amplitude 2 * sqrt(2) deg at 1 Hz
    roll = np.radians(2 * math.sqrt(2)) * np.sin(2 * math.pi * t)
    seen = op.observe(recording(np.zeros(201), roll), LINE)
    assert seen.sway_deg == pytest.approx(2.0, rel=0.02)
    assert op.stability_rule(seen, scale) == pytest.approx(10 - 2.0, abs=0.05)
    # one lurch to 25 deg and back within 0.1 s: a stumble and a near-fall
    lurch = np.zeros(201)
    lurch[100:105] = np.radians(25.0)
    jolted = op.observe(recording(np.zeros(201), lurch), LINE)
    assert (jolted.stumbles, jolted.near_falls) == (2, 1)  # the lurch up and the lurch back
    assert op.stability_rule(jolted, scale) == pytest.approx(
        10 - 10 * (op.SWAY_SHARE_PER_DEG * jolted.sway_deg + 2 * 0.10 + 0.20)
    )
    fell = op.Observation(1.0, 0.0, 0, 0, fell=True)
    entry = op.judge(fell, scale, np.random.default_rng(1))
    assert entry.fell and entry.stability == scale.stability_min


def test_the_entry_is_on_the_tape_and_the_scale() -> None:
    scale = RealScoring(stability_step=0.5)
    seen = op.Observation(1.234567, 2.5, 0, 0, fell=False)
    for k in range(50):
        entry = op.judge(seen, scale, np.random.default_rng(k))
        assert entry.distance_m == round(entry.distance_m, 2)
        assert abs(entry.distance_m - 1.2346) < 6 * op.TAPE_SD_M
        assert (entry.stability * 2) == round(entry.stability * 2)
        assert scale.stability_min <= entry.stability <= scale.stability_max
    assert op.on_scale(7.3, scale) == 7.5 and op.on_scale(11, scale) == 10
    assert op.on_scale(7.3, RealScoring()) == 7.5  # no step: the rater's 0.5 grid
    assert op.tape(-0.4, np.random.default_rng(0), scale) == 0.0


def test_a_mistyped_entry_differs_in_one_field() -> None:
    scale = RealScoring()
    right = op.Entry(1.48, 7.0, False)
    seen = {op.mistype(right, scale, np.random.default_rng(k)) for k in range(40)}
    assert op.Entry(1.84, 7.0, False) in seen
    assert {e.stability for e in seen if e.distance_m == 1.48} == {6.0, 8.0}
    assert right not in seen
    same_digits = op.mistype(op.Entry(1.11, 10.0, False), scale, np.random.default_rng(3))
    assert same_digits != op.Entry(1.11, 10.0, False)


def test_the_draws_of_a_trial_depend_on_seed_robot_and_place_only() -> None:
    def trial(proposal: int = 0) -> At:
        return At(run_key=0, iteration=1, policy_index=0, proposal=proposal)

    a = op.plan(5, "Nao-34", trial())
    assert a == op.plan(5, "Nao-34", trial())
    assert a.walk_seed != op.plan(5, "Nao-40", trial()).walk_seed
    assert a.walk_seed != op.plan(6, "Nao-34", trial()).walk_seed
    assert a.walk_seed != op.plan(5, "Nao-34", trial(proposal=1)).walk_seed


# -- through a live lab ----------------------------------------------------------------------------


@pytest.fixture
def lab_url(settings: Settings) -> Iterator[str]:
    with served(settings) as url:
        yield url


def test_emulated_entries_appear_unchanged_in_the_audit_trail_and_the_engine(
    lab_url: str, make_token: Callable[[Role], str]
) -> None:
    """PG on two parameters of a twin (p = 4, 3 iterations of 2 s walks), the operator's
    mistakes made frequent: every entry it sent is in the trail, in order, with its values; each
    learned trial's fitness is its one applied entry; each iteration's mean F theirs."""
    with Client(lab_url, make_token(Role.scientist)) as scientist:
        robot = scientist.create_robot({"name": "Nao-34", "twin": {"seed": 34, "asymmetric": True}})
        assert robot["twin"] is True
        spec = real_spec(
            "Nao-34",
            parameters=[{"name": "X_tot"}, {"name": "Z_sw"}],
            n_iter=3,
            task={"kind": "line", "duration_s": 2.0},
        )
        campaign = scientist.create_campaign(spec.model_dump(mode="json"), start=True)
        rates = op.Rates(mistype=0.4, invalid=0.15)
        with Client(lab_url, make_token(Role.operator)) as operator_client:
            emulator = op.Emulator(operator_client, "Nao-34", seed=11, rates=rates)
            while emulator.step():
                pass
        assert scientist.campaign_out(campaign["id"]).status == "finished"
        sent = emulator.sent
        actions = [s.action for s in sent]
        assert "correct" in actions and "invalidate" in actions, actions

        trials = scientist.trials_out(campaign["id"])
        by_trial: dict[int, list[op.Sent]] = {}
        for s in sent:
            by_trial.setdefault(s.trial_id, []).append(s)
        trail_count = 0
        applied: dict[int, list[float]] = {}
        for t in trials:
            trail = scientist.trial_scores(t.id)
            trail_count += len(trail)
            mine = by_trial.get(t.id, [])
            assert [(r.invalid, r.distance_m, r.stability, r.fell, r.note) for r in trail] == [
                (
                    s.action == "invalidate",
                    s.distance_m,
                    s.stability,
                    s.fell,
                    s.note,
                )
                for s in mine
            ]
            if not t.counted:
                continue
            learned = [r for r in trail if r.applied]
            assert len(learned) == 1, trail
            last_told = [s for s in mine if s.effect in ("scored", "corrected")][-1]
            assert (learned[0].distance_m, learned[0].stability) == (
                last_told.distance_m,
                last_told.stability,
            )
            assert t.fitness == learned[0].fitness
            assert t.metrics is not None
            assert t.metrics.model_dump()["distance_m"] == learned[0].distance_m
            applied.setdefault(t.iteration, []).append(learned[0].fitness or 0.0)
        assert trail_count == len(sent)  # none lost, none counted twice
        for it in scientist.iterations_out(campaign["id"]):
            assert it.mean_fitness == pytest.approx(fmean(applied[it.iteration]), abs=1e-12)

        arm = Arm("Nao-34", [], True, campaign["id"], campaign["name"], ["X_tot", "Z_sw"])
        found = audit(scientist, "Nao-34", sent, [arm])
        assert (found.lost, found.extra, found.matched) == (0, 0, len(sent))
        assert found.applied_per_trial_ok and found.engine_mean_ok


def test_the_command_emulates_the_operator_until_stopped(
    lab_url: str, make_token: Callable[[Role], str]
) -> None:
    """`stridelab operator emulate --robot NAME` scores the robot's queue until SIGTERM; an
    unknown robot is refused in words."""
    with Client(lab_url, make_token(Role.scientist)) as scientist:
        scientist.create_robot({"name": "Nao-40", "twin": {"seed": 40, "asymmetric": False}})
        spec = real_spec("Nao-40", n_iter=1, task={"kind": "line", "duration_s": 2.0})
        campaign = scientist.create_campaign(spec.model_dump(mode="json"), start=True)
        env = {**os.environ, "STRIDELAB_TOKEN": make_token(Role.operator)}
        command = [STRIDELAB, "operator", "emulate", "--server", lab_url, "--seed", "5"]
        unknown = subprocess.run(
            [*command, "--robot", "Nobody"], env=env, capture_output=True, text=True, timeout=120
        )
        assert unknown.returncode == 2 and "no robot 'Nobody'" in unknown.stderr
        process = subprocess.Popen(
            [*command, "--robot", "Nao-40"],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        try:
            while scientist.campaign_out(campaign["id"]).status != "finished":
                assert process.poll() is None, process.communicate()[0]
                time.sleep(0.2)
        finally:
            process.send_signal(signal.SIGTERM)
            output, _ = process.communicate(timeout=60)
        assert process.returncode == 0, output
        assert "emulating the operator of Nao-40 (a twin: its results are simulated)" in output
        said = re.search(r"stopped after (\d+) entries", output)
        assert said is not None, output
        trails = [scientist.trial_scores(t.id) for t in scientist.trials_out(campaign["id"])]
        assert sum(len(trail) for trail in trails) == int(said.group(1))
        assert all(trail[0].note == op.ENTRY_NOTE for trail in trails if not trail[0].invalid)
