"""Checking an uploaded recording: it must decode; its kind, duration and frames are stored."""

from __future__ import annotations

from backend.core.errors import BodyError
from sim_worker.simulation.recording import Recording


def recording_meta(data: bytes) -> tuple[str, float, int]:
    try:
        recording = Recording.from_bytes(data)
    except Exception as error:  # a corrupt upload: numpy, zip and json errors alike
        raise BodyError(("recording_b64",), f"not a valid recording: {error}") from error
    return recording.kind, recording.duration_s, recording.n_frames
