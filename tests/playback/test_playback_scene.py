"""The scene made for a recording: one node per body, each geom with its MJCF type and size."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim_worker.playback.mesh import capsule_mesh
from sim_worker.playback.scene import GeomVisual, PlaybackTrack, build_playback, model_visuals
from sim_worker.simulation.model import load_model

from .viser_file import decode_viser_file
from .walks import body_path, short_walk, small_model, small_model_walk


def test_small_model_has_one_visual_per_body_with_the_mjcf_shapes() -> None:
    visuals = {body.name: body for body in model_visuals(small_model())}
    assert list(visuals) == ["torso", "head", "thigh", "shin"]
    assert visuals["shin"].path == "torso/thigh/shin"
    identity = (1.0, 0.0, 0.0, 0.0)
    red = (0.8, 0.2, 0.2, 1.0)
    chest = GeomVisual("chest", "box", (0.1, 0.2, 0.3), (0.0, 0.0, 0.0), identity, red)
    assert len(visuals["torso"].geoms) == 1, "the invisible collision sphere is not drawn"
    drawn = visuals["torso"].geoms[0]
    assert (drawn.name, drawn.kind) == (chest.name, chest.kind)
    np.testing.assert_allclose(drawn.size_m, chest.size_m)
    assert [(g.kind, g.name) for g in visuals["shin"].geoms] == [
        ("cylinder", "tibia"),
        ("ellipsoid", "pad"),
    ]
    femur = visuals["thigh"].geoms[0]  # fromto 0 0 0 -> 0 0 -0.2, radius 0.03
    assert femur.kind == "capsule"
    np.testing.assert_allclose(femur.size_m, (0.03, 0.2))
    np.testing.assert_allclose(femur.position_in_body_m, (0.0, 0.0, -0.1), atol=1e-12)
    np.testing.assert_allclose(visuals["shin"].geoms[1].rgba[3], 0.5)


def test_capsule_mesh_is_closed_outward_and_sized() -> None:
    vertices, faces = capsule_mesh(0.05, 0.1, segments=48, rings=24)
    np.testing.assert_allclose(vertices.min(axis=0), (-0.05, -0.05, -0.15), atol=1e-6)
    np.testing.assert_allclose(vertices.max(axis=0), (0.05, 0.05, 0.15), atol=1e-6)
    a, b, c = (vertices[faces[:, k]].astype(np.float64) for k in range(3))
    volume_m3 = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    exact_m3 = np.pi * 0.05**2 * 0.2 + 4 / 3 * np.pi * 0.05**3
    assert volume_m3 == pytest.approx(exact_m3, rel=5e-3)  # positive: faces point outward
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), 1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert set(uses.tolist()) == {2}, "every edge is shared by exactly two faces"
    with pytest.raises(ValueError, match="radius_m"):
        capsule_mesh(0.0, 0.1)


def test_nao_playback_draws_every_body_with_its_geoms() -> None:
    model = load_model()
    playback = decode_viser_file(build_playback([PlaybackTrack(short_walk(), "trial 1")], model))
    created = playback.created()
    root = "/trial_1/robot"
    frames = {name for name, m in created.items() if m["type"] == "FrameMessage"}
    assert frames == {root} | {f"{root}/{body_path(model, b)}" for b in range(1, model.nbody)}
    placed = {m["name"]: m["position"] for t, m in playback.of_type("SetPositionMessage") if t == 0}
    turned = {m["name"]: m["wxyz"] for t, m in playback.of_type("SetOrientationMessage") if t == 0}
    n_drawn = 0
    for g in range(model.ngeom):
        geom_type, body = int(model.geom_type[g]), int(model.geom_bodyid[g])
        if geom_type == mujoco.mjtGeom.mjGEOM_PLANE or model.geom_rgba[g, 3] == 0:
            continue
        message = created[f"{root}/{body_path(model, body)}/{model.geom(g).name}"]
        props, size = message["props"], model.geom_size[g]
        n_drawn += 1
        if geom_type == mujoco.mjtGeom.mjGEOM_BOX:
            assert message["type"] == "BoxMessage"
            np.testing.assert_allclose(props["dimensions"], 2 * size)
        elif geom_type == mujoco.mjtGeom.mjGEOM_SPHERE:
            assert message["type"] == "IcosphereMessage"
            np.testing.assert_allclose(props["radius"] * np.asarray(props["scale"]), [size[0]] * 3)
        elif geom_type == mujoco.mjtGeom.mjGEOM_CYLINDER:
            assert message["type"] == "CylinderMessage"
            assert (props["radius"], props["height"]) == pytest.approx((size[0], 2 * size[1]))
        else:
            assert geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE
            assert message["type"] == "MeshMessage"
            vertices = props["vertices"].reshape(-1, 3)
            half = (size[0], size[0], size[1] + size[0])
            np.testing.assert_allclose(vertices.max(axis=0), half, rtol=1e-5)
        position = placed.get(message["name"], [0.0, 0.0, 0.0])
        np.testing.assert_allclose(position, model.geom_pos[g], atol=1e-12)
        wxyz = turned.get(message["name"], [1.0, 0.0, 0.0, 0.0])
        np.testing.assert_allclose(wxyz, model.geom_quat[g], atol=1e-12)
    assert n_drawn == model.ngeom - 1  # every geom but the floor plane


def test_tracks_of_a_comparison_get_their_own_robots_and_offsets() -> None:
    model = small_model()
    tracks = [
        PlaybackTrack(small_model_walk(51), "trial 3"),
        PlaybackTrack(small_model_walk(101), "trial 3", offset_xy_m=(0.0, 1.5)),
    ]
    playback = decode_viser_file(build_playback(tracks, model))
    assert playback.duration_s == pytest.approx(2.0)
    created = playback.created()
    assert {"/trial_3/robot/torso", "/trial_3_1/robot/torso"} <= set(created)
    root_positions = {
        m["name"]: m["position"]
        for t, m in playback.of_type("SetPositionMessage")
        if m["name"].endswith("/robot")
    }
    assert root_positions == {"/trial_3_1/robot": [0.0, 1.5, 0.0]}  # the first stays at 0
    tinted = created["/trial_3_1/robot/torso/chest"]["props"]["color"]
    assert tinted != created["/trial_3/robot/torso/chest"]["props"]["color"]


def test_a_recording_of_another_model_is_refused() -> None:
    with pytest.raises(ValueError, match="qpos"):
        build_playback([PlaybackTrack(short_walk(), "trial 1")], small_model())
    with pytest.raises(ValueError, match="at least one"):
        build_playback([], small_model())
