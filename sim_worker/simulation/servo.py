"""The joint servo's evidence and the rig that holds the model to it (docs/nao-model.md).

Evidence [BH]: B-Human's joint model of the real NAO (B-Human Code Release 2015,
Config/Robots/Default/jointDataPredictor.cfg and PT2RobotModel.cfg, used by its JointDataPredictor
and DmpKickEngine): each leg joint's measured angle follows its requested angle as a second-order
lag with a speed limit, ``T^2 y'' + 2 D T y' + y = K u`` with ``|y'| <= V``, the request held for
one 10 ms motion frame. The rig simulates one joint of the MuJoCo robot, hung by its torso with
the other joints holding the walk's pose, and compares its response with that model's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from sim_worker.simulation.gait import joint_targets, resolve_parameters
from sim_worker.simulation.model import actuator_names, scene_path
from sim_worker.simulation.robot import LEG_A, LEG_B, NAO, Servo

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class JointResponse:
    """One joint's fitted second-order response [BH]: time constant, damping ratio, speed limit."""

    time_constant_s: float
    damping_ratio: float
    max_speed_rad_per_s: float = math.inf


# [BH] Config/Robots/Default/jointDataPredictor.cfg (B-Human Code Release 2015, commit bd830f7a):
# per leg joint T (s), D, V (rad/s); K = 1 (0.99902 on LAnklePitch), request frame dt = 0.01 s.
EVIDENCE: dict[str, JointResponse] = {
    "LHipYawPitch": JointResponse(0.027061, 0.757535, 4.080238),
    "LHipRoll": JointResponse(0.019000, 0.938838, 5.232352),
    "LHipPitch": JointResponse(0.031250, 0.637515, 6.601306),
    "LKneePitch": JointResponse(0.020888, 0.785481, 7.251227),
    "LAnklePitch": JointResponse(0.023186, 0.817387, 8.420235),
    "LAnkleRoll": JointResponse(0.019000, 0.972825, 5.314440),
    "RHipRoll": JointResponse(0.019000, 0.942384, 5.617104),
    "RHipPitch": JointResponse(0.019000, 0.884693, 7.182242),
    "RKneePitch": JointResponse(0.019000, 0.807772, 7.575865),
    "RAnklePitch": JointResponse(0.019000, 0.928369, 8.306587),
    "RAnkleRoll": JointResponse(0.019000, 0.872457, 5.520550),
}
EVIDENCE_FRAME_S = 0.01  # [BH] dt of the fit: one request per 10 ms motion frame
# The range the evidence leaves: the eleven leg joints' fits of one robot spread over these.
TIME_CONSTANT_RANGE_S = (
    min(e.time_constant_s for e in EVIDENCE.values()),
    max(e.time_constant_s for e in EVIDENCE.values()),
)
DAMPING_RATIO_RANGE = (
    min(e.damping_ratio for e in EVIDENCE.values()),
    max(e.damping_ratio for e in EVIDENCE.values()),
)
# The joint each leg drive class is fitted on (its evidence) and the rig's excitations.
FIT_JOINTS = {LEG_A: "LHipRoll", LEG_B: "LKneePitch"}
STEP_RAD = 0.2  # small enough that the evidence's speed limit V is not reached
STEP_S = 0.3
GAIT_S = 2.0  # the gait's own targets, after the ramp-in
GAIT_START_S = 1.6


def servo_for_response(joint: str, response: JointResponse) -> Servo:
    """The servo of leg ``joint`` scaled from its class's fit to another response in the range.

    For a linear second-order servo on an inertia J, kp = J / T^2 and the total damping
    (back-EMF b plus kv) is 2 D J / T, so kp scales with (T_fit / T)^2 and b + kv with
    (D / D_fit) (T_fit / T); kv stays >= 0 (the back-EMF is the least damping there is).
    """
    drive = NAO.drives[joint]
    fitted, servo = EVIDENCE[FIT_JOINTS[drive]], NAO.servos[joint]
    ratio = fitted.time_constant_s / response.time_constant_s
    damping = drive.back_emf_damping_n_m_s + servo.kv_n_m_s_per_rad
    scaled = damping * response.damping_ratio / fitted.damping_ratio * ratio
    return Servo(servo.kp_n_m_per_rad * ratio**2, max(0.0, scaled - drive.back_emf_damping_n_m_s))


def pt2_response(
    request: FloatArray, dt_s: float, response: JointResponse, y0: float
) -> FloatArray:
    """The evidence's model driven by ``request`` (one value per ``dt_s``), from rest at ``y0``:
    the second-order lag integrated explicitly, its speed clipped at V (as [BH] does)."""
    t, d, v_max = response.time_constant_s, response.damping_ratio, response.max_speed_rad_per_s
    y, x = y0, 0.0  # x = T y'
    out = np.empty_like(request)
    for k, goal in enumerate(request):
        dy = min(dt_s / t * x, dt_s * v_max)
        x += dt_s / t * (goal - y - 2.0 * d * x)
        x = min(x / t, v_max) * t
        y += dy
        out[k] = y
    return out


def rig_model() -> mujoco.MjModel:
    """The scene's robot hung by its torso (no floating base, no floor contact)."""
    spec = mujoco.MjSpec.from_file(str(scene_path()))
    spec.delete(spec.joint("root"))
    spec.body(NAO.base_body).pos = [0.0, 0.0, 1.0]
    return spec.compile()


def held(time_s: FloatArray, cycle_s: float) -> FloatArray:
    """Sample times of a target held for ``cycle_s`` (the DCM's cycle): each step's last update."""
    return np.floor(time_s / cycle_s + 1e-9) * cycle_s


@dataclass(frozen=True)
class RigRun:
    """One excitation of one joint: time, held request, simulated and evidence responses."""

    time_s: FloatArray
    request_rad: FloatArray
    simulated_rad: FloatArray
    evidence_rad: FloatArray

    @property
    def rms_error_rad(self) -> float:
        return float(np.sqrt(np.mean((self.simulated_rad - self.evidence_rad) ** 2)))


def rig_runs(
    joint: str, servo: Servo | None = None, model: mujoco.MjModel | None = None
) -> dict[str, RigRun]:
    """The step and gait responses of ``joint`` on the rig with ``servo`` (None: the model's own)
    against the evidence of that joint."""
    model = rig_model() if model is None else model
    names = actuator_names(model)
    index = names.index(joint)
    if servo is not None:
        set_servo(model, [index], servo)
    dt = model.opt.timestep
    pose = resolve_parameters({})
    runs = {}
    for label, duration in (("step", STEP_S), ("gait", GAIT_S)):
        time_s = np.arange(round(duration / dt)) * dt
        start = GAIT_START_S if label == "gait" else 0.0
        sample = held(time_s, NAO.dcm_cycle_s) + start
        targets = joint_targets(pose, 0.15, 0.0, sample)
        ctrl = np.stack([targets[n] for n in names], axis=-1)
        if label == "step":
            ctrl = np.repeat(ctrl[:1], len(time_s), axis=0)
            ctrl[:, index] += np.where(time_s >= 0.05, STEP_RAD, 0.0)
        simulated = simulate_rig(model, ctrl, index)
        evidence = pt2_response(ctrl[:, index], dt, EVIDENCE[joint], ctrl[0, index])
        runs[label] = RigRun(time_s, ctrl[:, index], simulated, evidence)
    return runs


def simulate_rig(model: mujoco.MjModel, ctrl: FloatArray, index: int) -> FloatArray:
    """The angle of actuator ``index``'s joint under ``ctrl`` (n_steps, nu), from its first row."""
    data = mujoco.MjData(model)
    qadr = [int(model.jnt_qposadr[model.actuator_trnid[a, 0]]) for a in range(model.nu)]
    data.qpos[qadr] = ctrl[0]
    for follower, leader in NAO.coupled_joints:
        data.joint(follower).qpos[0] = data.joint(leader).qpos[0]
    out = np.empty(len(ctrl))
    for k, row in enumerate(ctrl):
        data.ctrl[:] = row
        mujoco.mj_step(model, data)
        out[k] = data.qpos[qadr[index]]
    return out


def set_servo(model: mujoco.MjModel, actuators: list[int], servo: Servo) -> None:
    """Give ``actuators`` the position gain and velocity feedback of ``servo``."""
    model.actuator_gainprm[actuators, 0] = servo.kp_n_m_per_rad
    model.actuator_biasprm[actuators, 1] = -servo.kp_n_m_per_rad
    model.actuator_biasprm[actuators, 2] = -servo.kv_n_m_s_per_rad


def fit_error(joint: str, servo: Servo, model: mujoco.MjModel | None = None) -> float:
    """RMS of the rig's step and gait responses against the evidence (rad), the two pooled."""
    runs = rig_runs(joint, servo, model)
    return math.sqrt(sum(r.rms_error_rad**2 for r in runs.values()) / len(runs))
