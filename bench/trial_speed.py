"""Trial runner speed against the raw physics of the same model, on one core.

    python bench/trial_speed.py --json

Raw: one C rollout (mujoco.rollout) of the runner's own control sequence from the same initial
state, and the same as a Python mj_step loop; no gait, no metrics, no recording. Runner:
run_trial() end to end. Each figure is the best of --repeats interleaved rounds of a --duration s
line walk.
"""

from __future__ import annotations

import mujoco
from bench_common import best_wall_s, machine, report, timing_arguments
from mujoco import rollout

from sim_worker.simulation.gait import resolve_parameters
from sim_worker.simulation.model import model_with_friction
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import STATE_SPEC, control_sequence, initial_state, run_trial


def main() -> None:
    args = timing_arguments(__doc__, duration_s=15.0, repeats=9)
    task = Task(kind="line", duration_s=args.duration)
    model = model_with_friction(None)
    params = resolve_parameters({})
    n_steps = round(task.duration_s / model.opt.timestep)
    ctrl = control_sequence(model, params, task.gait_command(params["X_tot"]), n_steps)
    start = initial_state(model, ctrl[0], 0.0)
    data = mujoco.MjData(model)

    def raw_rollout() -> None:
        rollout.rollout(model, data, start, ctrl[None])

    def raw_loop() -> None:
        mujoco.mj_setState(model, data, start, STATE_SPEC)
        for row in ctrl:
            data.ctrl[:] = row
            mujoco.mj_step(model, data)

    def runner() -> None:
        run_trial({}, task, seed=0)

    runner()  # warm the model cache
    best = best_wall_s({"raw": raw_rollout, "loop": raw_loop, "runner": runner}, args.repeats)
    raw_s, loop_s, runner_s = best["raw"], best["loop"], best["runner"]
    outcome = run_trial({}, task, seed=0)
    result = {
        "trial_sim_s": task.duration_s,
        "timestep_s": float(model.opt.timestep),
        "raw_sim_s_per_wall_s": task.duration_s / raw_s,
        "raw_python_loop_sim_s_per_wall_s": task.duration_s / loop_s,
        "runner_sim_s_per_wall_s": task.duration_s / runner_s,
        "ratio": raw_s / runner_s,
        "runner_wall_s": runner_s,
        "fell": outcome.metrics.fell,
        "mujoco": mujoco.__version__,
        **machine(),
    }
    report(result, args.json)


if __name__ == "__main__":
    main()
