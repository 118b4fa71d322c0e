"""The compact recording of one walk: the source of truth for 3D playback.

A recording holds the MuJoCo ``qpos`` of the whole model (floating base pose, then every joint in
model order) sampled at ``rate_hz``, the world-frame path of the centre of mass, the intended path
and the fall, if any. Positions are quantised to 10 µm / 10 µrad and delta-encoded over time before
deflate, which keeps a 20 s walk at 50 Hz to a few tens of kilobytes.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

QUANTUM = 1e-5  # metres or radians per integer step of the stored qpos
FORMAT_VERSION = 1

RecordingKind = Literal["simulated", "commanded"]


@dataclass(frozen=True)
class Recording:
    """A walk sampled at a fixed rate, in the world frame (z up, metres, radians)."""

    rate_hz: float
    qpos: npt.NDArray[np.float64]  # shape (n_frames, nq): base xyz, base quaternion wxyz, joints
    joint_names: tuple[str, ...]  # names of the hinge joints, in qpos order after the base
    com_xy_m: npt.NDArray[np.float64]  # shape (n_frames, 2): centre-of-mass ground projection
    intended_path_xy_m: npt.NDArray[np.float64]  # shape (n_points, 2): the path the task asks for
    kind: RecordingKind = "simulated"
    fall_time_s: float | None = None
    model_name: str = "stridelab-nao"
    meta: dict[str, str | float | int] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.qpos.shape[0])

    @property
    def duration_s(self) -> float:
        return (self.n_frames - 1) / self.rate_hz if self.n_frames else 0.0

    @property
    def time_s(self) -> npt.NDArray[np.float64]:
        return np.arange(self.n_frames, dtype=np.float64) / self.rate_hz

    def to_bytes(self) -> bytes:
        quanta = np.rint(self.qpos / QUANTUM).astype(np.int64)
        deltas = np.diff(quanta, axis=0, prepend=np.zeros((1, quanta.shape[1]), np.int64))
        header = {
            "format_version": FORMAT_VERSION,
            "rate_hz": self.rate_hz,
            "joint_names": list(self.joint_names),
            "kind": self.kind,
            "fall_time_s": self.fall_time_s,
            "model_name": self.model_name,
            "meta": self.meta,
        }
        buffer = io.BytesIO()
        np.savez_compressed(
            buffer,
            header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
            qpos_deltas=deltas.astype(np.int32),
            com_xy_mm=np.rint(self.com_xy_m * 1e3).astype(np.int32),
            intended_path_xy_mm=np.rint(self.intended_path_xy_m * 1e3).astype(np.int32),
        )
        return buffer.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> Recording:
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            header = json.loads(archive["header"].tobytes().decode())
            if header.get("format_version") != FORMAT_VERSION:
                raise ValueError(f"unsupported recording format {header.get('format_version')!r}")
            qpos = np.cumsum(archive["qpos_deltas"].astype(np.int64), axis=0) * QUANTUM
            com_xy_m = archive["com_xy_mm"].astype(np.float64) / 1e3
            path_xy_m = archive["intended_path_xy_mm"].astype(np.float64) / 1e3
        return cls(
            rate_hz=float(header["rate_hz"]),
            qpos=qpos,
            joint_names=tuple(header["joint_names"]),
            com_xy_m=com_xy_m,
            intended_path_xy_m=path_xy_m,
            kind=header["kind"],
            fall_time_s=header["fall_time_s"],
            model_name=header["model_name"],
            meta=header["meta"],
        )
