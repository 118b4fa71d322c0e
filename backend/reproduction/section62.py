"""`stridelab reproduce --section 6.2`: the paper's section 6.2 on two robot twins, through the lab.

The lab's own server (uvicorn, in this process) on the lab's database; the study is a client of
its REST API (backend/client.py): a scientist registers the twins and hands off, an emulated
operator per twin (backend/reproduction/emulated_operator.py) scores every trial through the
operator routes. The paper's four steps:

1. the best sets of a finished section 6.1 study walked on each twin, beside their simulated F
   (the transfer gap), on 6.1's own task and seeds; and on the 6.2 straight walk, judged by the
   emulated operator's rule;
2. the initial set: the one the operator judged most stable on the straight walk (the paper chose
   "by visual inspection, evaluating mostly the walk stability"), ties to the longer walk;
3. the straight walk scored from the operator's distance and stability (RealScoring);
4. PG on the parameters 6.1's PGPR kept relevant, split per leg where the twin's asymmetry shows
   in step 1; beside it, on the same twin and seed, the other choice (split or not), so the
   report says whether splitting helped.

Every walk of the study (not the lab's trials, which the operator walks) is seeded from the study
seed, the robot and its place, so the same study rerun with the same seeds gives the same tables.
"""

from __future__ import annotations

import itertools
import math
import re
import socket
import threading
import time
import zlib
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from statistics import fmean, pstdev
from typing import Any

import numpy as np
import uvicorn
from sqlalchemy import select

from backend.client import Client
from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.migrate import upgrade
from backend.db.models import User
from backend.db.session import session_scope
from backend.main import create_app
from backend.reproduction import emulated_operator as operator
from backend.schemas.campaigns import CampaignOut
from backend.schemas.robots import HandoffIn
from backend.schemas.spec import CampaignSpec, RealScoring, TaskIn
from backend.services import auth
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial
from sim_worker.simulation.twin import draw_twin, walk_on_twin

SCIENTIST = "reproduce"  # the 6.1 reproduction's owner (backend/reproduction/run.py)
OPERATOR = "emulated-operator"
SECTION_61_PREFIX = "Paper section 6.1 reproduction"  # run.py's study names


@dataclass(frozen=True)
class TwinPlan:
    name: str
    twin_seed: int
    asymmetric: bool
    iterations: int


# The paper's two robots. The paper ran 6 iterations on Nao-34 and 3 on Nao-40; here both run 6,
# so that each twin's split and unsplit campaigns have the same budget and the reports compare
# like with like. Nao-34 is drawn asymmetric (each leg apart), Nao-40 symmetric.
TWINS = (TwinPlan("Nao-34", 34, True, 6), TwinPlan("Nao-40", 40, False, 6))
DURATION_S = 20.0  # the hand-off's straight walk (section 6.2, docs/real-robot.md)
LINE_WALKS = 3  # step 1's straight walks per set and twin (and the nominal model's beside them)
REWALKS = 3  # each X^i walked again on the twin after the campaign, judged by the operator's rule
# Split per leg where the twin's asymmetry shows: the straight walks' heading at the end differs
# from the simulator's nominal model's (noise none: no unit drawn; same sets; that model itself
# turns, docs/real-robot.md) by more than ASYMMETRY_SE standard errors of
# the mean difference and by at least ASYMMETRY_MIN_DEG: a person sees that against a taped line
# (a steady turn of 5 deg over a 2 m walk ends about 9 cm off it, 2 m x sin(5 deg) / 2).
# The parameters split are the learned ones that set one leg's stride (SPLIT_CANDIDATES); where
# none of them is learned, X_tot is split and learned on both sides.
ASYMMETRY_SE = 2.0
ASYMMETRY_MIN_DEG = 5.0
SPLIT_CANDIDATES = ("X_tot", "Z_sw")
# The parameters learned: those 6.1's PGPR sessions (not split mode) kept relevant at their last
# iteration, in at least half of the sessions; the union where no parameter reaches half.
RELEVANT_SHARE = 0.5


class NoSource(LookupError):
    """No finished section 6.1 study to start from (the message says what to do)."""


# -- the lab, served here ----------------------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@contextmanager
def served(settings: Settings) -> Iterator[str]:
    """The lab's server on a free local port, in a thread, until the block ends; its URL."""
    port = _free_port()
    config = uvicorn.Config(
        create_app(settings), host="127.0.0.1", port=port, access_log=False, log_level="warning"
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, name="section62-server", daemon=True)
    thread.start()
    while not server.started:
        if not thread.is_alive():
            raise RuntimeError("the lab's server did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join()


def _token(url: str, username: str, role: Role) -> str:
    """An API token of ``username`` (made with ``role`` if new): the lab's administration, as
    `stridelab token create` does it."""
    with session_scope(url) as session:
        user = session.scalar(select(User).where(User.username == username))
        if user is None:
            user = auth.create_user(session, username, role, None)
        return auth.issue_token(session, user, "section 6.2", TokenKind.api).token


# -- the source: a finished section 6.1 study --------------------------------------------------


@dataclass(frozen=True)
class BestSet:
    group: str
    campaign_id: int
    campaign_name: str
    sim_f: float
    fitness: str
    values: dict[str, float]
    rewalk_seeds: list[int]
    spec: dict[str, Any]  # the source's spec (JSON)

    def task(self) -> Task:
        return CampaignSpec.model_validate(self.spec).task

    def weights(self) -> FitnessWeights:
        return FitnessWeights(**CampaignSpec.model_validate(self.spec).weights.model_dump())


def group_of(name: str) -> str:
    """A 6.1 campaign's group: its name less the session or the initial set."""
    return re.sub(r"( session \d+|, initial set .*)$", "", name)


def find_source(client: Client, study_id: int | None) -> int:
    """``study_id``, or the newest study named as section 6.1's whose campaigns all finished."""
    if study_id is not None:
        study = client.study(study_id)
        if not any(c.status == "finished" and c.robot_kind == "simulated" for c in study.campaigns):
            raise NoSource(f"study {study_id} has no finished simulated campaign")
        return study_id
    for listed in client.studies():  # newest first
        if not listed.name.startswith(SECTION_61_PREFIX) or not listed.campaign_ids:
            continue
        study = client.study(listed.id)
        if all(c.status == "finished" for c in study.campaigns):
            return listed.id
    raise NoSource(
        "no finished section 6.1 study in the lab's database: run `stridelab reproduce` first "
        "(section 6.1), or name a study of finished simulated campaigns with --source ID"
    )


def best_sets(client: Client, study_id: int) -> list[BestSet]:
    """Per group of the study, its campaign with the best re-walked set."""
    chosen: dict[str, CampaignOut] = {}
    for c in client.study(study_id).campaigns:
        if c.status != "finished" or c.robot_kind != "simulated" or c.best_fitness is None:
            continue
        group = group_of(c.name)
        if group not in chosen or c.best_fitness > (chosen[group].best_fitness or -math.inf):
            chosen[group] = c
    out = []
    for group, c in sorted(chosen.items()):
        assert c.best_values is not None and c.best_fitness is not None
        rewalks = client.trials_out(
            c.id, purpose="rewalk", run_key=c.best_run, iteration=c.best_iteration
        )
        out.append(
            BestSet(
                group=group,
                campaign_id=c.id,
                campaign_name=c.name,
                sim_f=c.best_fitness,
                fitness=c.spec.weights.fitness,
                values=dict(c.best_values),
                rewalk_seeds=sorted(t.seed for t in rewalks),
                spec=c.spec.model_dump(mode="json"),
            )
        )
    if not out:
        raise NoSource(f"study {study_id} has no finished simulated campaign with a best set")
    return out


def relevant_parameters(client: Client, study_id: int) -> tuple[list[str], dict[str, int], int]:
    """(learned, how many PGPR sessions kept each relevant, sessions): RELEVANT_SHARE's rule."""
    counts: dict[str, int] = {}
    sessions = 0
    for c in client.study(study_id).campaigns:
        if c.algorithm != "pgpr" or c.spec.split or c.status != "finished":
            continue
        closed = [i for i in client.iterations_out(c.id) if i.run_key == 0 and i.report is not None]
        if not closed:
            continue
        last = max(closed, key=lambda i: i.iteration)
        assert last.report is not None
        sessions += 1
        for name in last.report.relevant:
            counts[name] = counts.get(name, 0) + 1
    if not sessions:
        raise NoSource(f"study {study_id} has no finished PGPR campaign (not split mode)")
    kept = sorted(j for j, n in counts.items() if n >= RELEVANT_SHARE * sessions)
    return kept or sorted(counts), counts, sessions


# -- step 1: the best sets on each twin --------------------------------------------------------


def _seed(*parts: object) -> int:
    key = [zlib.crc32(str(p).encode()) for p in parts]
    return int(np.random.default_rng(key).integers(0, 2**31 - 1))


@dataclass(frozen=True)
class _Walk:
    values: dict[str, float]
    task: dict[str, Any]
    twin: tuple[int, bool] | None  # (seed, asymmetric); None: the plain simulator
    seed: int
    weights: dict[str, Any]
    judge_seed: int | None  # judged by the operator's rule with this stream
    scale: dict[str, Any]


@dataclass(frozen=True)
class Walked:
    fitness: float  # the walk's simulated F under its weights
    turned_rad: float
    fell: bool
    entry: operator.Entry | None
    operator_f: float | None


def _walk(w: _Walk) -> Walked:
    task = Task.model_validate(w.task)
    weights = FitnessWeights(**w.weights)
    if w.twin is None:
        outcome = run_trial(w.values, task, seed=w.seed, weights=weights)
    else:
        profile = draw_twin(w.twin[0], asymmetric=w.twin[1])
        outcome = walk_on_twin(w.values, task, profile, seed=w.seed, weights=weights)
    entry = operator_f = None
    if w.judge_seed is not None:
        scale = RealScoring.model_validate(w.scale)
        seen = operator.observe(outcome.recording, task)
        entry = operator.judge(seen, scale, np.random.default_rng(w.judge_seed))
        operator_f = operator.real_fitness(entry, scale)
    m = outcome.metrics
    return Walked(m.fitness, m.turned_rad, m.fell, entry, operator_f)


def walk_all(walks: Sequence[_Walk], workers: int) -> list[Walked]:
    if workers <= 1:
        return [_walk(w) for w in walks]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(_walk, walks, chunksize=1))


@dataclass
class SetOnTwin:
    group: str
    sim_f: float
    twin_f: float
    twin_falls: int
    walks: int
    line_stability: float
    line_distance_m: float
    line_operator_f: float
    line_falls: int
    heading_twin_rad: float
    heading_sim_rad: float


@dataclass
class Asymmetry:
    mean_rad: (
        float  # twin's end heading less the nominal model's (noise none), mean over step 1's walks
    )
    se_rad: float
    walks: int
    shows: bool


def gap_walks(
    sets: Sequence[BestSet],
    plans: Sequence[TwinPlan],
    line: Task,
    scale: RealScoring,
    seed: int,
    workers: int,
) -> dict[str, tuple[list[SetOnTwin], Asymmetry]]:
    plain = FitnessWeights().model_dump()
    walks: list[_Walk] = []
    layout: list[tuple[str, str, str, int]] = []  # (twin, group, kind, k)
    for t in plans:
        twin = (t.twin_seed, t.asymmetric)
        for s in sets:
            seeds = s.rewalk_seeds or [_seed(seed, s.group, "sim", k) for k in range(REWALKS)]
            weights = s.weights().model_dump()
            for k, walk_seed in enumerate(seeds):
                walks.append(
                    _Walk(s.values, s.task().model_dump(), twin, walk_seed, weights, None, {})
                )
                layout.append((t.name, s.group, "gap", k))
            for k in range(LINE_WALKS):
                walk_seed = _seed(seed, s.group, "line", k)
                judge = _seed(seed, t.name, s.group, "judge", k)
                for where, kind in ((twin, "line"), (None, "line-sim")):
                    # the reference: the simulator's nominal model (no unit drawn: noise none)
                    task = line if where is not None else line.model_copy(update={"noise": "none"})
                    walks.append(
                        _Walk(
                            s.values,
                            task.model_dump(),
                            where,
                            walk_seed,
                            plain,
                            judge if where is not None else None,
                            scale.model_dump(),
                        )
                    )
                    layout.append((t.name, s.group, kind, k))
    done = walk_all(walks, workers)
    out: dict[str, tuple[list[SetOnTwin], Asymmetry]] = {}
    for t in plans:
        rows, diffs = [], []
        for s in sets:
            got: dict[str, list[Walked]] = {"gap": [], "line": [], "line-sim": []}
            for (robot, group, kind, _), w in zip(layout, done, strict=True):
                if robot == t.name and group == s.group:
                    got[kind].append(w)
            line_entries = [w for w in got["line"] if w.entry is not None]
            diffs += [
                a.turned_rad - b.turned_rad
                for a, b in zip(got["line"], got["line-sim"], strict=True)
            ]
            rows.append(
                SetOnTwin(
                    group=s.group,
                    sim_f=s.sim_f,
                    twin_f=fmean(w.fitness for w in got["gap"]),
                    twin_falls=sum(w.fell for w in got["gap"]),
                    walks=len(got["gap"]),
                    line_stability=fmean(w.entry.stability for w in line_entries if w.entry),
                    line_distance_m=fmean(w.entry.distance_m for w in line_entries if w.entry),
                    line_operator_f=fmean(w.operator_f or 0.0 for w in line_entries),
                    line_falls=sum(w.fell for w in got["line"]),
                    heading_twin_rad=fmean(w.turned_rad for w in got["line"]),
                    heading_sim_rad=fmean(w.turned_rad for w in got["line-sim"]),
                )
            )
        mean = fmean(diffs)
        se = pstdev(diffs) / math.sqrt(len(diffs)) if len(diffs) > 1 else math.inf
        shows = abs(mean) > ASYMMETRY_SE * se and abs(mean) >= math.radians(ASYMMETRY_MIN_DEG)
        out[t.name] = (rows, Asymmetry(mean, se, len(diffs), shows))
    return out


def initial_set(rows: Sequence[SetOnTwin]) -> SetOnTwin:
    """Step 2's rule: the most stable on the straight walk as judged, then the longer walk."""
    return max(rows, key=lambda r: (r.line_stability, r.line_distance_m, r.group))


# -- steps 3 and 4: PG on each twin, scored by the emulated operator --------------------------


@dataclass
class Arm:
    """One PG campaign on a twin: split per leg or not."""

    robot: str
    split: list[str]
    main: bool  # the rule's choice (the other is the control)
    campaign_id: int
    name: str
    learned: list[str]
    curve: list[dict[str, Any]] = field(default_factory=list)  # per iteration
    start: dict[str, float] = field(default_factory=dict)
    final: dict[str, float] = field(default_factory=dict)
    trials_walked: int = 0


def _split_choice(learned: Sequence[str]) -> list[str]:
    chosen = [j for j in SPLIT_CANDIDATES if j in learned]
    return chosen or ["X_tot"]


def _run_arms(
    url: str,
    scientist: Client,
    operator_token: str,
    arms: list[Arm],
    seed: int,
    progress: Callable[[str], None],
) -> dict[str, list[operator.Sent]]:
    """Start every arm's campaign, run one emulated operator per robot until all finished."""
    robots = sorted({a.robot for a in arms})
    emulators = {r: operator.Emulator(Client(url, operator_token), r, seed) for r in robots}
    stop = threading.Event()
    errors: list[BaseException] = []

    def work(e: operator.Emulator) -> None:
        try:
            e.run(stop)
        except BaseException as error:  # the study stops and says why
            errors.append(error)
            stop.set()

    threads = [threading.Thread(target=work, args=(e,), daemon=True) for e in emulators.values()]
    for arm in arms:
        scientist.control(arm.campaign_id, "start")
    for thread in threads:
        thread.start()
    said = ""
    try:
        while not stop.is_set():
            states = {a.campaign_id: scientist.campaign_out(a.campaign_id) for a in arms}
            stuck = [c for c in states.values() if c.status in ("paused", "failed", "cancelled")]
            if stuck:
                why = ", ".join(f"#{c.id} {c.status} ({c.status_reason})" for c in stuck)
                raise RuntimeError(f"a 6.2 campaign stopped: {why}")
            if all(c.status == "finished" for c in states.values()):
                break
            line = ", ".join(f"#{c.id} {c.iteration}/{c.n_iter}" for c in states.values())
            if line != said:
                progress(f"iterations closed: {line}")
                said = line
            stop.wait(1.0)
    finally:
        stop.set()
        for thread in threads:
            thread.join()
        for e in emulators.values():
            e.client.close()
    if errors:
        raise RuntimeError(f"the emulated operator failed: {errors[0]!r}") from errors[0]
    return {r: e.sent for r, e in emulators.items()}


def _rewalk_curve(
    arms: Sequence[Arm],
    plans: dict[str, TwinPlan],
    line: Task,
    scale: RealScoring,
    seed: int,
    workers: int,
) -> None:
    """Each X^i of each arm walked REWALKS times on its twin, judged by the operator's rule."""
    plain = FitnessWeights().model_dump()
    walks, where = [], []
    for a, arm in enumerate(arms):
        t = plans[arm.robot]
        for point in arm.curve:
            for k in range(REWALKS):
                walks.append(
                    _Walk(
                        point["x"],
                        line.model_dump(),
                        (t.twin_seed, t.asymmetric),
                        _seed(seed, arm.robot, "rewalk", point["iteration"], k),
                        plain,
                        _seed(seed, arm.robot, "rewalk-judge", point["iteration"], k),
                        scale.model_dump(),
                    )
                )
                where.append((a, point["iteration"]))
    done = walk_all(walks, workers)
    for a, arm in enumerate(arms):
        for point in arm.curve:
            got = [
                w
                for (i, it), w in zip(where, done, strict=True)
                if i == a and it == point["iteration"]
            ]
            point["rewalked_f"] = fmean(w.operator_f or 0.0 for w in got)
            point["rewalked_falls"] = sum(w.fell for w in got)


def _curve(client: Client, arm: Arm, spec: CampaignSpec) -> None:
    start = {p.name: p.initial for p in spec.complete_parameters() if p.initial is not None}
    iterations = sorted(
        (i for i in client.iterations_out(arm.campaign_id) if i.run_key == 0),
        key=lambda i: i.iteration,
    )
    trials = client.trials_out(arm.campaign_id, purpose="policy")
    arm.start = dict(start)
    arm.curve = [{"iteration": 0, "x": dict(start), "best_policy_f": None, "mean_f": None}]
    x = dict(start)
    for it in iterations:
        if it.report is None:
            continue
        scored = [
            t.fitness
            for t in trials
            if t.iteration == it.iteration and t.counted and t.fitness is not None
        ]
        x = {**x, **it.report.x_after}
        arm.curve.append(
            {
                "iteration": it.iteration,
                "x": dict(x),
                "best_policy_f": max(scored) if scored else None,
                "mean_f": it.mean_fitness,
            }
        )
    arm.final = dict(x)


# -- the audit -----------------------------------------------------------------------------------


@dataclass
class Audit:
    robot: str
    sent: int
    in_trail: int
    matched: int
    lost: int  # sent, not in the trail
    extra: int  # in the trail, not sent (counted twice or unknown)
    applied_per_trial_ok: (
        bool  # each told trial: exactly one applied entry, its fitness the trial's
    )
    engine_mean_ok: bool  # each iteration's mean F = the mean of its applied entries
    scores: int
    corrections: int
    corrections_applied: int
    corrections_recorded_only: int
    invalid: int
    correction_rows: list[dict[str, Any]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


def audit(client: Client, robot: str, sent: Sequence[operator.Sent], arms: Sequence[Arm]) -> Audit:
    """The audit trail and the engine's history against what the operator sent."""
    mine = [a for a in arms if a.robot == robot]
    trail: dict[int, list[Any]] = {}
    problems: list[str] = []
    place: dict[int, tuple[str, int, int]] = {}
    for arm in mine:
        trials = client.trials_out(arm.campaign_id, purpose="policy")
        applied_by_iteration: dict[int, list[float]] = {}
        for t in trials:
            rows = client.trial_scores(t.id)
            if rows:
                trail[t.id] = rows
                place[t.id] = (arm.name, t.iteration, t.policy_index)
            applied = [r for r in rows if r.applied]
            if t.counted:
                if len(applied) != 1 or applied[0].fitness != t.fitness:
                    problems.append(
                        f"trial {t.id}: {len(applied)} applied entries, fitness {t.fitness}"
                    )
                else:
                    applied_by_iteration.setdefault(t.iteration, []).append(
                        applied[0].fitness or 0.0
                    )
        for it in client.iterations_out(arm.campaign_id):
            if it.report is None or it.mean_fitness is None:
                continue
            values = applied_by_iteration.get(it.iteration, [])
            if not values or abs(fmean(values) - it.mean_fitness) > 1e-9 * max(
                1.0, abs(it.mean_fitness)
            ):
                problems.append(
                    f"campaign {arm.campaign_id} iteration {it.iteration}: mean F "
                    f"{it.mean_fitness} against the entries' {values}"
                )
    unmatched = {tid: list(rows) for tid, rows in trail.items()}
    matched = lost = 0
    for s in sent:
        rows = unmatched.get(s.trial_id, [])
        hit = next(
            (
                r
                for r in rows
                if r.invalid == (s.action == "invalidate")
                and r.note == s.note
                and (
                    s.action == "invalidate"
                    or (
                        r.distance_m == s.distance_m
                        and r.stability == s.stability
                        and r.fell == s.fell
                    )
                )
            ),
            None,
        )
        if hit is None:
            lost += 1
        else:
            rows.remove(hit)
            matched += 1
    extra = sum(len(rows) for rows in unmatched.values())
    # what the trail itself says: per trial, its first entry, then its corrections
    correction_rows: list[dict[str, Any]] = []
    first_entries = invalid = 0
    for tid, rows in sorted(trail.items()):
        entries = [r for r in sorted(rows, key=lambda r: r.id) if not r.invalid]
        invalid += len(rows) - len(entries)
        first_entries += bool(entries)
        for before, after in itertools.pairwise(entries):
            name, iteration, policy = place[tid]
            correction_rows.append(
                {
                    "campaign": name,
                    "iteration": iteration,
                    "policy": policy,
                    "operator": after.operator,
                    "typed": [before.distance_m, before.stability, before.fell],
                    "corrected": [after.distance_m, after.stability, after.fell],
                    "effect": "corrected" if after.applied else "recorded_only",
                }
            )
    return Audit(
        robot=robot,
        sent=len(sent),
        in_trail=sum(len(r) for r in trail.values()),
        matched=matched,
        lost=lost,
        extra=extra,
        applied_per_trial_ok=not any(p.startswith("trial") for p in problems),
        engine_mean_ok=not any(p.startswith("campaign") for p in problems),
        problems=problems,
        scores=first_entries,
        corrections=len(correction_rows),
        corrections_applied=sum(c["effect"] == "corrected" for c in correction_rows),
        corrections_recorded_only=sum(c["effect"] == "recorded_only" for c in correction_rows),
        invalid=invalid,
        correction_rows=correction_rows,
    )


# -- the whole study -----------------------------------------------------------------------------


@dataclass
class Study62:
    """Everything the report shows (JSON: ``asdict``)."""

    command: str
    source_study_id: int
    study_id: int
    seed: int
    duration_s: float
    iterations: dict[str, int]
    reset_s: float
    rules: dict[str, Any]
    sets: list[dict[str, Any]]
    learned: list[str]
    relevant_counts: dict[str, int]
    pgpr_sessions: int
    twins: dict[str, dict[str, Any]]  # per robot: gap rows, asymmetry, initial set, split decision
    arms: list[dict[str, Any]]
    audits: list[dict[str, Any]]
    entries: dict[str, list[dict[str, Any]]]

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def rules() -> dict[str, Any]:
    """The emulated operator's and the study's stated rules (docs/real-robot.md)."""
    names = [
        "TAPE_RESOLUTION_M",
        "TAPE_SD_M",
        "SWAY_SHARE_PER_DEG",
        "NEAR_FALL_DEG",
        "NEAR_FALL_SHARE",
        "STUMBLE_DEG_PER_S",
        "STUMBLE_SHARE",
        "RATER_SD_SHARE",
        "RATER_GRID_SHARE",
        "MISTYPE_RATE",
        "INVALID_RATE",
        "RESET_S",
    ]
    out: dict[str, Any] = {n: getattr(operator, n) for n in names}
    out.update(
        LINE_WALKS=LINE_WALKS,
        REWALKS=REWALKS,
        ASYMMETRY_SE=ASYMMETRY_SE,
        ASYMMETRY_MIN_DEG=ASYMMETRY_MIN_DEG,
        SPLIT_CANDIDATES=list(SPLIT_CANDIDATES),
        RELEVANT_SHARE=RELEVANT_SHARE,
    )
    return out


def run(
    settings: Settings,
    *,
    source: int | None,
    seed: int,
    iterations: int | None,
    duration_s: float | None,
    workers: int,
    command: str,
    progress: Callable[[str], None] = lambda _: None,
    plans: Sequence[TwinPlan] = TWINS,
) -> Study62:
    url = settings.database_url
    upgrade(url)
    science, emulated = _token(url, SCIENTIST, Role.scientist), _token(url, OPERATOR, Role.operator)
    plans = [TwinPlan(t.name, t.twin_seed, t.asymmetric, iterations or t.iterations) for t in plans]
    duration = duration_s or DURATION_S
    line = TaskIn(kind="line", duration_s=duration)
    scale = RealScoring()
    with served(settings) as lab, Client(lab, science) as client:
        source_id = find_source(client, source)
        sets = best_sets(client, source_id)
        learned, counts, sessions = relevant_parameters(client, source_id)
        progress(f"step 1: {len(sets)} best sets of study {source_id} on {len(plans)} twins")
        gaps = gap_walks(sets, plans, line, scale, seed, workers)
        by_group = {s.group: s for s in sets}
        known = {r["name"]: r for r in client.robots()}
        study = client.create_study(
            f"Paper section 6.2 on twins, from study {source_id} (seed {seed})",
            "stridelab reproduce --section 6.2: PG on robot twins, scored by the emulated "
            "operator. A twin's results are simulated.",
        )
        twins: dict[str, dict[str, Any]] = {}
        arms: list[Arm] = []
        for t in plans:
            if t.name not in known:
                client.create_robot(
                    {
                        "name": t.name,
                        "notes": "a twin: its results are simulated",
                        "twin": {"seed": t.twin_seed, "asymmetric": t.asymmetric},
                    }
                )
            elif not known[t.name].get("twin"):
                raise RuntimeError(f"robot {t.name} exists and is not a twin")
            robot_id = next(r["id"] for r in client.robots() if r["name"] == t.name)
            rows, asym = gaps[t.name]
            start = initial_set(rows)
            split = _split_choice(learned)
            twins[t.name] = {
                "twin_seed": t.twin_seed,
                "asymmetric": t.asymmetric,
                "gap": [asdict(r) for r in rows],
                "asymmetry": asdict(asym),
                "initial": start.group,
                "initial_campaign_id": by_group[start.group].campaign_id,
                "split_rule": split if asym.shows else [],
            }
            learn = sorted(set(learned) | set(split))
            for arm_split in (split if asym.shows else [], [] if asym.shows else split):
                main = arm_split == (split if asym.shows else [])
                label = f"split {', '.join(arm_split)}" if arm_split else "no split"
                name = f"6.2 {t.name}: PG, {label} ({'rule' if main else 'control'})"
                body = HandoffIn(
                    source_campaign_id=by_group[start.group].campaign_id,
                    name=name,
                    learn=learn,
                    split=arm_split,
                    n_iter=t.iterations,
                    task=line,
                    real=scale,
                    seed=seed,
                    start=False,
                )
                made = client.hand_off(robot_id, body)
                client.patch_campaign(made.id, study_id=study.id)
                arms.append(Arm(t.name, arm_split, main, made.id, name, learn))
        progress("steps 3-4: PG on the twins, scored by the emulated operator")
        sent = _run_arms(lab, client, emulated, arms, seed, progress)
        for arm in arms:
            spec = client.campaign_out(arm.campaign_id).spec
            _curve(client, arm, spec)
            arm.trials_walked = sum(
                s.campaign_id == arm.campaign_id and s.action != "correct" for s in sent[arm.robot]
            )
        _rewalk_curve(arms, {t.name: t for t in plans}, line, scale, seed, workers)
        audits = [audit(client, r, sent[r], arms) for r in sorted(sent)]
    return Study62(
        command=command,
        source_study_id=source_id,
        study_id=study.id,
        seed=seed,
        duration_s=duration,
        iterations={t.name: t.iterations for t in plans},
        reset_s=operator.RESET_S,
        rules=rules(),
        sets=[
            {"group": s.group, "campaign": s.campaign_name, "sim_f": s.sim_f, "fitness": s.fitness}
            for s in sets
        ],
        learned=learned,
        relevant_counts=counts,
        pgpr_sessions=sessions,
        twins=twins,
        arms=[asdict(a) for a in arms],
        audits=[asdict(a) for a in audits],
        entries={r: [s.to_json() for s in rows] for r, rows in sent.items()},
    )
