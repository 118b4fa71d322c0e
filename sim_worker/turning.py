"""The calibrated map from a wanted yaw rate (or path curvature) to the gait's omega command.

Eq. (2) sets H_YPM from the commanded omega; how fast the simulated robot really turns depends on
slip and on the two legs both yawing (docs/gait.md). The tables below were measured on the default
gait 0X by ``python bench/calibrate_turning.py`` (friction 0.9, no seed offsets, 4 s to 12 s of a
12 s walk); between their rows the map is linear, beyond them it keeps the last row's gain.
"""

from __future__ import annotations

import math

import numpy as np

# (commanded omega, measured yaw rate) in rad/s, turning on the spot (v = 0)
TURN_RATE_TABLE: tuple[tuple[float, float], ...] = (
    (0.05, 0.0794),
    (0.10, 0.1667),
    (0.15, 0.2556),
    (0.20, 0.3515),
    (0.30, 0.5342),
    (0.40, 0.6496),
)
# (commanded omega / (X_tot / T_tot), measured yaw rate / measured speed) in 1/m, walking
CURVATURE_TABLE: tuple[tuple[float, float], ...] = (
    (0.250, 0.282),
    (0.500, 0.703),
    (0.750, 1.064),
    (1.000, 1.485),
)


def invert(table: tuple[tuple[float, float], ...], wanted: float) -> float:
    """The command whose measured effect is ``wanted`` (odd: the sign follows ``wanted``)."""
    commanded = np.array([0.0, *(row[0] for row in table)])
    measured = np.array([0.0, *(row[1] for row in table)])
    size = abs(wanted)
    if size <= measured[-1]:
        value = float(np.interp(size, measured, commanded))
    else:
        value = size * commanded[-1] / measured[-1]
    return math.copysign(value, wanted)


def omega_for_turn_rate(yaw_rate_rad_per_s: float) -> float:
    """The gait's omega for turning on the spot at ``yaw_rate_rad_per_s``."""
    return invert(TURN_RATE_TABLE, yaw_rate_rad_per_s)


def omega_for_curvature(curvature_per_m: float, executed_speed_m_per_s: float) -> float:
    """The gait's omega for walking a path of ``curvature_per_m`` (1 / signed radius)."""
    return invert(CURVATURE_TABLE, curvature_per_m) * executed_speed_m_per_s
