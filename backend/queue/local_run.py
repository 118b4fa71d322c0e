"""`stridelab campaign run --local`: a whole campaign in one command, on a temporary SQLite
database, through the same queue code as the server, with a pool of local worker processes."""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from sqlalchemy import select

from backend.db.enums import CampaignStatus, IterationStatus, Role
from backend.db.migrate import upgrade
from backend.db.models import Campaign, Iteration, Run
from backend.db.session import session_scope
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec, rewalk_count
from backend.services import auth, campaigns
from backend.services.outcome import campaign_best_set
from sim_worker.simulation.metrics import TrialMetrics
from sim_worker.worker.contract import ClaimedTrial, run_claimed

LOCAL_POLICY = queue.QueuePolicy(lease_s=24 * 3600.0, max_attempts=3, max_proposals=2)
TrialResult = tuple[TrialMetrics, bytes, tuple[str, float, int]]


def _simulate(claimed: ClaimedTrial) -> TrialResult:
    """In a worker process: run one trial; metrics, recording bytes and its metadata."""
    outcome = run_claimed(claimed)
    recording = outcome.recording
    meta = (recording.kind, recording.duration_s, recording.n_frames)
    return outcome.metrics, recording.to_bytes(), meta


def iteration_line(row: Iteration, experiments: int) -> dict[str, Any]:
    assert row.report is not None
    return {
        "run": row.run_key,
        "iteration": row.iteration,
        "x_fitness": row.x_fitness,
        "x_fitness_sd": row.x_fitness_sd,
        "best_walk_fitness": row.best_walk_fitness,
        "mean_fitness": row.mean_fitness,
        "experiments": experiments,
        "relevant": list(row.report["relevant"]),
        "values": dict(row.report["x_after"]),
    }


def start_line(root: Run, engine_state: dict[str, Any]) -> dict[str, Any]:
    """Iteration 0: the start X^0, re-walked, before any experiment."""
    initial = {p["name"]: p["initial"] for p in engine_state["spec"]["parameters"]}
    return {
        "run": root.run_key,
        "iteration": 0,
        "x_fitness": root.x0_fitness,
        "x_fitness_sd": root.x0_fitness_sd,
        "best_walk_fitness": None,
        "mean_fitness": None,
        "experiments": 0,
        "relevant": None,
        "values": initial,
    }


class LocalWorkers:
    """Local worker processes that walk the queued trials of some campaigns of a database, through
    the same queue code as the server, until none is left."""

    def __init__(self, url: str, worker_id: int, campaign_ids: list[int], workers: int) -> None:
        self.url = url
        self.worker_id = worker_id
        self.campaign_ids = campaign_ids
        self.workers = workers

    def _claim(self, limit: int) -> list[ClaimedTrial]:
        return queue.claim_now(
            self.url, LOCAL_POLICY, self.worker_id, limit, campaign_ids=self.campaign_ids
        )

    def _finish(self, claimed: ClaimedTrial, future: Future[TrialResult]) -> None:
        trial_id, lease_id = claimed.trial_id, claimed.lease_id
        with session_scope(self.url) as session:
            error = future.exception()
            if error is not None:
                queue.report_failure(session, LOCAL_POLICY, trial_id, lease_id, repr(error))
                return
            metrics, recording, meta = future.result()
            queue.submit_result(session, trial_id, lease_id, metrics, recording, meta)

    def run(self, after_each: Callable[[], None]) -> None:
        """Walk until no trial is left; ``after_each`` runs after every finished trial."""
        with ProcessPoolExecutor(self.workers) as pool:
            running: dict[Future[TrialResult], ClaimedTrial] = {}
            while True:
                for claimed in self._claim(self.workers - len(running)):
                    running[pool.submit(_simulate, claimed)] = claimed
                if not running:
                    break
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    self._finish(running.pop(future), future)
                after_each()


class LocalRun:
    """One campaign on a temporary SQLite database, walked by local worker processes."""

    def __init__(self, spec: CampaignSpec, db_dir: Path, workers: int | None = None) -> None:
        self.url = f"sqlite:///{db_dir / 'local.db'}"
        upgrade(self.url)
        with session_scope(self.url) as session:
            user = auth.create_user(session, "local", Role.scientist, None)
            campaign = campaigns.create_from_spec(session, spec, user.id)
            campaigns.start(session, campaign)
            self.campaign_id = campaign.id
            worker_id = queue.register_worker(session, user.id, "local", "local").id
        self.pool = LocalWorkers(
            self.url, worker_id, [self.campaign_id], workers or os.cpu_count() or 1
        )
        self.lines: list[dict[str, Any]] = []
        self._seen: set[int] = set()
        self._started = not spec.rewalk_count  # the start line is printed once X^0 is re-walked

    def _new_lines(self) -> list[dict[str, Any]]:
        """Lines of the iterations closed (and re-walked, if the campaign re-walks) since the
        last call, in the order they closed."""
        with session_scope(self.url) as session:
            campaign = session.get_one(Campaign, self.campaign_id)
            rewalks = rewalk_count(campaign.spec, campaign.robot_kind)
            rows = session.scalars(
                select(Iteration)
                .where(
                    Iteration.campaign_id == self.campaign_id,
                    Iteration.status == IterationStatus.closed,
                )
                .order_by(Iteration.closed_at, Iteration.id)
            )
            fresh = []
            if not self._started:
                root = session.scalar(
                    select(Run).where(Run.campaign_id == self.campaign_id, Run.parent_key.is_(None))
                )
                if root is not None and root.x0_fitness is not None:
                    self._started = True  # printed, not a line of the summary's iterations
                    fresh.append(start_line(root, dict(campaign.engine_state or {})))
            for row in rows:
                if row.id in self._seen:
                    continue
                if rewalks and row.x_fitness is None:
                    break  # its re-walks are still out: later lines wait for it
                self._seen.add(row.id)
                done = (self.lines[-1]["experiments"] if self.lines else 0) + row.n_policies
                self.lines.append(iteration_line(row, done))
                fresh.append(self.lines[-1])
            return fresh

    def run(self, on_iteration: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
        """Run to the end (or until the campaign pauses); ``on_iteration`` gets each line."""

        def report() -> None:
            for line in self._new_lines():
                on_iteration(line)

        self.pool.run(report)
        return self.summary()

    def summary(self) -> dict[str, Any]:
        with session_scope(self.url) as session:
            campaign = session.get_one(Campaign, self.campaign_id)
            engine = campaigns.load_engine(session, campaign)
            best_walk_run = session.scalars(
                select(Run)
                .where(Run.campaign_id == self.campaign_id, Run.best_walk_fitness.is_not(None))
                .order_by(Run.best_walk_fitness.desc())
            ).first()
            root = session.scalar(
                select(Run).where(Run.campaign_id == self.campaign_id, Run.parent_key.is_(None))
            )
            best = campaign_best_set(session, campaign)
            return {
                "campaign": {"id": campaign.id, "name": campaign.name},
                "algorithm": campaign.algorithm,
                "status": campaign.status,
                "status_reason": campaign.status_reason,
                "finished": campaign.status == CampaignStatus.finished and engine.finished,
                "experiments": campaign.experiments,
                "x0_fitness": root.x0_fitness if root else None,
                "x0_fitness_sd": root.x0_fitness_sd if root else None,
                "best_rule": best.rule if best else None,
                "best_fitness": best.fitness if best else None,
                "best_fitness_sd": best.fitness_sd if best else None,
                "best_run": best.run_key if best else None,
                "best_iteration": best.iteration if best else None,
                "best_values": best.parameters if best else None,
                "best_walk_fitness": campaign.best_walk_fitness,
                "best_walk_values": best_walk_run.best_walk_values if best_walk_run else None,
                "final_values": self.lines[-1]["values"] if self.lines else None,
                "iterations": self.lines,
            }
