"""Robot twins (sim_worker/simulation/twin.py) and per-leg parameters (gait.PER_LEG_PARAMETERS)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from sim_worker.simulation.gait import (
    DEFAULT_PARAMETERS,
    PARAMETER_NAMES,
    PER_LEG_PARAMETERS,
    RAMP_S,
    STAND_S,
    joint_targets,
    resolve_parameters,
    step_phase,
)
from sim_worker.simulation.model import load_model
from sim_worker.simulation.noise import NOISE_LEVELS
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.servo import DAMPING_RATIO_RANGE, TIME_CONSTANT_RANGE_S
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import RECORDING_RATE_HZ, TrialOutcome, run_trial
from sim_worker.simulation.twin import (
    MASS_ROUNDING_KG,
    TWIN_OFFSET_SD_RAD,
    TwinProfile,
    draw_twin,
    link_masses_kg,
    twin_actuators,
    walk_on_twin,
)
from sim_worker.simulation.walk_load import footprints_x_m

SHORT_LINE = Task(kind="line", duration_s=3.0)
SHORT_CIRCLE = Task(kind="circle", radius_m=1.0, duration_s=3.0, noise="real")
STRIP = {"wall_time_s"}
RIGHT_LEG = [j for j in NAO.leg_joints if j.startswith("R")]


def same_walk(a: TrialOutcome, b: TrialOutcome) -> bool:
    return (
        a.metrics.model_dump(exclude=STRIP) == b.metrics.model_dump(exclude=STRIP)
        and np.array_equal(a.recording.qpos, b.recording.qpos)
        and np.array_equal(a.recording.com_xy_m, b.recording.com_xy_m)
        and a.recording.meta == b.recording.meta
    )


def test_the_same_seed_draws_the_same_twin_and_other_seeds_differ() -> None:
    twin = draw_twin(34, asymmetric=True)
    assert draw_twin(34, asymmetric=True) == twin
    assert TwinProfile.model_validate_json(twin.model_dump_json()) == twin  # JSON round trip
    other = draw_twin(40, asymmetric=True)
    assert other != twin
    assert other.servo_time_constant_s != twin.servo_time_constant_s
    assert other.joint_offset_rad != twin.joint_offset_rad
    assert other.sole_friction != twin.sole_friction
    assert other.link_mass_scale != twin.link_mass_scale


@pytest.mark.parametrize("asymmetric", [False, True])
def test_every_drawn_value_lies_inside_its_sourced_range(asymmetric: bool) -> None:
    friction = NOISE_LEVELS["real"].friction_range
    assert friction is not None
    for seed in range(20):
        twin = draw_twin(seed, asymmetric=asymmetric)
        assert set(twin.servo_time_constant_s) == set(NAO.leg_joints)
        for joint in NAO.leg_joints:
            t, d = twin.servo_time_constant_s[joint], twin.servo_damping_ratio[joint]
            assert TIME_CONSTANT_RANGE_S[0] <= t <= TIME_CONSTANT_RANGE_S[1], (seed, joint)
            assert DAMPING_RATIO_RANGE[0] <= d <= DAMPING_RATIO_RANGE[1], (seed, joint)
        assert friction[0] <= twin.sole_friction <= friction[1]
        assert set(twin.joint_offset_rad) == set(twin_actuators()) and len(twin_actuators()) == len(
            NAO.drives
        )
        assert max(abs(x) for x in twin.joint_offset_rad.values()) < 6 * TWIN_OFFSET_SD_RAD
        masses = link_masses_kg()
        assert set(twin.link_mass_scale) == set(masses)
        for body, scale in twin.link_mass_scale.items():
            assert abs(scale * masses[body] - masses[body]) <= 0.5 * MASS_ROUNDING_KG + 1e-12
    offsets = np.array(
        [x for s in range(20) for x in draw_twin(s, asymmetric=True).joint_offset_rad.values()]
    )
    assert offsets.std() == pytest.approx(TWIN_OFFSET_SD_RAD, rel=0.15)  # the real level's spread


def test_an_asymmetric_twins_legs_differ_and_a_symmetric_twins_are_equal() -> None:
    asymmetric, symmetric = draw_twin(34, asymmetric=True), draw_twin(34, asymmetric=False)
    for joint in RIGHT_LEG:
        left = "L" + joint[1:]
        for field in ("servo_time_constant_s", "servo_damping_ratio"):
            a, s = getattr(asymmetric, field), getattr(symmetric, field)
            assert a[joint] != a[left], (field, joint)
            assert s[joint] == s[left], (field, joint)
    # and it is the mirror image of itself: calibration offsets mirrored (pitch equal, roll and
    # yaw opposite, the head's yaw none) and each right link as heavy as its left one
    offsets, masses = symmetric.joint_offset_rad, symmetric.link_mass_scale
    assert offsets["RHipPitch"] == offsets["LHipPitch"] != 0.0
    assert offsets["RHipRoll"] == -offsets["LHipRoll"] != 0.0
    assert offsets["RElbowYaw"] == -offsets["LElbowYaw"] and offsets["HeadYaw"] == 0.0
    assert all(masses[b] == masses["l_" + b[2:]] for b in masses if b.startswith("r_"))
    assert asymmetric.joint_offset_rad["RHipRoll"] != -asymmetric.joint_offset_rad["LHipRoll"]
    for field, key in (("joint_offset_rad", "RAnkleRoll"), ("link_mass_scale", "r_thigh")):
        off_mirror = symmetric.model_dump()
        off_mirror[field][key] = asymmetric.model_dump()[field][key]
        with pytest.raises(ValidationError, match=rf"{field}\.{key}"):
            TwinProfile.model_validate(off_mirror)
    # a symmetric profile whose legs differ is refused, naming the field
    tampered = symmetric.model_dump()
    tampered["servo_time_constant_s"]["RKneePitch"] = asymmetric.servo_time_constant_s["RKneePitch"]
    with pytest.raises(ValidationError, match=r"servo_time_constant_s\.RKneePitch"):
        TwinProfile.model_validate(tampered)


@pytest.mark.parametrize(
    ("field", "key", "value", "named"),
    [
        ("servo_time_constant_s", "LHipRoll", 0.05, r"servo_time_constant_s\.LHipRoll"),
        ("servo_damping_ratio", "LHipRoll", 0.1, r"servo_damping_ratio\.LHipRoll"),
        ("sole_friction", None, 3.0, "sole_friction"),
        ("link_mass_scale", "torso", 1.5, r"link_mass_scale\.torso"),
        ("joint_offset_rad", "nose", 0.0, "joint_offset_rad"),
    ],
)
def test_a_profile_outside_its_ranges_is_refused_naming_the_field(
    field: str, key: str | None, value: float, named: str
) -> None:
    data = draw_twin(3, asymmetric=True).model_dump()
    if key is None:
        data[field] = value
    else:
        data[field][key] = value
    with pytest.raises(ValidationError, match=named):
        TwinProfile.model_validate(data)


def test_a_walk_on_a_twin_is_deterministic_and_differs_from_the_nominal_robot() -> None:
    twin = draw_twin(34, asymmetric=True)
    first = walk_on_twin({}, SHORT_LINE, twin, seed=3)
    assert same_walk(first, walk_on_twin({}, SHORT_LINE, twin, seed=3))
    nominal = run_trial({}, SHORT_LINE, seed=3)
    assert not np.array_equal(first.recording.qpos, nominal.recording.qpos)
    assert first.metrics.d_re_m != nominal.metrics.d_re_m
    assert first.recording.meta["twin_seed"] == 34
    # another twin walks another walk; the walk's own seed still moves the placement
    other = walk_on_twin({}, SHORT_LINE, draw_twin(40, asymmetric=True), seed=3)
    assert other.metrics.d_re_m != first.metrics.d_re_m
    moved = walk_on_twin({}, SHORT_LINE, twin, seed=4)
    assert not np.array_equal(moved.recording.qpos[0], first.recording.qpos[0])


def test_a_twin_replaces_the_real_levels_unit_draws_and_keeps_its_placement_and_floor() -> None:
    twin = draw_twin(34, asymmetric=False)
    a = walk_on_twin({}, SHORT_CIRCLE, twin, seed=11)
    b = walk_on_twin({}, SHORT_CIRCLE, twin, seed=12)
    # different seeds: different placement (the first frame) on the same unit
    assert not np.array_equal(a.recording.qpos[0, :2], b.recording.qpos[0, :2])
    sim = walk_on_twin({}, SHORT_CIRCLE.model_copy(update={"noise": "sim"}), twin, seed=11)
    assert not np.array_equal(sim.recording.qpos, a.recording.qpos)  # the floor slope is the walk's


def test_a_symmetric_twin_has_one_mass_per_link_and_the_models_masses_are_untouched() -> None:
    before = load_model().body_mass.copy()
    walk_on_twin({}, SHORT_LINE, draw_twin(5, asymmetric=False), seed=0)
    assert np.array_equal(load_model().body_mass, before)  # the cached model is never changed


def split_equal(values: dict[str, float], names: tuple[str, ...]) -> dict[str, float]:
    full = resolve_parameters(values)
    split = {k: v for k, v in full.items() if k not in names}
    for name in names:
        split[f"{name}_left"] = split[f"{name}_right"] = full[name]
    return split


@pytest.mark.parametrize(
    "task",
    [SHORT_CIRCLE, Task(kind="turn", omega_rad_per_s=-0.3, duration_s=3.0), SHORT_LINE],
)
def test_a_split_with_equal_sides_walks_bit_identically_to_the_unsplit_set(task: Task) -> None:
    values = {"X_tot": 0.05, "Y_ss": 0.035, "K_R": 0.06, "Z_sw": 0.025, "X_sw0": -0.03}
    unsplit = run_trial(values, task, seed=5)
    split = split_equal(values, PARAMETER_NAMES)  # every parameter, shared ones included
    assert same_walk(unsplit, run_trial(split, task, seed=5))
    assert same_walk(unsplit, run_trial(split_equal(values, ("X_tot", "Y_ds")), task, seed=5))


def test_per_leg_sides_reach_each_leg_and_shared_parameters_take_the_mean() -> None:
    resolved = resolve_parameters({"X_tot_left": 0.05, "X_tot_right": 0.03, "X_ds_left": 0.01,
                                   "X_ds_right": 0.0})  # fmt: skip
    assert resolved["X_tot"] == pytest.approx(0.04)
    assert (resolved["X_tot_left"], resolved["X_tot_right"]) == (0.05, 0.03)
    assert resolved["X_ds"] == pytest.approx(0.005) and "X_ds_left" not in resolved
    assert "ss_ratio" not in PER_LEG_PARAMETERS and "X_ds" not in PER_LEG_PARAMETERS
    time_s = np.linspace(0.0, 4.0, 801)
    mean = joint_targets(resolve_parameters({}), 0.1, 0.0, time_s)
    for name, value in (("Z_sw", 0.035), ("K_R", 0.1), ("K_S", 0.3), ("Z_st", 0.175)):
        base = DEFAULT_PARAMETERS[name]
        split = resolve_parameters({f"{name}_left": value, f"{name}_right": base})
        targets = joint_targets(split, 0.1, 0.0, time_s)
        changed = {j for j in targets if not np.array_equal(targets[j], mean[j])}
        assert changed and all(j.startswith("L") for j in changed), (name, changed)


def step_lengths(values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """The left and the right steps of a 4 s line (each landing ahead of the other foot's last
    one, world x), the walk's last landing (cut by its end) left out."""
    outcome = run_trial(values, Task(kind="line", duration_s=4.0, noise="none"), seed=0)
    frames = outcome.recording.qpos
    time_s = np.arange(len(frames)) / RECORDING_RATE_HZ
    ss_ratio = DEFAULT_PARAMETERS["ss_ratio"]
    landings = footprints_x_m(load_model(), frames, time_s, ss_ratio, True)[:-1]
    assert len(landings) >= 5
    steps = np.diff(landings)
    phase = step_phase(time_s, ss_ratio, True)
    ramped = np.unique(phase.step_index[time_s > STAND_S + RAMP_S])
    second = np.flatnonzero((phase.step_index == ramped[1]) & phase.single_support)[-1]
    first_left = 0 if phase.left_swings[second] else 1
    return steps[first_left::2], steps[1 - first_left :: 2]


def test_a_longer_left_step_shows_in_the_footprints() -> None:
    left_long, right_short = step_lengths({"X_tot_left": 0.05, "X_tot_right": 0.03})
    left_short, right_long = step_lengths({"X_tot_left": 0.03, "X_tot_right": 0.05})
    # the same mean step (v is the same), the 20 mm moved from one leg's steps to the other's
    assert left_long.mean() > left_short.mean() + 0.005, (left_long, left_short)
    assert right_long.mean() > right_short.mean() + 0.005, (right_long, right_short)
