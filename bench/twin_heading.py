"""Where a symmetric twin's straight-walk heading comes from: the nominal model against a twin,
one of the twin's drawn quantities at a time, at noise `none` (no placement or slope drawn).

    python bench/twin_heading.py --json [--twin-seed 40] [--set 0X]

Section 6.2's split rule (backend/reproduction/section62.py) compares a twin's end heading on the
straight walk with the nominal model's. This walks the set straight for 5, 10, 15 and 20 s on the
nominal model, on the twin, and on the nominal model with only the twin's servo responses, only its
calibration offsets or only its link masses (everything else the nominal model's). Each profile
keeps the twin's sole friction: the row "nominal, as a twin profile" is that alone. Headings in
degrees, +: to the left.
"""

from __future__ import annotations

import argparse
import json
import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from sim_worker.simulation.gait import resolve_parameters
from sim_worker.simulation.parameter_sets import PARAMETER_SETS
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.servo import EVIDENCE, FIT_JOINTS
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial
from sim_worker.simulation.twin import TwinProfile, draw_twin, walk_on_twin

DURATIONS_S = (5.0, 10.0, 15.0, 20.0)
SEED = 1  # the walk's seed (noise `none`: nothing is drawn from it)


def profiles(twin: TwinProfile) -> dict[str, TwinProfile | None]:
    """The nominal model (None), the twin, and the nominal model with one of the twin's parts."""
    fitted = {j: EVIDENCE[FIT_JOINTS[NAO.drives[j]]] for j in NAO.leg_joints}
    nominal = twin.model_copy(
        update={
            "servo_time_constant_s": {j: r.time_constant_s for j, r in fitted.items()},
            "servo_damping_ratio": {j: r.damping_ratio for j, r in fitted.items()},
            "joint_offset_rad": dict.fromkeys(twin.joint_offset_rad, 0.0),
            "link_mass_scale": dict.fromkeys(twin.link_mass_scale, 1.0),
        }
    )
    parts = {
        "servo responses": ("servo_time_constant_s", "servo_damping_ratio"),
        "calibration offsets": ("joint_offset_rad",),
        "link masses": ("link_mass_scale",),
    }
    one_part = {
        f"nominal + the twin's {name}": nominal.model_copy(
            update={field: getattr(twin, field) for field in fields}
        )
        for name, fields in parts.items()
    }
    return {"nominal model": None, "nominal, as a twin profile": nominal, "twin": twin} | one_part


def heading_deg(job: tuple[dict[str, float], TwinProfile | None, float]) -> float:
    params, profile, duration_s = job
    task = Task(kind="line", duration_s=duration_s, noise="none")
    if profile is None:
        outcome = run_trial(params, task, seed=SEED)
    else:
        outcome = walk_on_twin(params, task, profile, seed=SEED)
    return round(math.degrees(outcome.metrics.turned_rad), 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--twin-seed", type=int, default=40)
    parser.add_argument("--asymmetric", action="store_true")
    parser.add_argument("--set", default="0X", choices=sorted(PARAMETER_SETS))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    params = resolve_parameters(dict(PARAMETER_SETS[args.set]))
    named = profiles(draw_twin(args.twin_seed, asymmetric=args.asymmetric))
    jobs = [(params, profile, d) for profile in named.values() for d in DURATIONS_S]
    with ProcessPoolExecutor() as pool:
        headings = iter(pool.map(heading_deg, jobs))
    report: dict[str, Any] = {
        "set": args.set,
        "twin": {"seed": args.twin_seed, "asymmetric": args.asymmetric},
        "duration_s": list(DURATIONS_S),
        "heading_deg": {name: [next(headings) for _ in DURATIONS_S] for name in named},
    }
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for name, values in report["heading_deg"].items():
            print(f"{name:40s}", "  ".join(f"{v:+7.2f}" for v in values))


if __name__ == "__main__":
    main()
