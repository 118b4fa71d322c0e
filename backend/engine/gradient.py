"""Fig. 5 lines 8-13 and 19: group averages, the gradient estimate and its normalisation."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


@dataclass(frozen=True)
class Component:
    """Averages of G_(-eps,j), G_(0,j), G_(+eps,j) (None for an empty group) and grad_j.

    `estimated` is False when G_(-eps,j) or G_(+eps,j) is empty: there is no estimate of grad_j.
    """

    f_minus: float | None
    f_zero: float | None
    f_plus: float | None
    gradient: float
    estimated: bool = True


def component(signs: Sequence[int], fitness: Sequence[float]) -> Component:
    """Lines 8-13 for one parameter: `signs[m]` is policy m's perturbation sign along j.

    With G_(-eps,j) or G_(+eps,j) empty there is no estimate: grad_j = 0 (no step along j).
    With G_(0,j) empty the test of line 9 fails and grad_j = F_+ - F_-.
    """
    f_minus, f_zero, f_plus = (
        _mean([f for s, f in zip(signs, fitness, strict=True) if s == sign]) for sign in (-1, 0, 1)
    )
    if f_minus is None or f_plus is None:
        return Component(f_minus, f_zero, f_plus, 0.0, estimated=False)
    if f_zero is not None and f_zero > f_minus and f_zero > f_plus:  # line 9
        return Component(f_minus, f_zero, f_plus, 0.0)  # line 10
    return Component(f_minus, f_zero, f_plus, f_plus - f_minus)  # line 12


def normalised(gradient: Sequence[float]) -> list[float]:
    """Line 19 without eta: g / |g|; a zero vector stays zero (no step)."""
    norm = math.sqrt(sum(g * g for g in gradient))
    return [g / norm if norm > 0 else 0.0 for g in gradient]
