"""`stridelab reproduce`: the paper's section 6.1 through the lab (database, queue, local worker
processes), as one study whose campaigns open in the dashboard; the report is
backend/reproduction/report.py."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from datetime import date
from pathlib import Path
from typing import Any

import yaml
from sqlalchemy import func, select

from backend.db.enums import CampaignStatus, Role
from backend.db.migrate import upgrade
from backend.db.models import Campaign, Study, Trial, User
from backend.db.session import session_scope
from backend.engine.spec import RELEVANCE_RULES, RelevanceRule
from backend.queue import leases as queue
from backend.queue.local_run import LocalWorkers
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns, studies
from sim_worker.simulation.gait import DEFAULT_PARAMETERS
from sim_worker.simulation.parameter_sets import PARAMETER_SETS

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SESSION_SEEDS = (2009, 2010, 2011, 2012, 2013)  # the 5 sessions of 6.1.1, PG and PGPR alike
# 6.1.2's four initial sets, good and bad (sim_worker/simulation/parameter_sets.py), and each
# tree's seed
SPLIT_STARTS = ("search-reference", "0X", "bad-short-steps", "bad-no-sway")
SPLIT_SEED = 2009
# PG scored by docs/fitness.md's robot-safe instead of the paper's F: the same sessions' settings
# and seeds (decided before the run: every 6.1.1 session seed, not a subset)
ROBOT_SAFE = "6.1.1 PG robot-safe"
# line 15's rules under test, each at the examples' level (docs/engine.md, fixed before the runs)
RULES: tuple[RelevanceRule, ...] = RELEVANCE_RULES
USER = "reproduce"


@dataclass(frozen=True)
class Planned:
    group: str  # "6.1.1 PG", "6.1.1 PGPR <rule>" or "6.1.2 <rule>" (group_of)
    label: str  # the session or the initial set
    spec: CampaignSpec


def group_of(section: str, rule: RelevanceRule | None = None) -> str:
    """A group of the study: "6.1.1 PG", "6.1.1 PGPR fixed", "6.1.2 null-quantile", ..."""
    return f"{section} {rule}" if rule is not None else section


def example(name: str) -> dict[str, Any]:
    loaded: dict[str, Any] = yaml.safe_load((EXAMPLES / name).read_text())
    return loaded


def plan(sessions: int, iterations: int | None, duration_s: float | None) -> list[Planned]:
    """6.1.1: ``sessions`` PG sessions from 0X, as many PG sessions scored by robot-safe and as
    many PGPR sessions under each rule; 6.1.2: split mode from the four sets under each rule. Same
    seeds throughout, so PG and each PGPR session draw the same policies until the first freeze."""

    def spec(base: dict[str, Any], **fields: Any) -> CampaignSpec:
        data = {**base, **fields}
        if iterations is not None:
            data["n_iter"] = iterations
            data.pop("N_iter", None)
        if duration_s is not None:
            data["task"] = {**data["task"], "duration_s": duration_s}
        return CampaignSpec.model_validate(data)

    pg, pgpr = example("paper-pg.yaml"), example("paper-pgpr.yaml")
    seeds = SESSION_SEEDS[:sessions]
    planned = [
        Planned("6.1.1 PG", str(seed), spec(pg, name=f"6.1.1 PG session {seed}", seed=seed))
        for seed in seeds
    ]
    safe = {**pg["weights"], "fitness": "robot-safe"}
    planned += [
        Planned(
            ROBOT_SAFE,
            str(seed),
            spec(pg, name=f"6.1.1 PG (robot-safe) session {seed}", seed=seed, weights=safe),
        )
        for seed in seeds
    ]
    for rule in RULES:
        planned += [
            Planned(
                group_of("6.1.1 PGPR", rule),
                str(seed),
                spec(pgpr, name=f"6.1.1 PGPR ({rule}) session {seed}", seed=seed, relevance=rule),
            )
            for seed in seeds
        ]
    for rule in RULES:
        for index, start in enumerate(SPLIT_STARTS, 1):
            values = PARAMETER_SETS[start]
            parameters = [
                {**p, "initial": values.get(p["name"], DEFAULT_PARAMETERS[p["name"]])}
                for p in pgpr["parameters"]
            ]
            name = f"6.1.2 split ({rule}), initial set {index} ({start})"
            fields = dict(seed=SPLIT_SEED, split=True, parameters=parameters, relevance=rule)
            planned.append(
                Planned(
                    group_of("6.1.2", rule), f"{index} ({start})", spec(pgpr, name=name, **fields)
                )
            )
    return planned


@dataclass(frozen=True)
class Reproduction:
    study_id: int
    campaign_ids: dict[str, list[tuple[str, int]]]  # group -> (label, campaign id)
    wall_s: float


def _owner(session: Any) -> int:
    user = session.scalar(select(User).where(User.username == USER))
    if user is None:
        user = auth.create_user(session, USER, Role.scientist, None)
    return int(user.id)


def run(
    url: str,
    planned: list[Planned],
    workers: int | None,
    progress: Callable[[int, int], None],
) -> Reproduction:
    """Create the study and its campaigns on ``url``, start them and walk them to the end;
    ``progress(done, total)`` after each trial (total: every policy and re-walk planned)."""
    upgrade(url)
    with session_scope(url) as session:
        owner = _owner(session)
        study = studies.create(
            session,
            f"Paper section 6.1 reproduction, {date.today().isoformat()}",
            "stridelab reproduce: 6.1.1 (PG, PG scored by robot-safe and PGPR sessions from 0X) "
            f"and 6.1.2 (split mode), PGPR under each relevance rule ({', '.join(RULES)}).",
            owner,
        )
        ids: dict[str, list[tuple[str, int]]] = {}
        for item in planned:
            campaign = campaigns.create_from_spec(session, item.spec, owner, study.id)
            campaigns.start(session, campaign)
            ids.setdefault(item.group, []).append((item.label, campaign.id))
        worker_id = queue.register_worker(session, owner, "reproduce", os.uname().nodename).id
        study_id = study.id
    every = [campaign_id for group in ids.values() for _, campaign_id in group]
    total = sum(_planned_trials(p.spec) for p in planned)

    def after_each() -> None:
        with session_scope(url) as session:
            done = session.scalar(
                select(func.count(Trial.id)).where(
                    Trial.campaign_id.in_(every), Trial.counted.is_(True)
                )
            )
        progress(int(done or 0), total)

    LocalWorkers(url, worker_id, every, workers or os.cpu_count() or 1).run(after_each)
    with session_scope(url) as session:
        unfinished = session.scalars(
            select(Campaign).where(
                Campaign.id.in_(every), Campaign.status != CampaignStatus.finished
            )
        ).all()
        if unfinished:
            names = ", ".join(f"#{c.id} {c.status} ({c.status_reason})" for c in unfinished)
            raise RuntimeError(f"campaigns did not finish: {names}")
    return load(url, study_id, planned)


def load(url: str, study_id: int, planned: list[Planned]) -> Reproduction:
    """A finished reproduction from the database (to write its report again): its campaigns
    matched to ``planned`` by name; its wall time from the study's creation to the last finish."""
    with session_scope(url) as session:
        study = session.get(Study, study_id)
        if study is None:
            raise LookupError(f"no study {study_id}")
        rows = session.scalars(select(Campaign).where(Campaign.study_id == study_id)).all()
        by_name = {c.name: c for c in rows}
        ids: dict[str, list[tuple[str, int]]] = {}
        for item in planned:
            campaign = by_name.get(item.spec.name)
            if campaign is None:
                raise LookupError(f"study {study_id} has no campaign {item.spec.name!r}")
            ids.setdefault(item.group, []).append((item.label, campaign.id))
        ends = [c.finished_at for c in rows if c.finished_at is not None]
        wall_s = (max(ends) - study.created_at).total_seconds() if ends else 0.0
    return Reproduction(study_id, ids, wall_s)


def _planned_trials(spec: CampaignSpec) -> int:
    """An upper estimate for the progress bar: PG's trials and re-walks (splits add some)."""
    learned = sum(p.learned for p in spec.complete_parameters())
    return spec.n_iter * spec.Lambda * learned + spec.rewalk_count * (spec.n_iter + 1)
