"""The fitness cannot be gamed: d_re is the length walked along the intended path, over-turning
does not pay, the path error is reported over the whole walk; the noise levels; tight circles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from sim_worker.simulation.metrics import (
    CLEARANCE_FLOOR_M,
    COST_OF_NO_CLEARANCE,
    COST_PER_RMS_OVER_RATING,
    COST_PER_SHARE_AT_LIMIT,
    FitnessWeights,
    drive_cost,
    score,
)
from sim_worker.simulation.tasks import MIN_RADIUS_M, Task
from sim_worker.simulation.trial import run_trial

CIRCLE = Task(kind="circle", radius_m=1.0)
LINE = Task(kind="line")


def scored(task: Task, com_xy_m: np.ndarray) -> tuple[float, float, float]:
    metrics = score(
        task, com_xy_m=com_xy_m, turned_rad=0.0, fall_time_s=None, weights=FitnessWeights(),
        wall_time_s=0.0,
    )  # fmt: skip
    return metrics.d_re_m, metrics.e_m, metrics.mean_path_error_m


def test_d_re_is_the_length_walked_along_the_path_never_more() -> None:
    """A walk around a 0.6 m circle, scored on the 1 m one: the angle it sweeps about the 1 m
    circle's centre times 1 m (the old d_re) exceeds the length walked; d_re does not."""
    angle = np.linspace(0.0, 1.5 * math.pi, 400)
    tight = np.stack([0.6 * np.sin(angle), 0.6 * (1.0 - np.cos(angle))], axis=-1)
    walked_m = float(np.sum(np.hypot(*np.diff(tight, axis=0).T)))
    relative = tight - np.array([0.0, 1.0])
    swept = np.unwrap(np.arctan2(relative[:, 1], relative[:, 0]))
    assert swept[-1] - swept[0] > walked_m  # what a swept-angle d_re would have paid
    d_re, e, mean_error = scored(CIRCLE, tight)
    assert d_re <= walked_m
    assert e == pytest.approx(abs(float(np.hypot(*relative[-1])) - 1.0))
    assert mean_error > 0.1


def test_d_re_is_signed_and_the_mean_path_error_is_the_mean_distance() -> None:
    x = np.linspace(0.0, 2.0, 101)
    offset = np.stack([x, np.full_like(x, 0.1)], axis=-1)
    d_re, e, mean_error = scored(LINE, offset)
    assert d_re == pytest.approx(2.0) and e == pytest.approx(0.1)
    assert mean_error == pytest.approx(0.1)
    backwards, _, _ = scored(LINE, offset[::-1])
    assert backwards == pytest.approx(-2.0)
    quarter = np.linspace(0.0, math.pi / 2, 200)
    on_circle = np.stack([np.sin(quarter), 1.0 - np.cos(quarter)], axis=-1)
    d_re, e, mean_error = scored(CIRCLE, on_circle)
    assert d_re == pytest.approx(math.pi / 2, rel=1e-4) and e == pytest.approx(0.0, abs=1e-12)


def test_over_turning_does_not_pay_on_the_circle_or_on_the_line() -> None:
    """Of the commanded radii, the one whose walk turns as much as it advances along the circle
    scores best, and a command that makes the robot turn further than the path scores less (the
    open-loop 0X under-turns, so the 1 m command is not the one that walks the 1 m circle)."""
    walks = {
        r: run_trial({}, CIRCLE.model_copy(update={"command_radius_m": r}), seed=0).metrics
        for r in (1.0, 0.8, 0.6, 0.4)
    }
    assert not any(m.fell for m in walks.values())
    turn_ratio = {r: m.turned_rad / (m.d_re_m / CIRCLE.radius) for r, m in walks.items()}
    following = min(walks, key=lambda r: abs(turn_ratio[r] - 1.0))
    assert walks[following].fitness == max(m.fitness for m in walks.values())
    over = [r for r in walks if turn_ratio[r] > 1.1]
    assert over and all(walks[r].fitness < walks[following].fitness for r in over)
    straight = run_trial({}, LINE, seed=0).metrics
    curved = run_trial({}, Task(kind="line", command_radius_m=2.0), seed=0).metrics
    assert curved.fitness < straight.fitness
    assert curved.mean_path_error_m > straight.mean_path_error_m


def test_a_circle_tighter_than_the_gait_can_follow_is_refused() -> None:
    assert 0.2 < MIN_RADIUS_M < 0.5
    for field in ("radius_m", "command_radius_m"):
        with pytest.raises(ValidationError, match=f"{field}: .*at least {MIN_RADIUS_M} m"):
            Task(kind="circle", **{field: -0.9 * MIN_RADIUS_M})
    Task(kind="circle", radius_m=MIN_RADIUS_M)
    with pytest.raises(ValidationError, match="command_radius_m: not used by a turn task"):
        Task(kind="turn", command_radius_m=1.0)


def test_noise_levels_order_the_re_walk_spread() -> None:
    """none: every seed the same walk; sim (the paper's level): re-walks within 2 % of F; real: a
    wider spread than sim."""
    task = Task(kind="circle", radius_m=1.0, duration_s=12.0)

    def fitnesses(level: str) -> list[float]:
        noisy = task.model_copy(update={"noise": level})
        return [run_trial({}, noisy, seed=seed).metrics.fitness for seed in range(4)]

    none, sim, real = fitnesses("none"), fitnesses("sim"), fitnesses("real")
    assert len(set(none)) == 1
    assert len(set(sim)) == 4
    assert float(np.std(sim)) <= 0.02 * float(np.mean(sim))
    assert float(np.std(real)) > float(np.std(sim))


ROBOT_SAFE = FitnessWeights(fitness="robot-safe")


def test_robot_safe_fails_a_fall_and_charges_what_the_walk_costs_the_drives() -> None:
    """robot-safe: a fall scores 0 however far it got; a walk scores the paper's F less its cost,
    and a walk that leaves its drives alone (0X) keeps the paper's F."""
    falls = run_trial({"X_tot": 0.08}, LINE, seed=0, weights=ROBOT_SAFE).metrics
    assert falls.fell and falls.d_re_m > 0.1 and falls.fitness == 0.0
    assert run_trial({"X_tot": 0.08}, LINE, seed=0).metrics.fitness > 0.1  # the paper's credits it
    paper = run_trial({}, CIRCLE, seed=0).metrics
    safe = run_trial({}, CIRCLE, seed=0, weights=ROBOT_SAFE).metrics
    assert (paper.fitness_name, safe.fitness_name) == ("paper", "robot-safe")
    assert paper.drive_cost is None and safe.drive_cost == 0.0 and safe.fitness == paper.fitness
    long_step = {"X_tot": 0.08, "X_sw0": -0.0475}  # at its box edge: drives past their ratings
    hard = run_trial(long_step, CIRCLE, seed=0, weights=ROBOT_SAFE).metrics
    hard_paper = run_trial(long_step, CIRCLE, seed=0).metrics
    assert not hard.fell and hard.drive_cost is not None and hard.drive_cost > 1.0
    assert hard.fitness == pytest.approx(hard_paper.fitness - hard.drive_cost)


def test_the_drive_cost_is_the_stated_formula() -> None:
    assert drive_cost(0.0, [0.9, 1.0], 0.02) == 0.0
    assert drive_cost(0.1, [], 0.02) == pytest.approx(0.1 * COST_PER_SHARE_AT_LIMIT)
    assert drive_cost(0.0, [1.2, 0.5, 1.1], 0.02) == pytest.approx(0.3 * COST_PER_RMS_OVER_RATING)
    half = drive_cost(0.0, [], CLEARANCE_FLOOR_M / 2)
    assert half == pytest.approx(COST_OF_NO_CLEARANCE / 2)
    assert drive_cost(0.0, [], -0.01) == COST_OF_NO_CLEARANCE
