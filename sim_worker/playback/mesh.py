"""Triangle meshes for the MuJoCo primitives that viser has no node for (the capsule)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def capsule_mesh(
    radius_m: float, half_length_m: float, *, segments: int = 16, rings: int = 4
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """A closed capsule along the local z axis, centred on the origin (MuJoCo's convention).

    ``half_length_m`` is the half-length of the cylindrical part (MuJoCo ``size[1]``). Returns
    ``(vertices (V, 3), faces (F, 3))`` with outward, counter-clockwise faces.
    """
    if radius_m <= 0 or half_length_m < 0:
        raise ValueError(
            f"a capsule needs radius_m > 0 and half_length_m >= 0, got {radius_m}, {half_length_m}"
        )
    # Vertex rings from the top down: the upper hemisphere lifted by the half-length, the lower
    # one lowered, so the band between the two equator rings is the cylinder. Then the poles.
    step_rad = np.pi / (2 * rings)
    polar_rad = np.concatenate([np.arange(1, rings + 1), np.arange(rings, 2 * rings)]) * step_rad
    centre_z_m = np.repeat([half_length_m, -half_length_m], rings)
    azimuth_rad = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring_radius_m = radius_m * np.sin(polar_rad)[:, None]
    ring_z_m = centre_z_m + radius_m * np.cos(polar_rad)
    ring_vertices = np.stack(
        [
            ring_radius_m * np.cos(azimuth_rad),
            ring_radius_m * np.sin(azimuth_rad),
            np.repeat(ring_z_m[:, None], segments, axis=1),
        ],
        axis=-1,
    ).reshape(-1, 3)
    top_z_m = half_length_m + radius_m
    vertices = np.concatenate([ring_vertices, [[0.0, 0.0, top_z_m], [0.0, 0.0, -top_z_m]]])
    top, bottom = len(ring_vertices), len(ring_vertices) + 1
    column = np.arange(segments)
    following = (column + 1) % segments
    upper = np.arange(2 * rings - 1)[:, None] * segments
    lower = upper + segments
    last = (2 * rings - 1) * segments
    faces = np.concatenate(
        [
            np.stack([np.full(segments, top), column, following], axis=-1),
            np.stack([upper + column, lower + column, lower + following], -1).reshape(-1, 3),
            np.stack([upper + column, lower + following, upper + following], -1).reshape(-1, 3),
            np.stack([last + column, np.full(segments, bottom), last + following], axis=-1),
        ]
    )
    return vertices.astype(np.float32), faces.astype(np.uint32)
