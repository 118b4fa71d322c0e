"""A Python reader of viser's ``.viser`` files, after the client's ``PlaybackDecode.ts``.

Layout: an 8-byte little-endian size of the inner payload, then the zstd-compressed inner payload:
an 8-byte msgpack length, the msgpack ``{durationSeconds, messages, viserVersion,
binaryBufferLengths}``, then the binary buffers, each aligned to 8 bytes from the inner start.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import msgspec
import numpy as np
import zstandard


@dataclass(frozen=True)
class ViserFile:
    duration_s: float
    viser_version: str
    messages: list[tuple[float, dict[str, Any]]]  # (time in seconds, message), binaries as arrays

    def of_type(self, message_type: str) -> list[tuple[float, dict[str, Any]]]:
        return [(t, m) for t, m in self.messages if m["type"] == message_type]

    def created(self) -> dict[str, dict[str, Any]]:
        """Scene nodes created at time 0, by name."""
        return {m["name"]: m for t, m in self.messages if t == 0.0 and "props" in m}


def _resolve(value: Any, buffers: list[np.ndarray]) -> Any:
    if isinstance(value, dict):
        if "__binary_index" in value and "dtype" in value:
            return buffers[value["__binary_index"]].view(np.dtype(value["dtype"]))
        return {k: _resolve(v, buffers) for k, v in value.items()}
    if isinstance(value, list):
        return [_resolve(v, buffers) for v in value]
    return value


def decode_viser_file(data: bytes) -> ViserFile:
    inner_size = int.from_bytes(data[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=inner_size)
    assert len(inner) == inner_size, "inner payload size differs from its header"
    msgpack_length = int.from_bytes(inner[:8], "little")
    payload = msgspec.msgpack.decode(inner[8 : 8 + msgpack_length])
    offset = 8 + msgpack_length
    buffers: list[np.ndarray] = []
    for length in payload["binaryBufferLengths"]:
        offset += (8 - offset % 8) % 8
        buffers.append(np.frombuffer(inner, np.uint8, count=length, offset=offset))
        offset += length
    assert offset == inner_size, "binary buffers do not end the payload"
    messages = [(float(t), _resolve(m, buffers)) for t, m in payload["messages"]]
    return ViserFile(float(payload["durationSeconds"]), payload["viserVersion"], messages)
