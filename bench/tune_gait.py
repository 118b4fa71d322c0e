"""Bounded cross-entropy search on the fitness itself, from 0X: the search reference set.

    python bench/tune_gait.py --iterations 16 --population 16 --budget-s 1500

Not how 0X is made (0X is hand-tuned, docs/gait.md): this finds the named reference set
(sim_worker/simulation/parameter_sets.py) that shows how far the fitness can be raised on this
robot. Each candidate walks 20 s tasks: a line, 1 m circles both ways and turns on the spot both
ways as it is (sole friction 0.9); a line and a circle with every parameter scaled by a random
factor in [0.95, 1.05] at a random sole friction in [0.5, 1.2]; and a line and a circle with each
--focus parameter alone moved by -5 % and +5 % (the same draws for every candidate of an iteration).
The score is the sum of the fitnesses, less 3 for each fall and 20 times the share of each as-is
walk with the legs touching each other. Prints the best parameter set so far after
each iteration, as JSON.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from sim_worker.simulation.diagnostics import walk_diagnostics
from sim_worker.simulation.gait import GAIT_PARAMETERS, resolve_parameters
from sim_worker.simulation.metrics import TrialMetrics
from sim_worker.simulation.parameter_sets import PARAMETER_SETS
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial, setup_trial

TASKS = (
    Task(kind="line"),
    Task(kind="circle", radius_m=1.0),
    Task(kind="circle", radius_m=-1.0),
    Task(kind="turn", omega_rad_per_s=0.3),
    Task(kind="turn", omega_rad_per_s=-0.3),
)
NAMES = [p.name for p in GAIT_PARAMETERS]
LOWER = np.array([p.lower for p in GAIT_PARAMETERS])
UPPER = np.array([p.upper for p in GAIT_PARAMETERS])


FALL_PENALTY = 3.0
SELF_CONTACT_PENALTY = 20.0  # per unit share of the walk with the legs touching (as-is tasks)


def task_score(metrics: TrialMetrics) -> float:
    """The trial's fitness, less FALL_PENALTY if it fell."""
    return metrics.fitness - (FALL_PENALTY if metrics.fell else 0.0)


def robustness_score(
    values: np.ndarray, rows: list[tuple[np.ndarray, float, tuple[Task, ...]]]
) -> float:
    """Sum of task scores over rows of (parameter factors, sole friction, tasks), less
    SELF_CONTACT_PENALTY times each as-is task's share of time with self-contact."""
    total = 0.0
    for row, (factors, friction, tasks) in enumerate(rows):
        scaled = np.clip(values * factors, LOWER, UPPER)
        params = dict(zip(NAMES, scaled.tolist(), strict=True))
        for task in tasks:
            metrics = run_trial(params, task, seed=1, friction=friction).metrics
            total += task_score(metrics)
            if row == 0:  # the set as it is: its legs must not touch
                resolved = resolve_parameters(params)
                setup = setup_trial(resolved, task, seed=1, friction=friction)
                found = walk_diagnostics(setup, resolved, task.omega >= 0.0)
                total -= SELF_CONTACT_PENALTY * found.share_any_self_contact
    return total


def check_rows(
    rng: np.random.Generator, focus: list[str]
) -> list[tuple[np.ndarray, float, tuple[Task, ...]]]:
    """This iteration's checks: the plain set on every task; then, on a line and a circle, the set
    with all parameters scaled by random factors in [0.95, 1.05] at a random friction in [0.7, 1],
    and with each ``focus`` parameter alone moved by -5 % and +5 %."""
    walks = TASKS[:2]
    rows = [
        (np.ones(len(NAMES)), 0.9, TASKS),
        (rng.uniform(0.95, 1.05, len(NAMES)), float(rng.uniform(0.5, 1.2)), walks),
    ]
    for name in focus:
        for factor in (0.95, 1.05):
            factors = np.ones(len(NAMES))
            factors[NAMES.index(name)] = factor
            rows.append((factors, 0.9, walks))
    return rows


def rounded(values: np.ndarray) -> dict[str, float]:
    return {n: round(float(v), 4) for n, v in zip(NAMES, values, strict=True)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--iterations", type=int, default=16)
    parser.add_argument("--population", type=int, default=16)
    parser.add_argument("--elites", type=int, default=4)
    parser.add_argument("--budget-s", type=float, default=1500.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--start", default="0X", help="a set of sim_worker/simulation/parameter_sets.py"
    )
    parser.add_argument("--spread", type=float, default=0.04, help="initial std, fraction of box")
    parser.add_argument(
        "--focus", type=lambda text: text.split(","), default=[], help="e.g. Z_st,Y_ft"
    )
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    mean = np.array([PARAMETER_SETS[args.start][n] for n in NAMES])
    std = args.spread * (UPPER - LOWER)
    best_score, best_values = -np.inf, mean.copy()
    started = time.monotonic()
    for iteration in range(1, args.iterations + 1):
        rows = check_rows(rng, args.focus)
        samples = np.clip(
            mean + std * rng.standard_normal((args.population, len(NAMES))), LOWER, UPPER
        )
        samples[0] = best_values  # the incumbent is re-scored under this iteration's draws
        scores = np.array([robustness_score(sample, rows) for sample in samples])
        order = np.argsort(scores)[::-1][: args.elites]
        best_score, best_values = float(scores[order[0]]), samples[order[0]].copy()
        mean = samples[order].mean(axis=0)
        std = np.maximum(samples[order].std(axis=0), 0.01 * (UPPER - LOWER))
        report = {"iteration": iteration, "best": best_score, "incumbent": float(scores[0])}
        print(json.dumps(report | {"values": rounded(best_values)}), flush=True)
        if time.monotonic() - started > args.budget_s:
            break
    print(json.dumps(rounded(best_values)))


if __name__ == "__main__":
    main()
