"""Recording + MJCF -> a ``.viser`` scene file that viser's shipped web client plays back.

No viser server is started (no port, no thread): viser's own message classes are written by
``PlaybackWriter`` into viser's file format. At time 0 the file creates one frame node per body,
nested like the MJCF's body tree, carrying its geoms (boxes, spheres, ellipsoids, cylinders, and
capsules as meshes) with the model's sizes, poses and colours; the floor, the intended path, the
centre-of-mass path, the fall marker and labels. Then, per recorded frame, each body's pose in
its parent's frame (from ``mj_kinematics`` on the recording's ``qpos``), sent only when it
changed: hinged bodies only turn, so a frame is mostly one quaternion per body. The client's own
bar gives play, pause, scrubbing and speed. ``PLAYBACK_FORMAT_VERSION`` and viser's version key
the derived files, so changing either regenerates them from the compact recordings.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np
import numpy.typing as npt
import viser
from viser import _messages as vm

from sim_worker.playback.file import PlaybackWriter, Series
from sim_worker.playback.mesh import capsule_mesh
from sim_worker.simulation.model import hinge_joint_names
from sim_worker.simulation.recording import Recording

PLAYBACK_FORMAT_VERSION = 1
VISER_VERSION: str = viser.__version__

CameraMode = Literal["free", "follow"]
SceneNode = vm._CreateSceneNodeMessage
GeomKind = Literal["box", "sphere", "ellipsoid", "cylinder", "capsule"]
Rgb = tuple[int, int, int]
Vec3 = tuple[float, float, float]
Wxyz = tuple[float, float, float, float]
IDENTITY_WXYZ: Wxyz = (1.0, 0.0, 0.0, 0.0)

POSITION_DECIMALS = 4  # body positions are sent rounded to 0.1 mm ...
ROTATION_DECIMALS = 5  # ... quaternions to 1e-5, and only when the rounded value changes
FOLLOW_CAMERA_OFFSET_M: Vec3 = (1.1, -0.9, 0.55)  # forward, left, up of the followed heading
FOLLOW_SMOOTHING_S = 0.8  # moving-average window on the path and heading, to hide the sway
FOLLOW_HEIGHT_M = 0.25  # the followed point's height above the floor
FLOOR_MARGIN_M = 1.0  # floor drawn this far beyond every path
PATH_LIFT_M = 0.003  # lines float this far above the floor so it never hides them
TRACK_COLORS: tuple[Rgb, ...] = ((20, 140, 200), (150, 60, 190), (40, 160, 80), (200, 60, 120))
INTENDED_PATH_COLOR: Rgb = (60, 60, 60)
FALL_COLOR: Rgb = (220, 30, 30)

_GEOM_KINDS: dict[int, GeomKind] = {
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
}


@dataclass(frozen=True)
class GeomVisual:
    """One drawn geom, in its body's frame. ``size_m``: box full extents (x, y, z); sphere
    (radius,); ellipsoid radii (x, y, z); cylinder and capsule (radius, cylinder length)."""

    name: str
    kind: GeomKind
    size_m: tuple[float, ...]
    position_in_body_m: Vec3
    wxyz_in_body: Wxyz
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class BodyVisual:
    """A body: one scene node under its parent body's node, its geoms as children."""

    body_id: int
    name: str
    path: str  # node path below the robot's root node, e.g. "torso/l_hip"
    geoms: tuple[GeomVisual, ...]


@dataclass(frozen=True)
class PlaybackTrack:
    """One walk in a playback file; several tracks share one timeline (a comparison)."""

    recording: Recording
    label: str  # shown above the start of the walk, e.g. "trial 12"
    offset_xy_m: tuple[float, float] = (0.0, 0.0)  # world shift, to put walks side by side


def _node_name(raw: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", raw) or "_"


def _geom_visual(model: Any, geom_id: int) -> GeomVisual | None:
    kind = _GEOM_KINDS.get(int(model.geom_type[geom_id]))
    material_id = int(model.geom_matid[geom_id])
    rgba = model.mat_rgba[material_id] if material_id >= 0 else model.geom_rgba[geom_id]
    if kind is None or float(rgba[3]) <= 0.0:
        return None  # planes are the floor; invisible geoms are collision-only
    size = [float(s) for s in model.geom_size[geom_id]]
    size_m = {
        "box": (2 * size[0], 2 * size[1], 2 * size[2]),
        "sphere": (size[0],),
        "ellipsoid": (size[0], size[1], size[2]),
        "cylinder": (size[0], 2 * size[1]),
        "capsule": (size[0], 2 * size[1]),
    }[kind]
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom_id) or f"geom{geom_id}"
    position = model.geom_pos[geom_id]
    wxyz = model.geom_quat[geom_id]
    return GeomVisual(
        name=_node_name(name),
        kind=kind,
        size_m=size_m,
        position_in_body_m=(float(position[0]), float(position[1]), float(position[2])),
        wxyz_in_body=(float(wxyz[0]), float(wxyz[1]), float(wxyz[2]), float(wxyz[3])),
        rgba=(float(rgba[0]), float(rgba[1]), float(rgba[2]), float(rgba[3])),
    )


def model_visuals(model: Any) -> tuple[BodyVisual, ...]:
    """The bodies of ``model`` (an ``mujoco.MjModel``), in body order, each with its drawn
    geoms and its node path (the chain of body names below the world); the world body only if
    it has geoms other than the floor plane."""
    bodies: list[BodyVisual] = []
    paths = {0: ""}
    for body_id in range(model.nbody):
        first, count = int(model.body_geomadr[body_id]), int(model.body_geomnum[body_id])
        geoms = [_geom_visual(model, g) for g in range(first, first + count)] if first >= 0 else []
        drawn = tuple(g for g in geoms if g is not None)
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body_id) or f"body{body_id}"
        parent_id = int(model.body_parentid[body_id])
        if body_id == 0:
            path = _node_name(name)
        else:
            path = f"{paths[parent_id]}/{_node_name(name)}".lstrip("/")
            paths[body_id] = path
        if body_id > 0 or drawn:
            bodies.append(BodyVisual(body_id, _node_name(name), path, drawn))
    return tuple(bodies)


def check_recording_fits(recording: Recording, model: Any) -> None:
    """Raise ``ValueError`` unless ``recording`` was made with a model shaped like ``model``."""
    if recording.qpos.ndim != 2 or recording.qpos.shape[1] != model.nq:
        raise ValueError(
            f"recording qpos has shape {recording.qpos.shape}, "
            f"the model needs (n_frames, {model.nq})"
        )
    if recording.joint_names and recording.joint_names != hinge_joint_names(model):
        raise ValueError("recording joint_names do not match the model's joints")


def body_poses_in_parent(
    model: Any, qpos: npt.NDArray[np.float64], body_ids: Sequence[int]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Each body's pose in its parent body's frame, per frame of ``qpos``: positions
    (n_frames, n_bodies, 3) and wxyz quaternions (n_frames, n_bodies, 4)."""
    data = mujoco.MjData(model)
    ids = np.asarray(body_ids, dtype=np.intp)
    parents = np.asarray(model.body_parentid)[ids]
    world_xpos = np.empty((qpos.shape[0], model.nbody, 3))
    world_xquat = np.empty((qpos.shape[0], model.nbody, 4))
    world_xmat = np.empty((qpos.shape[0], model.nbody, 9))
    for frame, frame_qpos in enumerate(qpos):
        data.qpos[:] = frame_qpos
        mujoco.mj_kinematics(model, data)
        world_xpos[frame], world_xquat[frame], world_xmat[frame] = data.xpos, data.xquat, data.xmat
    parent_rotation = world_xmat[:, parents].reshape(qpos.shape[0], ids.size, 3, 3)
    offset = world_xpos[:, ids] - world_xpos[:, parents]
    positions = np.einsum("fbji,fbj->fbi", parent_rotation, offset)
    parent_inverse = world_xquat[:, parents] * np.array([1.0, -1.0, -1.0, -1.0])
    return positions, _quaternion_product(parent_inverse, world_xquat[:, ids])


def _quaternion_product(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    product: npt.NDArray[np.float64] = np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )
    return product


def _surface(rgb: Rgb, opacity: float | None) -> dict[str, Any]:
    return {
        "color": rgb,
        "wireframe": False,
        "opacity": opacity,
        "flat_shading": False,
        "side": "front",
        "material": "standard",
        "cast_shadow": True,
        "receive_shadow": True,
        "scale": 1.0,
    }


def _geom_message(name: str, geom: GeomVisual, tint: Rgb | None) -> SceneNode:
    rgb = tuple(round(255 * c) for c in geom.rgba[:3])
    if tint is not None:
        rgb = tuple((c + t) // 2 for c, t in zip(rgb, tint, strict=True))
    opacity = geom.rgba[3] if geom.rgba[3] < 1.0 else None
    surface = _surface((rgb[0], rgb[1], rgb[2]), opacity)
    if geom.kind == "box":
        dims = geom.size_m
        return vm.BoxMessage(name, vm.BoxProps(dimensions=(dims[0], dims[1], dims[2]), **surface))
    if geom.kind in ("sphere", "ellipsoid"):
        radii = geom.size_m * 3 if geom.kind == "sphere" else geom.size_m
        surface["scale"] = (radii[0], radii[1], radii[2])
        return vm.IcosphereMessage(name, vm.IcosphereProps(radius=1.0, subdivisions=3, **surface))
    radius_m, length_m = geom.size_m
    if geom.kind == "cylinder":
        return vm.CylinderMessage(
            name, vm.CylinderProps(radius=radius_m, height=length_m, radial_segments=24, **surface)
        )
    vertices, faces = capsule_mesh(radius_m, length_m / 2)
    return vm.MeshMessage(name, vm.MeshProps(vertices=vertices, faces=faces, **surface))


def _line(name: str, points_xy_m: npt.NDArray[np.float64], z_m: float, rgb: Rgb) -> SceneNode:
    points = np.column_stack([points_xy_m, np.full(len(points_xy_m), z_m)]).astype(np.float32)
    segments = np.stack([points[:-1], points[1:]], axis=1)
    colors = np.broadcast_to(np.asarray(rgb, np.uint8), segments.shape).copy()
    return vm.LineSegmentsMessage(
        name,
        vm.LineSegmentsProps(
            points=segments, thickness=3.0, colors=colors, scale=1.0, thickness_units="screen"
        ),
    )


def _label(name: str, text: str) -> SceneNode:
    return vm.LabelMessage(
        name,
        vm.LabelProps(
            text=text,
            font_size_mode="screen",
            font_screen_scale=1.0,
            font_scene_height=0.075,
            depth_test=False,
            anchor="bottom-center",
        ),
    )


def _floats(values: npt.ArrayLike, n: int) -> Any:
    """A tuple of ``n`` Python floats (what viser's message fields take)."""
    array = np.asarray(values, dtype=np.float64).reshape(n)
    return tuple(float(v) for v in array)


def _floor_height_m(model: Any) -> float:
    planes = np.flatnonzero(model.geom_type == int(mujoco.mjtGeom.mjGEOM_PLANE))
    return float(model.geom_pos[planes[0], 2]) if planes.size else 0.0


class _SceneBuilder:
    """Collects the messages of one playback file."""

    def __init__(self, model: Any) -> None:
        self.model = model
        self.bodies = model_visuals(model)
        self.floor_z_m = _floor_height_m(model)
        self.writer = PlaybackWriter()

    def create(self, message: SceneNode) -> None:
        """Create a node at time 0, explicitly visible: the client hides every node when the
        playback loops and shows again only those with a visibility message."""
        self.writer.add(0.0, message)
        self.writer.add(0.0, vm.SetSceneNodeVisibilityMessage(message.name, True))

    def place(
        self, name: str, position: npt.ArrayLike, wxyz: npt.ArrayLike = IDENTITY_WXYZ
    ) -> None:
        """A node's fixed pose in its parent's frame, from time 0 (identity is the default)."""
        position_array, wxyz_array = np.asarray(position, float), np.asarray(wxyz, float)
        if np.any(position_array != 0.0):
            self.writer.add(0.0, vm.SetPositionMessage(name, _floats(position_array, 3)))
        if np.any(wxyz_array != IDENTITY_WXYZ):
            self.writer.add(0.0, vm.SetOrientationMessage(name, _floats(wxyz_array, 4)))

    def add_track(self, index: int, key: str, track: PlaybackTrack) -> None:
        recording = track.recording
        check_recording_fits(recording, self.model)
        shift_xy = np.asarray(track.offset_xy_m, float)
        color = TRACK_COLORS[index % len(TRACK_COLORS)]
        root = f"/{key}"
        lift_z_m = self.floor_z_m + PATH_LIFT_M
        intended = recording.intended_path_xy_m + shift_xy
        com = recording.com_xy_m + shift_xy
        if len(intended) >= 2:
            path = _line(f"{root}/intended_path", intended, lift_z_m, INTENDED_PATH_COLOR)
            self.create(path)
        if len(com) >= 2:
            self.create(_line(f"{root}/com_path", com, lift_z_m + PATH_LIFT_M, color))
        start = intended[0] if len(intended) else com[0]
        self.create(_label(f"{root}/label", f"{track.label} ({recording.kind})"))
        self.place(f"{root}/label", [*start, self.floor_z_m + 0.7])
        if recording.fall_time_s is not None and len(com):
            self._add_fall(f"{root}/fall", recording.fall_time_s, recording.rate_hz, com)
        self._add_robot(f"{root}/robot", recording, shift_xy, None if index == 0 else color)

    def _add_fall(
        self, name: str, fall_time_s: float, rate_hz: float, com: npt.NDArray[np.float64]
    ) -> None:
        frame = min(round(fall_time_s * rate_hz), len(com) - 1)
        marker = vm.IcosphereProps(radius=0.06, subdivisions=2, **_surface(FALL_COLOR, 0.8))
        self.create(vm.IcosphereMessage(name, marker))
        self.place(name, [*com[frame], self.floor_z_m])
        self.create(_label(f"{name}/label", f"fell at {fall_time_s:.2f} s"))
        self.place(f"{name}/label", [0.0, 0.0, 0.12])

    def _add_robot(
        self, root: str, recording: Recording, shift_xy: npt.NDArray[np.float64], tint: Rgb | None
    ) -> None:
        """The robot's root node (at the track's offset), then one node per body below it."""
        self.create(vm.FrameMessage(root, _hidden_frame()))
        self.place(root, [*shift_xy, 0.0])
        names = [f"{root}/{body.path}" for body in self.bodies]
        for body, body_name in zip(self.bodies, names, strict=True):
            self.create(vm.FrameMessage(body_name, _hidden_frame()))
            for geom in body.geoms:
                geom_name = f"{body_name}/{geom.name}"
                self.create(_geom_message(geom_name, geom, tint))
                self.place(geom_name, geom.position_in_body_m, geom.wxyz_in_body)
        ids = [body.body_id for body in self.bodies]
        positions, quaternions = body_poses_in_parent(self.model, recording.qpos, ids)
        times_s = recording.time_s
        for b, name in enumerate(names):
            place = vm.SetPositionMessage(name, (0.0, 0.0, 0.0))
            position_m = np.round(positions[:, b], POSITION_DECIMALS)
            self._add_changes(Series(times_s, place, "position", position_m))
            turn = vm.SetOrientationMessage(name, IDENTITY_WXYZ)
            wxyz = np.round(quaternions[:, b], ROTATION_DECIMALS)
            self._add_changes(Series(times_s, turn, "wxyz", wxyz))

    def _add_changes(self, series: Series) -> None:
        """The rows of ``series`` at the first frame and where they change."""
        changed = np.ones(len(series.values), dtype=bool)
        changed[1:] = np.any(series.values[1:] != series.values[:-1], axis=1)
        self.writer.add_series(series.rows(changed))

    def add_floor_and_camera(self, tracks: Sequence[PlaybackTrack], camera: CameraMode) -> None:
        points = np.concatenate(
            [
                np.concatenate([t.recording.intended_path_xy_m, t.recording.com_xy_m])
                + np.asarray(t.offset_xy_m)
                for t in tracks
            ]
        )
        low, high = points.min(axis=0) - FLOOR_MARGIN_M, points.max(axis=0) + FLOOR_MARGIN_M
        centre = (low + high) / 2
        self.create(_grid("/floor", high - low))
        self.place("/floor", [*centre, self.floor_z_m])
        extent_m = float(np.max(high - low))
        look_at = np.array([*centre, self.floor_z_m])
        position = look_at + extent_m * np.array([-0.35, -0.5, 0.45])
        self.writer.add(0.0, vm.SetCameraUpDirectionMessage((0.0, 0.0, 1.0), initial=True))
        self.writer.add(0.0, vm.SetCameraLookAtMessage(_floats(look_at, 3), initial=True))
        self.writer.add(0.0, vm.SetCameraPositionMessage(_floats(position, 3), initial=True))
        if camera == "follow":
            self._add_follow_camera(tracks[0])

    def _add_follow_camera(self, track: PlaybackTrack) -> None:
        """Per frame, aim at the smoothed centre of mass from a three-quarter front view that
        turns with the robot's smoothed heading."""
        recording = track.recording
        window = max(1, round(FOLLOW_SMOOTHING_S * recording.rate_hz))
        w, x, y, z = recording.qpos[:, 3:7].T
        heading_rad = np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
        smooth = _moving_average(
            np.column_stack([recording.com_xy_m + np.asarray(track.offset_xy_m), heading_rad]),
            window,
        )
        n_frames = len(smooth)
        targets = np.column_stack(
            [smooth[:, :2], np.full(n_frames, self.floor_z_m + FOLLOW_HEIGHT_M)]
        )
        forward_m, left_m, up_m = FOLLOW_CAMERA_OFFSET_M
        cos_h, sin_h = np.cos(smooth[:, 2]), np.sin(smooth[:, 2])
        offsets = np.column_stack(
            [
                cos_h * forward_m - sin_h * left_m,
                sin_h * forward_m + cos_h * left_m,
                np.full(n_frames, up_m),
            ]
        )
        times_s = recording.time_s
        look_at = vm.SetCameraLookAtMessage((0.0, 0.0, 0.0))
        self.writer.add_series(
            Series(times_s, look_at, "look_at", np.round(targets, POSITION_DECIMALS))
        )
        camera = vm.SetCameraPositionMessage((0.0, 0.0, 0.0))
        camera_at = np.round(targets + offsets, POSITION_DECIMALS)
        self.writer.add_series(Series(times_s, camera, "position", camera_at))


def _moving_average(values: npt.NDArray[np.float64], window: int) -> npt.NDArray[np.float64]:
    """Centred moving average of each column over ``window`` rows (edges held)."""
    padded = np.pad(values, ((window // 2, window - 1 - window // 2), (0, 0)), mode="edge")
    kernel = np.ones(window) / window
    columns = [np.convolve(padded[:, k], kernel, mode="valid") for k in range(values.shape[1])]
    return np.column_stack(columns)


def _hidden_frame() -> vm.FrameProps:
    return vm.FrameProps(
        show_axes=False,
        axes_length=0.1,
        axes_radius=0.005,
        origin_radius=0.01,
        origin_color=(236, 236, 0),
        scale=1.0,
    )


def _grid(name: str, size_xy_m: npt.NDArray[np.float64]) -> SceneNode:
    return vm.GridMessage(
        name,
        vm.GridProps(
            width=float(size_xy_m[0]),
            height=float(size_xy_m[1]),
            plane="xy",
            cell_color=(200, 200, 200),
            cell_thickness=1.0,
            cell_size=0.1,
            section_color=(140, 140, 140),
            section_thickness=1.0,
            section_size=1.0,
            infinite_grid=False,
            fade_distance=100.0,
            fade_strength=1.0,
            fade_from="camera",
            shadow_opacity=0.125,
            plane_color=(245, 245, 240),
            plane_opacity=1.0,
            scale=1.0,
        ),
    )


def _track_keys(tracks: Sequence[PlaybackTrack]) -> list[str]:
    keys: list[str] = []
    for index, track in enumerate(tracks):
        key = _node_name(track.label)
        keys.append(key if key not in keys else f"{key}_{index}")
    return keys


def build_playback(
    tracks: Sequence[PlaybackTrack], model: Any, *, camera: CameraMode = "free"
) -> bytes:
    """The ``.viser`` file of ``tracks`` (one walk, or several on one timeline) on ``model``."""
    if not tracks:
        raise ValueError("a playback needs at least one recording")
    builder = _SceneBuilder(model)
    builder.add_floor_and_camera(tracks, camera)
    for index, (key, track) in enumerate(zip(_track_keys(tracks), tracks, strict=True)):
        builder.add_track(index, key, track)
    return builder.writer.to_bytes(max(t.recording.duration_s for t in tracks))
