"""Fit the servo law (kp, kv) of each drive class to the NAO's measured joint response.

    python bench/servo_fit.py [--figure docs/servo_fit.png] [--json]

On the rig of sim_worker/simulation/servo.py (the robot hung by its torso, the other joints holding
the walk's pose), one joint per leg drive class (LHipRoll for ratio A, LKneePitch for ratio B)
answers a 0.2 rad step and the gait's own targets (0X, 2 s after its ramp-in); a coarse log grid
then a shrinking pattern search minimise the pooled RMS error against B-Human's fitted response of
that joint [BH]. Prints the fitted gains and residuals; the figure shows both responses of both
joints and the residual. (The arms have no measured response: sim_worker/simulation/robot.py's
board_servo.)
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from sim_worker.simulation.robot import Servo
from sim_worker.simulation.servo import fit_error, rig_model, rig_runs

FITS = {"leg_a": "LHipRoll", "leg_b": "LKneePitch"}


def fit(joint: str) -> tuple[Servo, float]:
    """The (kp, kv) that minimise the rig's error on ``joint``: grid, then pattern search."""
    model = rig_model()
    best = (math.inf, Servo(1.0, 0.0))
    for kp in (2.0**e for e in range(0, 9)):
        for kv in (0.0, 0.1, 0.3, 1.0, 3.0):
            error = fit_error(joint, Servo(kp, kv), model)
            best = min(best, (error, Servo(kp, kv)), key=lambda b: b[0])
    error, servo = best
    step_kp, step_kv = 0.5, 0.5
    while step_kp > 0.004:
        improved = False
        for dkp, dkv in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            kp = servo.kp_n_m_per_rad * math.exp(dkp * step_kp)
            kv = max(
                0.0, servo.kv_n_m_s_per_rad + dkv * step_kv * max(servo.kv_n_m_s_per_rad, 0.05)
            )
            trial = fit_error(joint, Servo(kp, kv), model)
            if trial < error:
                error, servo, improved = trial, Servo(kp, kv), True
        if not improved:
            step_kp, step_kv = step_kp / 2, step_kv / 2
    return servo, error


def figure(path: Path, fitted: dict[str, Servo]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex="col")
    for row, cls in enumerate(("leg_b", "leg_a")):
        joint = FITS[cls]
        for col, (label, run) in enumerate(rig_runs(joint, fitted[cls]).items()):
            ax = axes[row, col]
            ax.plot(run.time_s, run.request_rad, color="0.6", lw=1, label="request (10 ms hold)")
            ax.plot(run.time_s, run.evidence_rad, "k--", lw=1.5, label="evidence [BH] PT2")
            ax.plot(run.time_s, run.simulated_rad, color="C1", lw=1.2, label="MuJoCo servo")
            twin = ax.twinx()
            twin.plot(run.time_s, (run.simulated_rad - run.evidence_rad) * 1e3, color="C3", lw=0.8)
            twin.set_ylabel("residual (mrad)", color="C3")
            ax.set_title(f"{joint} {label}: RMS residual {run.rms_error_rad * 1e3:.1f} mrad")
            ax.set_ylabel("angle (rad)")
            if row == 1:
                ax.set_xlabel("time (s)")
            if row == 0 and col == 0:
                ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--figure", type=Path)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    fitted, report = {}, {}
    for cls, joint in FITS.items():
        servo, error = fit(joint)
        fitted[cls] = servo
        runs = rig_runs(joint, servo)
        report[cls] = {
            "joint": joint,
            "kp_n_m_per_rad": round(servo.kp_n_m_per_rad, 4),
            "kv_n_m_s_per_rad": round(servo.kv_n_m_s_per_rad, 5),
            "rms_residual_rad": {k: r.rms_error_rad for k, r in runs.items()},
            "pooled_rms_residual_rad": error,
        }
    if args.figure:
        figure(args.figure, fitted)
    print(json.dumps(report, indent=None if args.json else 2))


if __name__ == "__main__":
    main()
