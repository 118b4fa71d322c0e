"""Fig. 5 lines 14-15: the relevance R^i(j) and the threshold its test compares it with."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from backend.engine.gradient import component


def forget(total: float, value: float, forgetting: float) -> float:
    """One step of line 14's weighted sum: lambda * sum_(t < i) lambda^(i-1-t) v^t + v^i."""
    return forgetting * total + value


def null_gradients(
    signs: Sequence[int], fitness: Sequence[float], draws: int, rng: np.random.Generator
) -> list[float]:
    """grad_j (lines 8-13) under `draws` permutations of parameter j's signs among the policies.

    Were F independent of X_j, its signs would be exchangeable with the fitnesses (each sign is
    drawn on its own), so these are draws of grad_j under that null. A permutation keeps the group
    sizes, so a draw has an estimate exactly when grad_j has one.
    """
    shuffled: list[list[int]] = rng.permuted(np.tile(signs, (draws, 1)), axis=1).tolist()
    return [component(row, fitness).gradient for row in shuffled]


def null_threshold(sums: Sequence[float], weight: float, quantile: float) -> float:
    """The `quantile` of the null relevances |sum_b| / weight (linear interpolation)."""
    return float(np.quantile([abs(s) / weight for s in sums], quantile))
