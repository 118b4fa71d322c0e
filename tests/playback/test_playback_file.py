"""A generated playback file decodes, lasts as long as the walk, and replays its kinematics."""

from __future__ import annotations

import dataclasses
from typing import Any

import mujoco
import numpy as np
import pytest
import viser
from viser import _messages as vm
from viser.infra import WebsockMessageHandler

from sim_worker.playback.file import PlaybackWriter, Series
from sim_worker.playback.scene import PlaybackTrack, build_playback
from sim_worker.simulation.model import load_model

from .viser_file import ViserFile, decode_viser_file
from .walks import body_path, short_commanded_walk, short_walk


def pose_at(playback: ViserFile, time_s: float) -> dict[str, dict[str, list[float]]]:
    """Each node's latest position / wxyz at ``time_s``, as the client would have applied them."""
    poses: dict[str, dict[str, list[float]]] = {}
    for t, m in playback.messages:
        if t > time_s:
            break
        if m["type"] == "SetPositionMessage":
            poses.setdefault(m["name"], {})["position"] = m["position"]
        elif m["type"] == "SetOrientationMessage":
            poses.setdefault(m["name"], {})["wxyz"] = m["wxyz"]
    return poses


def world_position(poses: dict[str, dict[str, list[float]]], name: str) -> np.ndarray:
    """Compose the local poses from the scene root down to ``name``'s origin."""
    rotation, position = np.eye(3), np.zeros(3)
    parts = name.strip("/").split("/")
    for depth in range(1, len(parts) + 1):
        pose = poses.get("/" + "/".join(parts[:depth]), {})
        position = position + rotation @ np.asarray(pose.get("position", [0.0, 0.0, 0.0]))
        local = np.zeros(9)
        mujoco.mju_quat2Mat(local, np.asarray(pose.get("wxyz", [1.0, 0.0, 0.0, 0.0])))
        rotation = rotation @ local.reshape(3, 3)
    return position


@pytest.mark.parametrize("camera", ["free", "follow"])
def test_playback_file_has_the_walks_duration_and_frames(camera: Any) -> None:
    recording = short_walk()
    playback = decode_viser_file(
        build_playback([PlaybackTrack(recording, "trial 1")], load_model(), camera=camera)
    )
    assert playback.viser_version == viser.__version__
    assert playback.duration_s == pytest.approx(recording.duration_s)
    times_s = sorted({t for t, _ in playback.messages})
    np.testing.assert_allclose(times_s, recording.time_s)
    torso = [t for t, m in playback.of_type("SetOrientationMessage") if m["name"].endswith("torso")]
    assert len(torso) == recording.n_frames
    follow = [t for t, m in playback.of_type("SetCameraLookAtMessage") if not m["initial"]]
    assert len(follow) == (recording.n_frames if camera == "follow" else 0)


def test_replayed_poses_put_every_body_where_mujoco_does() -> None:
    recording = short_walk()
    model = load_model()
    playback = decode_viser_file(build_playback([PlaybackTrack(recording, "t")], model))
    data = mujoco.MjData(model)
    for frame in (0, recording.n_frames // 2, recording.n_frames - 1):
        poses = pose_at(playback, recording.time_s[frame])
        data.qpos[:] = recording.qpos[frame]
        mujoco.mj_kinematics(model, data)
        for body in ("torso", "l_foot", "r_forearm", "head"):
            node = f"/t/robot/{body_path(model, model.body(body).id)}"
            expected = data.xpos[model.body(body).id]
            np.testing.assert_allclose(world_position(poses, node), expected, atol=5e-4)


def test_fall_marker_sits_where_the_centre_of_mass_was_at_the_fall() -> None:
    walk = short_walk()
    assert walk.fall_time_s is None
    model = load_model()
    standing = decode_viser_file(build_playback([PlaybackTrack(walk, "t")], model))
    assert "/t/fall" not in standing.created()
    fallen = dataclasses.replace(walk, fall_time_s=1.0)
    playback = decode_viser_file(build_playback([PlaybackTrack(fallen, "t")], model))
    assert playback.created()["/t/fall"]["type"] == "IcosphereMessage"
    marker = pose_at(playback, 0.0)["/t/fall"]["position"]
    np.testing.assert_allclose(marker[:2], walk.com_xy_m[50], atol=1e-9)
    assert "fell at 1.00 s" in playback.created()["/t/fall/label"]["props"]["text"]


def test_commanded_gait_of_a_real_robot_trial_plays_back() -> None:
    recording = short_commanded_walk()
    playback = decode_viser_file(
        build_playback([PlaybackTrack(recording, "trial 9")], load_model())
    )
    assert playback.duration_s == pytest.approx(recording.duration_s)
    assert playback.created()["/trial_9/label"]["props"]["text"] == "trial 9 (commanded)"
    path = playback.created()["/trial_9/intended_path"]["props"]["points"].reshape(-1, 2, 3)
    np.testing.assert_allclose(path[0, 0, :2], recording.intended_path_xy_m[0], atol=1e-6)


class _Sink(WebsockMessageHandler):
    def get_message_buffer(self) -> Any:
        raise NotImplementedError


def test_writer_output_matches_visers_own_serializer() -> None:
    """The fast writer and viser's StateSerializer encode the same messages the same way."""
    vertices = np.random.default_rng(0).normal(size=(10, 3)).astype(np.float32)
    faces = np.arange(30, dtype=np.uint32).reshape(10, 3) % 10
    surface = dict(color=(1, 2, 3), wireframe=False, opacity=None, flat_shading=False)
    mesh = vm.MeshMessage(
        "/a/mesh",
        vm.MeshProps(
            vertices=vertices,
            faces=faces,
            side="front",
            material="standard",
            scale=1.0,
            cast_shadow=True,
            receive_shadow=True,
            **surface,  # type: ignore[arg-type]
        ),
    )
    positions = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 0.3], [0.2, 0.4, 0.6]])
    writer = PlaybackWriter()
    writer.add(0.0, mesh)
    template = vm.SetPositionMessage("/a", (0, 0, 0))
    writer.add_series(Series(np.array([0.0, 0.5, 1.0]), template, "position", positions))
    sink = _Sink()
    serializer = sink.get_message_serializer(filter=lambda m: True)
    serializer._insert_message(mesh)
    for time_s, position in zip((0.0, 0.5, 1.0), positions, strict=True):
        serializer.insert_sleep(time_s - serializer._time)
        serializer._insert_message(vm.SetPositionMessage("/a", tuple(position.tolist())))
    serializer.insert_sleep(0.25)
    ours, theirs = (
        decode_viser_file(writer.to_bytes(1.25)),
        decode_viser_file(serializer.serialize()),
    )
    assert ours.duration_s == theirs.duration_s == 1.25
    assert len(ours.messages) == len(theirs.messages) == 4
    for (t_ours, m_ours), (t_theirs, m_theirs) in zip(ours.messages, theirs.messages, strict=True):
        assert t_ours == t_theirs
        assert m_ours.keys() == m_theirs.keys()
        for key, value in m_ours.items():
            if isinstance(value, dict):
                for prop, prop_value in value.items():
                    np.testing.assert_array_equal(prop_value, m_theirs[key][prop])
            else:
                np.testing.assert_array_equal(value, m_theirs[key])
