"""Time and size of a walk's 3D playback file against the trial that made the walk.

    .venv/bin/python bench/playback_speed.py --json

Walk: run_trial() of the default gait on a --duration s circle (seed 1). Playback: build_playback()
of its recording on the same MJCF, with the free and the follow camera (what a first request to
GET /api/trials/{id}/playback.viser does, less the disk write). Baseline: the same scene through
viser's own StateSerializer, one message object at a time (the per-message path of a scene
recorded from a ViserServer). Each time is the best of --repeats runs on one core.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any, cast
from unittest import mock

import viser
from bench_common import best_wall_s, machine, report, timing_arguments
from viser import _messages as vm
from viser.infra import WebsockMessageHandler

from sim_worker import playback
from sim_worker.playback.file import Series
from sim_worker.playback.scene import CameraMode, PlaybackTrack, build_playback
from sim_worker.simulation.gait import DEFAULT_PARAMETERS
from sim_worker.simulation.model import load_model
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial


class SerializerWriter(WebsockMessageHandler):
    """PlaybackWriter's interface on viser's StateSerializer: one Message object per message."""

    def __init__(self) -> None:
        super().__init__()
        self.events: list[tuple[float, vm.Message]] = []

    def get_message_buffer(self) -> Any:
        raise NotImplementedError

    def add(self, time_s: float, message: vm.Message) -> None:
        self.events.append((time_s, message))

    def add_series(self, series: Series) -> None:
        template = cast(Any, series.template)
        for time_s, row in zip(series.times_s.tolist(), series.values.tolist(), strict=True):
            message: vm.Message = dataclasses.replace(template, **{series.field: tuple(row)})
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


def main() -> None:
    args = timing_arguments(__doc__, duration_s=20.0, repeats=10)
    task = Task(kind="circle", duration_s=args.duration)
    model = load_model()
    outcome = run_trial(DEFAULT_PARAMETERS, task, seed=1)
    trial = functools.partial(run_trial, DEFAULT_PARAMETERS, task, seed=1)
    trial_s = best_wall_s({"trial": trial}, args.repeats)["trial"]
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
        playback_s = best_wall_s({camera: build}, args.repeats)[camera]
        result[f"playback_{camera}_s"] = playback_s
        result[f"playback_{camera}_bytes"] = len(data)
        result[f"playback_{camera}_over_trial_wall"] = playback_s / trial_s
        result[f"playback_{camera}_over_walk_s"] = playback_s / outcome.recording.duration_s
    with mock.patch.object(playback, "PlaybackWriter", SerializerWriter):
        build = functools.partial(build_playback, tracks, model, camera="follow")
        result["baseline_viser_serializer_follow_bytes"] = len(build())
        baseline_s = best_wall_s({"baseline": build}, args.repeats)["baseline"]
        result["baseline_viser_serializer_follow_s"] = baseline_s
    result |= {"viser": viser.__version__, **machine()}
    report(result, args.json)


if __name__ == "__main__":
    main()
