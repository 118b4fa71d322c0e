"""Time and size of a walk's 3D playback file against the trial that made the walk.

    .venv/bin/python bench/playback_speed.py --json

Walk: run_trial() of the default gait on a --duration s circle (seed 1). Playback: build_playback()
of its recording on the same MJCF, with the free and the follow camera (what a first request to
GET /api/trials/{id}/playback.viser does, less the disk write). Each time is the best of
--repeats runs on one core.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import time
from collections.abc import Callable

import viser

from sim_worker.gait import DEFAULT_PARAMETERS
from sim_worker.model import load_model
from sim_worker.playback import CameraMode, PlaybackTrack, build_playback
from sim_worker.tasks import Task
from sim_worker.trial import run_trial


def best_wall_s(run: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    task = Task(kind="circle", duration_s=args.duration)
    model = load_model()
    outcome = run_trial(DEFAULT_PARAMETERS, task, seed=1)
    trial_s = best_wall_s(lambda: run_trial(DEFAULT_PARAMETERS, task, seed=1), args.repeats)
    tracks = [PlaybackTrack(outcome.recording, "trial 1")]
    result: dict[str, object] = {
        "walk_s": outcome.recording.duration_s,
        "frames": outcome.recording.n_frames,
        "fell": outcome.metrics.fell,
        "trial_wall_s": trial_s,
        "recording_bytes": len(outcome.recording.to_bytes()),
    }
    cameras: tuple[CameraMode, ...] = ("free", "follow")
    for camera in cameras:
        build = functools.partial(build_playback, tracks, model, camera=camera)
        data = build()
        playback_s = best_wall_s(build, args.repeats)
        result[f"playback_{camera}_s"] = playback_s
        result[f"playback_{camera}_bytes"] = len(data)
        result[f"playback_{camera}_over_trial_wall"] = playback_s / trial_s
        result[f"playback_{camera}_over_walk_s"] = playback_s / outcome.recording.duration_s
    result |= {
        "viser": viser.__version__,
        "cpu": platform.processor() or platform.machine(),
        "cpus_available": len(os.sched_getaffinity(0)),
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            print(f"{key:32} {value}")


if __name__ == "__main__":
    main()
