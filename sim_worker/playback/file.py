"""A writer of viser's ``.viser`` recording format, for scenes with many small pose updates.

The format is viser's own (``viser.infra.StateSerializer.serialize`` writes it, the client's
``PlaybackDecode.ts`` reads it): an 8-byte little-endian inner size, then the zstd-compressed
inner payload: an 8-byte msgpack length, the msgpack ``{durationSeconds, messages: [(time_s,
message)], viserVersion, binaryBufferLengths}``, then each binary buffer aligned to 8 bytes.
Messages are viser's own message classes turned into dicts by ``as_serializable_dict``; a pose
series reuses one such dict as a template per node, which is what makes a 20 s walk take tens of
milliseconds instead of a second through the per-message path. tests/playback checks the output
against ``StateSerializer``'s, so a viser upgrade that changes the format fails there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import msgspec
import numpy as np
import numpy.typing as npt
import viser
import zstandard
from viser import _messages as vm

ZSTD_LEVEL = 3  # viser writes 12: about 15 % smaller files, but 8 times slower to write


@dataclass(frozen=True)
class Series:
    """``template`` re-sent at each of ``times_s`` with ``field`` set to the matching row."""

    times_s: npt.NDArray[np.float64]
    template: vm.Message
    field: str
    values: npt.NDArray[np.float64]  # one row per time

    def rows(self, keep: npt.NDArray[np.bool_]) -> Series:
        """The series at the times where ``keep`` is true."""
        return Series(self.times_s[keep], self.template, self.field, self.values[keep])


class PlaybackWriter:
    """Timed viser messages in, ``.viser`` bytes out."""

    def __init__(self) -> None:
        self._buffers: list[memoryview] = []
        self._times_s: list[float] = []
        self._messages: list[dict[str, Any]] = []

    def add(self, time_s: float, message: vm.Message) -> None:
        """One message at ``time_s`` (binary arrays go to the file's aligned buffers)."""
        self._times_s.append(time_s)
        self._messages.append(message.as_serializable_dict(self._buffers))

    def add_series(self, series: Series) -> None:
        """Every message of ``series``; the template is serialised once."""
        base = series.template.as_serializable_dict()
        self._times_s.extend(series.times_s.tolist())
        self._messages.extend({**base, series.field: row} for row in series.values.tolist())

    def to_bytes(self, duration_s: float) -> bytes:
        """The file; messages in time order (stable for equal times), lasting ``duration_s``."""
        order = np.argsort(np.asarray(self._times_s), kind="stable").tolist()
        times = [self._times_s[i] for i in order]
        messages = list(zip(times, [self._messages[i] for i in order], strict=True))
        last_s = times[-1] if times else 0.0
        payload = msgspec.msgpack.encode(
            {
                "durationSeconds": max(duration_s, last_s),
                "messages": messages,
                "viserVersion": viser.__version__,
                "binaryBufferLengths": [b.nbytes for b in self._buffers],
            }
        )
        parts: list[bytes | memoryview] = [len(payload).to_bytes(8, "little"), payload]
        offset = 8 + len(payload)
        for buffer in self._buffers:
            padding = -offset % 8
            parts.append(b"\x00" * padding)
            parts.append(buffer)
            offset += padding + buffer.nbytes
        compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL).compressobj(size=offset)
        chunks = [offset.to_bytes(8, "little")]
        chunks.extend(compressor.compress(part) for part in parts)
        chunks.append(compressor.flush())
        return b"".join(chunks)
