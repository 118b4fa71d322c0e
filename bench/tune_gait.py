"""Bounded cross-entropy search for a robust default gait (the paper's 0X) around the defaults.

    python bench/tune_gait.py --iterations 12 --population 20 --budget-s 900

Each candidate walks a line, 1 m circles both ways (sole friction 0.9 and 0.7) and turns on the
spot both ways for 20 s; the score rewards distance and turning and punishes falls and the
circle end error. Prints the best parameter set as JSON (it becomes GAIT_PARAMETERS' defaults,
see docs/gait.md).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from sim_worker.gait import DEFAULT_PARAMETERS, GAIT_PARAMETERS
from sim_worker.tasks import Task
from sim_worker.trial import run_trial

CHECKS: tuple[tuple[Task, float | None], ...] = (
    (Task(kind="line"), None),
    (Task(kind="circle", radius_m=1.0), None),
    (Task(kind="circle", radius_m=1.0), 0.7),
    (Task(kind="circle", radius_m=-1.0), None),
    (Task(kind="turn", omega_rad_per_s=0.3), None),
    (Task(kind="turn", omega_rad_per_s=-0.3), 0.7),
)


def robustness_score(values: dict[str, float], seed: int) -> float:
    """Higher is better: metres walked, radians turned, minus falls and circle end errors."""
    total = 0.0
    for task, friction in CHECKS:
        metrics = run_trial(values, task, seed=seed, friction=friction).metrics
        if metrics.fell:
            total -= 10.0 - 5.0 * (metrics.sim_time_s / task.duration_s)
            continue
        if task.kind == "turn":
            turned_right_way_rad = metrics.turned_rad if task.omega > 0 else -metrics.turned_rad
            total += min(turned_right_way_rad, 5.0) / 2.5
        elif task.kind == "line":
            total += min(metrics.d_re_m, 4.0) - 2.0 * metrics.e_m
        else:
            total += min(metrics.d_re_m, 3.5) - 5.0 * max(metrics.e_m - 0.05, 0.0)
    return total


def rounded(names: list[str], values: np.ndarray) -> dict[str, float]:
    return {n: round(float(v), 4) for n, v in zip(names, values, strict=True)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--iterations", type=int, default=12)
    parser.add_argument("--population", type=int, default=20)
    parser.add_argument("--elites", type=int, default=5)
    parser.add_argument("--budget-s", type=float, default=900.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--spread", type=float, default=0.06, help="initial std, fraction of box")
    args = parser.parse_args()
    lower = np.array([p.lower for p in GAIT_PARAMETERS])
    upper = np.array([p.upper for p in GAIT_PARAMETERS])
    names = [p.name for p in GAIT_PARAMETERS]
    mean = np.array([DEFAULT_PARAMETERS[n] for n in names])
    std = args.spread * (upper - lower)
    rng = np.random.default_rng(args.seed)
    best = (robustness_score(dict(zip(names, mean, strict=True)), 0), mean.copy())
    print(json.dumps({"iteration": 0, "best": best[0]}), flush=True)
    started = time.monotonic()
    for iteration in range(1, args.iterations + 1):
        samples = np.clip(
            mean + std * rng.standard_normal((args.population, len(names))), lower, upper
        )
        scores = []
        for sample in samples:
            scores.append(robustness_score(dict(zip(names, sample, strict=True)), iteration))
            if time.monotonic() - started > args.budget_s:
                break
        order = np.argsort(scores)[::-1][: args.elites]
        elites = samples[order]
        if scores[order[0]] > best[0]:
            best = (scores[order[0]], samples[order[0]].copy())
        mean = elites.mean(axis=0)
        std = np.maximum(elites.std(axis=0), 0.01 * (upper - lower))
        report = {"iteration": iteration, "top": float(scores[order[0]]), "best": best[0]}
        print(json.dumps(report | {"values": rounded(names, best[1])}), flush=True)
        if time.monotonic() - started > args.budget_s:
            break
    print(json.dumps(rounded(names, best[1])))


if __name__ == "__main__":
    main()
