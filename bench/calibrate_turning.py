"""Measure the map from the gait's omega command to the real turning of the default gait.

    python bench/calibrate_turning.py

Prints TURN_RATE_TABLE (on the spot) and CURVATURE_TABLE (walking at X_tot / T_tot) for
sim_worker/turning.py: the torso's yaw rate and the centre of mass's speed (averaged over a
double step) between 4 s and 12 s of a 12 s walk, friction 0.9, no seed offsets. Rows stop at
the first command that falls.
"""

from __future__ import annotations

import numpy as np

from sim_worker.gait import T_TOT_S, resolve_parameters
from sim_worker.model import model_with_friction
from sim_worker.trial import RECORDING_RATE_HZ, control_sequence, heading, initial_state, simulate

DURATION_S = 12.0
SETTLED_S = 4.0
TURN_COMMANDS = (0.05, 0.10, 0.15, 0.20, 0.30, 0.40)
CURVATURE_COMMANDS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)


def yaw_rate_and_speed(v: float, omega: float) -> tuple[float, float] | None:
    """Mean yaw rate (rad/s) and centre-of-mass speed (m/s) once settled; None if it fell."""
    model = model_with_friction(None)
    params = resolve_parameters({})
    ctrl = control_sequence(model, params, (v, omega), round(DURATION_S / model.opt.timestep))
    walk = simulate(model, initial_state(model, ctrl[0], 0.0), ctrl)
    if walk.fall_frame is not None:
        return None
    first = round(SETTLED_S * RECORDING_RATE_HZ)
    yaw = heading(walk.qpos)
    yaw_rate = (yaw[-1] - yaw[first]) / ((len(yaw) - 1 - first) / RECORDING_RATE_HZ)
    window = round(2 * T_TOT_S * RECORDING_RATE_HZ)  # a double step: averages the sway out
    kernel = np.ones(window) / window
    smooth = np.stack([np.convolve(c, kernel, "valid") for c in walk.com_xy_m[first:].T], -1)
    path = np.diff(smooth, axis=0)
    span_s = len(path) / RECORDING_RATE_HZ
    return float(yaw_rate), float(np.hypot(*path.T).sum()) / span_s


def main() -> None:
    executed_speed = resolve_parameters({})["X_tot"] / T_TOT_S
    print("TURN_RATE_TABLE = (")
    for omega in TURN_COMMANDS:
        measured = yaw_rate_and_speed(0.0, omega)
        if measured is None:
            break
        print(f"    ({omega:.2f}, {measured[0]:.4f}),")
    print(")")
    print("CURVATURE_TABLE = (")
    for curvature in CURVATURE_COMMANDS:
        measured = yaw_rate_and_speed(executed_speed, curvature * executed_speed)
        if measured is None:
            break
        print(f"    ({curvature:.3f}, {measured[0] / measured[1]:.3f}),")
    print(")")


if __name__ == "__main__":
    main()
