"""Time and size of a walk's 3D playback file against the trial that made the walk.

    .venv/bin/python bench/playback_speed.py --json

Walk: run_trial() of the default gait on a --duration s circle (seed 1). Playback: build_playback()
of its recording on the same MJCF, with the free and the follow camera (what a first request to
GET /api/trials/{id}/playback.viser does, less the disk write). Baseline: the same scene through
viser's own StateSerializer, one message object at a time (the per-message path of a scene
recorded from a ViserServer). Each time is the best of --repeats runs on one core.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import os
import platform
import time
from collections.abc import Callable
from typing import Any, cast
from unittest import mock

import numpy as np
import numpy.typing as npt
import viser
from viser import _messages as vm
from viser.infra import WebsockMessageHandler

from sim_worker import playback
from sim_worker.gait import DEFAULT_PARAMETERS
from sim_worker.model import load_model
from sim_worker.playback import CameraMode, PlaybackTrack, build_playback
from sim_worker.tasks import Task
from sim_worker.trial import run_trial


class SerializerWriter(WebsockMessageHandler):
    """PlaybackWriter's interface on viser's StateSerializer: one Message object per message."""

    def __init__(self) -> None:
        super().__init__()
        self.events: list[tuple[float, vm.Message]] = []

    def get_message_buffer(self) -> Any:
        raise NotImplementedError

    def add(self, time_s: float, message: vm.Message) -> None:
        self.events.append((time_s, message))

    def add_series(
        self,
        times_s: npt.NDArray[np.float64],
        template: vm.Message,
        field: str,
        values: npt.NDArray[np.float64],
    ) -> None:
        for time_s, row in zip(times_s.tolist(), values.tolist(), strict=True):
            message: vm.Message = dataclasses.replace(cast(Any, template), **{field: tuple(row)})
            self.events.append((time_s, message))

    def to_bytes(self, duration_s: float) -> bytes:
        serializer = self.get_message_serializer(filter=lambda message: True)
        clock_s = 0.0
        for time_s, message in sorted(self.events, key=lambda event: event[0]):
            serializer.insert_sleep(time_s - clock_s)
            clock_s = time_s
            serializer._insert_message(message)
        serializer.insert_sleep(duration_s - clock_s)
        return bytes(serializer.serialize())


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
    parser.add_argument("--repeats", type=int, default=10)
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
    with mock.patch.object(playback, "PlaybackWriter", SerializerWriter):
        build = functools.partial(build_playback, tracks, model, camera="follow")
        result["baseline_viser_serializer_follow_bytes"] = len(build())
        result["baseline_viser_serializer_follow_s"] = best_wall_s(build, args.repeats)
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
