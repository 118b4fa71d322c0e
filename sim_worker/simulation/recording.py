"""The compact recording of one walk: the source of truth for 3D playback.

A recording holds the MuJoCo ``qpos`` of the whole model (floating base pose, then every joint in
model order) sampled at ``rate_hz``, the world-frame path of the centre of mass, the intended path
and the fall, if any. Positions are quantised to 10 µm / 10 µrad and delta-encoded over time before
zstd compression, which keeps a 20 s walk at 50 Hz to a few tens of kilobytes.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import zstandard

QUANTUM = 1e-5  # metres or radians per integer step of the stored qpos
FORMAT_VERSION = 2  # 1: a deflated .npz (still read); 2: MAGIC, header length, JSON, zstd frame
MAGIC = b"STRIDELAB-REC\n"
# The largest decoded payload read (a 120 s walk at 50 Hz is under 1 MiB): a decompression bomb
# is refused once it has given this much.
MAX_PAYLOAD_BYTES = 4 * 1024 * 1024
ZSTD_LEVEL = 3  # about 0.5 ms for a 20 s walk, smaller than format 1's deflate (12 ms)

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
        """Format 2: magic, JSON header (fields and array layout), one zstd frame of the arrays."""
        quanta = np.rint(self.qpos / QUANTUM).astype(np.int64)
        deltas = np.diff(quanta, axis=0, prepend=np.zeros((1, quanta.shape[1]), np.int64))
        arrays = {
            "qpos_deltas": deltas.astype(np.int32),
            "com_xy_mm": np.rint(self.com_xy_m * 1e3).astype(np.int32),
            "intended_path_xy_mm": np.rint(self.intended_path_xy_m * 1e3).astype(np.int32),
        }
        header = {
            "format_version": FORMAT_VERSION,
            "rate_hz": self.rate_hz,
            "joint_names": list(self.joint_names),
            "kind": self.kind,
            "fall_time_s": self.fall_time_s,
            "model_name": self.model_name,
            "meta": self.meta,
            # column-major int32 little-endian: each channel's deltas sit together and pack well
            "arrays": [{"name": name, "shape": list(a.shape)} for name, a in arrays.items()],
        }
        header_bytes = json.dumps(header).encode()
        payload = b"".join(np.asfortranarray(a, dtype="<i4").tobytes("F") for a in arrays.values())
        compressed = zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(payload)
        return MAGIC + len(header_bytes).to_bytes(4, "little") + header_bytes + compressed

    @classmethod
    def from_bytes(cls, data: bytes) -> Recording:
        """Read format 2, or format 1 (a compressed ``.npz``: recordings stored before)."""
        header, arrays = _read_v2(data) if data.startswith(MAGIC) else _read_v1(data)
        qpos = (np.cumsum(arrays["qpos_deltas"], axis=0, dtype=np.int64) * QUANTUM).astype(
            np.float64
        )
        return cls(
            rate_hz=float(header["rate_hz"]),
            qpos=qpos,
            joint_names=tuple(header["joint_names"]),
            com_xy_m=arrays["com_xy_mm"].astype(np.float64) / 1e3,
            intended_path_xy_m=arrays["intended_path_xy_mm"].astype(np.float64) / 1e3,
            kind=header["kind"],
            fall_time_s=header["fall_time_s"],
            model_name=header["model_name"],
            meta=header["meta"],
        )


Header = dict[str, Any]
Arrays = dict[str, npt.NDArray[np.int32]]


def recording_model_name(data: bytes) -> str:
    """The robot model a stored recording names, read from its header alone."""
    if data.startswith(MAGIC):
        offset = len(MAGIC) + 4
        header_end = offset + int.from_bytes(data[len(MAGIC) : offset], "little")
        return str(json.loads(data[offset:header_end])["model_name"])
    return str(_read_v1(data)[0]["model_name"])


def _read_v2(data: bytes) -> tuple[Header, Arrays]:
    offset = len(MAGIC) + 4
    header_end = offset + int.from_bytes(data[len(MAGIC) : offset], "little")
    header: Header = json.loads(data[offset:header_end])
    if header.get("format_version") != FORMAT_VERSION:
        raise ValueError(f"unsupported recording format {header.get('format_version')!r}")
    shapes = [tuple(int(n) for n in layout["shape"]) for layout in header["arrays"]]
    size = sum(4 * math.prod(shape) for shape in shapes)
    if size > MAX_PAYLOAD_BYTES or any(n < 0 for shape in shapes for n in shape):
        raise ValueError(f"recording header says {size} bytes; at most {MAX_PAYLOAD_BYTES}")
    # Streamed, and never past the header's size plus one byte: a bomb stops there.
    with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data[header_end:])) as reader:
        payload = reader.read(size + 1)
    arrays: Arrays = {}
    start = 0
    for layout, shape in zip(header["arrays"], shapes, strict=True):
        end = start + 4 * math.prod(shape)
        flat = np.frombuffer(payload, dtype="<i4", count=(end - start) // 4, offset=start)
        arrays[str(layout["name"])] = flat.reshape(shape, order="F")
        start = end
    if start != len(payload):
        raise ValueError(f"recording payload is {len(payload)} bytes; its header says {start}")
    return header, arrays


def _read_v1(data: bytes) -> tuple[Header, Arrays]:
    with zipfile.ZipFile(io.BytesIO(data)) as archive:  # a zip reads no more than it declares
        declared = sum(info.file_size for info in archive.infolist())
    if declared > MAX_PAYLOAD_BYTES:
        raise ValueError(f"recording archive holds {declared} bytes; at most {MAX_PAYLOAD_BYTES}")
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        header: Header = json.loads(archive["header"].tobytes().decode())
        if header.get("format_version") != 1:
            raise ValueError(f"unsupported recording format {header.get('format_version')!r}")
        names = ("qpos_deltas", "com_xy_mm", "intended_path_xy_mm")
        return header, {name: archive[name] for name in names}
