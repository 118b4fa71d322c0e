"""The rule that fixes T_r and PR_start before any reproduction runs: the relevance noise floor.

    python bench/relevance_floor.py --json

PR_start: two memory lengths of the relevance's forgetting factor, ceil(2 / (1 - lambda)): by then
the first iterations weigh at most lambda^PR_start (0.11 at lambda = 0.8) of the average.
T_r: a parameter known to be flat sets the floor. The paper's PG set-up (examples/paper-pg.yaml:
k = 8, Lambda = 2, eps 5 % of each box, eta 0.05) learns with a ninth, null parameter that the walk
ignores (box [0, 1], X^0 0.5), on --seeds seeds of their own (1, 2, ...; the reproduction uses 2009
onwards); T_r is the largest relevance the null parameter shows at any iteration i >= PR_start.
A parameter whose relevance stays below it cannot be told from one that does nothing. The figures
go into the examples by hand, with this command and its output in docs/learning.md.
T_r is the threshold of the `fixed` relevance rule only; the lab's default rule, `null-quantile`,
builds its threshold from each iteration's own policies (docs/engine.md).
"""

from __future__ import annotations

import argparse
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import yaml

from backend.engine import Engine, EngineSpec, ParameterSpec
from backend.schemas.spec import CampaignSpec
from sim_worker.simulation.gait import DEFAULT_PARAMETERS
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper-pg.yaml"
NULL = "null_parameter"


def walk(job: tuple[dict[str, float], dict[str, Any], dict[str, float], int]) -> float:
    values, task, weights, seed = job
    gait = {k: v for k, v in values.items() if k != NULL}
    return run_trial(
        gait, Task.model_validate(task), seed=seed, weights=FitnessWeights(**weights)
    ).metrics.fitness


def null_relevance(spec: CampaignSpec, seed: int, pool: ProcessPoolExecutor) -> list[float | None]:
    """R^i(null) for i = 1..N_iter of one PG session with the null parameter added."""
    base = spec.engine_spec()
    engine_spec = EngineSpec(
        algorithm="pg",
        parameters=(*base.parameters, ParameterSpec(NULL, 0.0, 1.0, 0.5, 0.05)),
        eta=base.eta,
        Lambda=base.Lambda,
        n_iter=base.n_iter,
        forgetting=base.forgetting,
        eta_mode=base.eta_mode,
    )
    engine = Engine.create(engine_spec, seed)
    task, weights = spec.task.model_dump(), spec.weights.model_dump()
    relevance: list[float | None] = []
    while not engine.finished:
        asked = engine.ask()
        jobs = [
            (
                {**DEFAULT_PARAMETERS, **p.values},
                task,
                weights,
                seed * 100_000 + 1000 * p.iteration + p.index,
            )
            for p in asked
        ]
        for policy, fitness in zip(asked, pool.map(walk, jobs), strict=True):
            engine.tell(policy.run_id, policy.iteration, policy.index, fitness)
        relevance += [report.relevance[NULL] for report in engine.step()]
    return relevance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    spec = CampaignSpec.model_validate(yaml.safe_load(EXAMPLE.read_text()))
    pr_start = math.ceil(round(2.0 / (1.0 - spec.forgetting), 9))  # 10 at lambda = 0.8
    with ProcessPoolExecutor(args.workers) as pool:
        curves = {seed: null_relevance(spec, seed, pool) for seed in range(1, args.seeds + 1)}
    floor = max(r for curve in curves.values() for r in curve[pr_start - 1 :] if r is not None)
    result = {
        "forgetting": spec.forgetting,
        "PR_start": pr_start,
        "T_r": float(f"{floor:.3g}"),
        "null_relevance_by_seed": {
            s: [None if r is None else round(r, 5) for r in c] for s, c in curves.items()
        },
    }
    print(json.dumps(result, indent=None if args.json else 2))


if __name__ == "__main__":
    main()
