"""Walks outside a campaign, in a process pool (one per core): sets of parameters at given seeds,
for figures computed from walks (bench/gait_quality.py, the reproduction's report)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from statistics import fmean, pstdev

from sim_worker.simulation.metrics import DEFAULT_WEIGHTS, FitnessWeights, TrialMetrics
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial


@dataclass(frozen=True)
class Walk:
    """One walk: ``params`` on ``task`` at ``seed``, scored by ``weights``."""

    params: dict[str, float]
    task: Task
    seed: int
    weights: FitnessWeights = DEFAULT_WEIGHTS


def _walk(walk: Walk) -> TrialMetrics:
    return run_trial(walk.params, walk.task, seed=walk.seed, weights=walk.weights).metrics


def walk_all(walks: Sequence[Walk], workers: int) -> list[TrialMetrics]:
    """Every walk's metrics, in order; the same walks give the same metrics (but wall time)."""
    if not walks:
        return []
    with ProcessPoolExecutor(max(1, min(workers, len(walks)))) as pool:
        return list(pool.map(_walk, walks, chunksize=2))


def spread(values: Iterable[float]) -> float:
    """sd / |mean| (population sd); nan for no values or a zero mean."""
    data = list(values)
    return pstdev(data) / abs(fmean(data)) if data and fmean(data) else float("nan")
