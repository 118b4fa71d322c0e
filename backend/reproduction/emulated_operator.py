"""`stridelab operator emulate`: an emulated operator for a robot twin, a study tool.

It does what the person beside the field does, through the operator API (the routes the operator
page uses): take the head of the robot's queue, walk the trial (here: on the robot's twin,
sim_worker.simulation.twin), measure and judge it, and enter it; now and then it mistypes an entry
and corrects it, or marks a run invalid. Every rule and rate is stated in docs/real-robot.md
("The emulated operator") and here, beside its constant; none was tuned on a study's result.

A twin's results are simulated: what this operator enters is a simulated walk judged by a stated
rule, not a person's judgement of a real NAO.

Reproducible: every draw (the walk's seed, the tape, the rater, the mistakes) comes from a stream
seeded by (emulator seed, robot name, run, iteration, policy, proposal), so the same study rerun
with the same seeds enters the same values.
"""

from __future__ import annotations

import math
import threading
import uuid
import zlib
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
import numpy.typing as npt

from backend.client import Client
from backend.schemas.operator import (
    InvalidIn,
    OperatorTrialOut,
    RobotQueueOut,
    ScoreIn,
    SubmissionOut,
)
from backend.schemas.spec import RealScoring
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.twin import TwinProfile, walk_on_twin

# -- measuring the distance -------------------------------------------------------------------
# The operator lays a tape from the start mark along the task's line to the robot (its torso's
# ground projection at the end of the walk, or where it fell) and reads it to the centimetre.
TAPE_RESOLUTION_M = 0.01  # a tape read to the centimetre
# Where the person lays the tape's end against the robot and how straight the tape lies: a
# Gaussian error of 1 cm sd (an assumption, stated: a person marks a 30 cm wide robot's centre
# within about a centimetre), added before the reading is rounded.
TAPE_SD_M = 0.01

# -- judging the stability (the rule a person applies watching the walk) ----------------------
# From the recording's torso orientation, over the walk up to a fall:
# - sway: the RMS of the torso's roll and pitch about their means, combined
#   (sqrt(var roll + var pitch)), in degrees; SWAY_SHARE_PER_DEG of the scale's span is taken off
#   per degree. The hand-tuned 0X walks about 1.5 deg, the search reference about 3 deg, the "no
#   sway" bad set about 2.6 to 4.9 deg on the plain simulator (4 to 6 s line walks, sim and real
#   noise, before any study): 0X is judged about 8.5 of 10, the bad set 5 to 7.
SWAY_SHARE_PER_DEG = 0.10
# - a near-fall: an episode (consecutive frames) of torso tilt from the vertical beyond
#   NEAR_FALL_DEG without a fall. The simulator's fall is 50 deg (sim_worker.simulation.trial,
#   FALL_TILT_RAD); the walks above tilt at most 5 to 13 deg. Each takes NEAR_FALL_SHARE.
NEAR_FALL_DEG = 20.0
NEAR_FALL_SHARE = 0.20
# - a stumble: an episode of the torso's angular speed (roll and pitch rates combined) above
#   STUMBLE_DEG_PER_S, a lurch; the walks above reach at most 24 to 82 deg/s. Each takes
#   STUMBLE_SHARE. (A near-fall usually starts with a stumble: both count.)
STUMBLE_DEG_PER_S = 120.0
STUMBLE_SHARE = 0.10
# - a fall: the twin fell; the stability is the scale's minimum and "fell" is ticked.
# - the rater's noise: a Gaussian of RATER_SD_SHARE of the span (0.5 of a 0..10 scale), then the
#   value is put on the campaign's step (or on RATER_GRID_SHARE of the span, 0.5 of 10, when the
#   scale has no step: a person says 7 or 7.5, not 7.3) and clipped to the scale.
RATER_SD_SHARE = 0.05
RATER_GRID_SHARE = 0.05

# -- mistakes ----------------------------------------------------------------------------------
# Rates chosen, not measured, before any study: higher than a careful person's so that a short
# study exercises corrections and invalid runs.
# A mistyped entry (MISTYPE_RATE of the entries): half of them the distance's last two digits
# swapped ("1.84" for 1.48; where both digits are equal, the last digit one key off), half the
# stability one point off (a neighbouring key; clipped to the scale). The operator notices it on
# the page's answer and sends a correction with the right values at once.
MISTYPE_RATE = 0.05
# An invalid run (INVALID_RATE of the walks): the walk happened, but the person marks it invalid
# with one of INVALID_REASONS (drawn); the lab queues the same policy again.
INVALID_RATE = 0.03
INVALID_REASONS = (
    "the robot started off the line",
    "the robot was bumped by the cable",
    "the battery ran low during the walk",
)
# What the study counts per trial of operator time: the walk, then carrying the robot back to
# the start mark, checking it and loading the next set (an estimate, stated, not the paper's).
RESET_S = 60.0

IDLE_POLL_S = 0.5  # how often an idle operator looks at the queue again


@dataclass(frozen=True)
class Observation:
    """What the walk shows a person: physical quantities of the recording, before judging."""

    distance_m: float  # the walked displacement along the task's line (to the end or the fall)
    sway_deg: float
    stumbles: int
    near_falls: int
    fell: bool


@dataclass(frozen=True)
class Entry:
    """What the operator enters for one walk."""

    distance_m: float
    stability: float
    fell: bool
    note: str = ""


def _torso_angles(qpos: npt.NDArray[np.float64]) -> tuple[Any, Any, Any]:
    """Per frame: roll, pitch and tilt from the vertical (radians) of the floating base."""
    w, x, y, z = qpos[:, 3], qpos[:, 4], qpos[:, 5], qpos[:, 6]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    tilt = np.arccos(np.clip(1 - 2 * (x * x + y * y), -1.0, 1.0))
    return roll, pitch, tilt


def _episodes(flags: npt.NDArray[np.bool_]) -> int:
    """How many runs of consecutive True frames."""
    if not flags.size:
        return 0
    starts = flags[1:] & ~flags[:-1]
    return int(starts.sum()) + int(flags[0])


def line_direction(task: Task) -> npt.NDArray[np.float64]:
    """The unit direction of the task's line in the world frame: a line walks along +x
    (sim_worker.simulation.metrics.path_tangent_and_distance)."""
    return np.array([1.0, 0.0])


def observe(recording: Recording, task: Task) -> Observation:
    """The physical quantities a person sees: the displacement along the line, the sway, the
    stumbles and near-falls up to the fall (if any), and the fall."""
    qpos = recording.qpos
    end = len(qpos)
    if recording.fall_time_s is not None:
        end = max(1, min(end, round(recording.fall_time_s * recording.rate_hz) + 1))
    walked = qpos[:end]
    xy = walked[:, :2]
    if task.kind == "line":
        distance = float((xy[-1] - xy[0]) @ line_direction(task))
    else:  # a person measures straight from the start mark to the robot
        distance = float(np.hypot(*(xy[-1] - xy[0])))
    roll, pitch, tilt = _torso_angles(walked)
    sway = math.degrees(math.sqrt(float(np.var(roll) + np.var(pitch)))) if end > 1 else 0.0
    rate = np.hypot(np.diff(roll), np.diff(pitch)) * recording.rate_hz
    return Observation(
        distance_m=distance,
        sway_deg=sway,
        stumbles=_episodes(np.degrees(rate) > STUMBLE_DEG_PER_S),
        near_falls=_episodes(np.degrees(tilt) > NEAR_FALL_DEG),
        fell=recording.fall_time_s is not None,
    )


def stability_rule(seen: Observation, scale: RealScoring) -> float:
    """The stated rule, before the rater's noise: the top of the scale less sway, stumbles and
    near-falls as shares of the span; the minimum for a fall."""
    low, high = scale.stability_min, scale.stability_max
    if seen.fell:
        return low
    span = high - low
    taken = span * (
        SWAY_SHARE_PER_DEG * seen.sway_deg
        + STUMBLE_SHARE * seen.stumbles
        + NEAR_FALL_SHARE * seen.near_falls
    )
    return max(low, high - taken)


def on_scale(value: float, scale: RealScoring) -> float:
    """``value`` on the campaign's step (or the rater's grid) and within the scale."""
    low, high = scale.stability_min, scale.stability_max
    step = scale.stability_step or RATER_GRID_SHARE * (high - low)
    steps = math.floor((high - low) / step + 1e-9)
    k = min(max(round((value - low) / step), 0), steps)
    return round(low + k * step, 9)


def tape(distance_m: float, rng: np.random.Generator, scale: RealScoring) -> float:
    """The tape's reading: the distance plus the tape error, to the centimetre, within what the
    lab takes (a robot that walked backwards reads 0)."""
    measured = distance_m + rng.normal(0.0, TAPE_SD_M)
    cm = round(measured / TAPE_RESOLUTION_M)
    return min(max(cm, 0) * TAPE_RESOLUTION_M, scale.max_distance_m)


def judge(seen: Observation, scale: RealScoring, rng: np.random.Generator) -> Entry:
    """The operator's entry for a walk: the tape's distance, the rule's stability with the
    rater's noise, the fall. Draws: the tape error, then the rater's noise (always both, so a
    stream's later draws do not depend on a fall)."""
    distance = tape(seen.distance_m, rng, scale)
    noise = rng.normal(0.0, RATER_SD_SHARE * (scale.stability_max - scale.stability_min))
    if seen.fell:
        stability = scale.stability_min
    else:
        stability = on_scale(stability_rule(seen, scale) + noise, scale)
    return Entry(round(distance, 2), float(stability), seen.fell)


def real_fitness(entry: Entry, scale: RealScoring) -> float:
    """docs/real-robot.md's F of an entry (what the lab computes from it)."""
    return (
        scale.distance_weight_per_m * entry.distance_m
        + scale.stability_weight * entry.stability
        - scale.fall_penalty * entry.fell
    )


def mistype(entry: Entry, scale: RealScoring, rng: np.random.Generator) -> Entry:
    """The entry as mistyped: the distance's last two digits swapped, or the stability one
    point off (a neighbouring key), half and half."""
    if rng.random() < 0.5:
        digits = f"{entry.distance_m:.2f}"
        tenths, hundredths = digits[-2], digits[-1]
        if tenths != hundredths:
            typed = digits[:-2] + hundredths + tenths
        else:
            typed = digits[:-1] + str((int(hundredths) + 1) % 10)
        distance = min(float(typed), scale.max_distance_m)
        if distance != entry.distance_m:
            return Entry(distance, entry.stability, entry.fell)
    span = scale.stability_max - scale.stability_min
    point = 1.0 if span >= 2 else span / 10
    up = entry.stability + point <= scale.stability_max
    down = entry.stability - point >= scale.stability_min
    sign = 1.0 if up and (not down or rng.random() < 0.5) else -1.0
    return Entry(entry.distance_m, on_scale(entry.stability + sign * point, scale), entry.fell)


class Place(Protocol):
    """Where a trial sits in its campaign (OperatorTrialOut has these)."""

    @property
    def run_key(self) -> int: ...
    @property
    def iteration(self) -> int: ...
    @property
    def policy_index(self) -> int: ...
    @property
    def proposal(self) -> int: ...


def trial_stream(seed: int, robot: str, trial: Place) -> np.random.Generator:
    """The draws of one trial: from (seed, robot, run, iteration, policy, proposal). Two
    campaigns on one robot draw the same at the same place (paired comparisons)."""
    key = [seed, zlib.crc32(robot.encode()), trial.run_key, trial.iteration]
    return np.random.default_rng([*key, trial.policy_index, trial.proposal])


@dataclass(frozen=True)
class Plan:
    """What the operator will do with one trial, drawn before the walk."""

    walk_seed: int
    invalid_reason: str | None
    mistyped: bool
    rng: np.random.Generator = field(compare=False, repr=False)


@dataclass(frozen=True)
class Rates:
    """The mistake rates (docs/real-robot.md); a test may raise them to see every path."""

    mistype: float = MISTYPE_RATE
    invalid: float = INVALID_RATE


def plan(seed: int, robot: str, trial: Place, rates: Rates = Rates()) -> Plan:
    """The trial's draws, in a fixed order: the walk's seed, invalid, its reason, mistyped."""
    rng = trial_stream(seed, robot, trial)
    walk_seed = int(rng.integers(0, 2**31 - 1))
    invalid = rng.random() < rates.invalid
    reason = INVALID_REASONS[int(rng.integers(len(INVALID_REASONS)))]
    mistyped = rng.random() < rates.mistype
    return Plan(walk_seed, reason if invalid else None, mistyped, rng)


@dataclass(frozen=True)
class Sent:
    """One request the emulator sent and what the lab answered (the study checks the audit
    trail against these)."""

    action: Literal["score", "correct", "invalidate"]
    trial_id: int
    campaign_id: int
    iteration: int
    policy_index: int
    proposal: int
    distance_m: float | None
    stability: float | None
    fell: bool
    note: str
    effect: str
    fitness: float | None  # the trial's fitness after the answer

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def walk(
    parameters: Mapping[str, float], task: Task, profile: TwinProfile, seed: int
) -> Observation:
    """One walk on the twin, as a person sees it."""
    outcome = walk_on_twin(parameters, task, profile, seed=seed)
    return observe(outcome.recording, task)


ENTRY_NOTE = "emulated operator (twin: simulated walk)"


@dataclass(frozen=True)
class Decision:
    """What the operator saw and will enter: invalid (with its reason), or an entry as typed
    and as it should be (they differ when it is mistyped)."""

    seen: Observation
    invalid_reason: str | None
    typed: Entry | None
    right: Entry | None


class Emulator:
    """The emulated operator of one robot: ``step()`` takes the head of its queue (False when
    nothing waits), ``run(stop)`` until ``stop`` is set."""

    def __init__(self, client: Client, robot: str, seed: int, rates: Rates = Rates()) -> None:
        self.client = client
        self.robot = robot
        self.seed = seed
        self.rates = rates
        found = [q for q in client.operator_robots() if q.robot.name == robot]
        if not found:
            raise LookupError(f"no robot {robot!r} in the operator's list (retired, or unknown)")
        self.robot_id = found[0].robot.id
        self.profile = TwinProfile.model_validate(client.robot_twin(self.robot_id))
        self.sent: list[Sent] = []
        self.lock = threading.Lock()

    def _record(self, action: Any, trial: OperatorTrialOut, body: Any, answer: Any) -> None:
        is_score = isinstance(body, ScoreIn)
        with self.lock:
            self.sent.append(
                Sent(
                    action=action,
                    trial_id=trial.id,
                    campaign_id=trial.campaign_id,
                    iteration=trial.iteration,
                    policy_index=trial.policy_index,
                    proposal=trial.proposal,
                    distance_m=body.distance_m if is_score else None,
                    stability=body.stability if is_score else None,
                    fell=body.fell if is_score else False,
                    note=body.note if is_score else body.reason,
                    effect=answer.effect,
                    fitness=answer.trial.fitness,
                )
            )

    def queue(self) -> RobotQueueOut:
        return self.client.operator_queue(self.robot_id)

    def decide(self, trial: OperatorTrialOut) -> Decision:
        """Walk ``trial`` on the twin and decide what to enter, sending nothing."""
        chosen = plan(self.seed, self.robot, trial, self.rates)
        loaded = self.client.parameter_file(trial.id)
        seen = walk(loaded.parameters, loaded.task, self.profile, chosen.walk_seed)
        if chosen.invalid_reason is not None:
            return Decision(seen, chosen.invalid_reason, None, None)
        right = judge(seen, trial.scoring, chosen.rng)
        typed = mistype(right, trial.scoring, chosen.rng) if chosen.mistyped else right
        return Decision(seen, None, typed, right)

    def step(self) -> bool:
        """Take the queue's head: walk, enter (and correct a mistyped entry); False if none."""
        trial = self.queue().next_trial
        if trial is None:
            return False
        decision = self.decide(trial)
        if decision.invalid_reason is not None:
            body = InvalidIn(idempotency_key=uuid.uuid4().hex, reason=decision.invalid_reason)
            answer: SubmissionOut = self.client.invalidate(self.robot_id, trial.id, body)
            self._record("invalidate", trial, body, answer)
            return True
        typed, right = decision.typed, decision.right
        assert typed is not None and right is not None
        entry = ScoreIn(
            idempotency_key=uuid.uuid4().hex,
            distance_m=typed.distance_m,
            stability=typed.stability,
            fell=typed.fell,
            note=ENTRY_NOTE,
        )
        answer = self.client.score(self.robot_id, trial.id, entry)
        self._record("score", trial, entry, answer)
        if typed != right:
            fix = ScoreIn(
                idempotency_key=uuid.uuid4().hex,
                distance_m=right.distance_m,
                stability=right.stability,
                fell=right.fell,
                note=f"correction: typed {typed.distance_m:.2f} m, stability {typed.stability:g}",
            )
            self._record("correct", trial, fix, self.client.correct(self.robot_id, trial.id, fix))
        return True

    def run(self, stop: threading.Event, on_entry: Callable[[], None] | None = None) -> None:
        """Take the queue's head until ``stop`` is set; idle, look again every IDLE_POLL_S."""
        while not stop.is_set():
            if self.step():
                if on_entry is not None:
                    on_entry()
            else:
                stop.wait(IDLE_POLL_S)
