"""Fitnesses are recorded once (SQLite and PostgreSQL): a result that closes no iteration writes
its trial and the campaign's counters, never the engine's state; the state saved when an
iteration closes has the same shape at the first close as at the last (nothing in it grows with
the iterations); and the engine the services load mid-iteration (the snapshot, then the open
iteration's counted trials told again) is the engine of an uninterrupted run.
bench/result_write_cost.py measures the same over 100 iterations (docs/benchmarks.md)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from sqlalchemy import event

from backend.db.models import Campaign
from backend.db.session import engine_for, session_scope
from backend.engine import Engine
from backend.queue import leases as queue
from backend.services import campaigns
from server.support import walked


def fitness(values: dict[str, float]) -> float:
    """An analytic fitness of the parameter set (no simulation)."""
    return 3.0 - ((values["X_tot"] - 0.06) / 0.01) ** 2 - ((values["Z_sw"] - 0.03) / 0.01) ** 2


def bound_bytes(params: Any) -> int:
    """Bytes of the values an INSERT / UPDATE binds (text as UTF-8, JSON as its text)."""
    rows = params if isinstance(params, list) else [params]
    total = 0
    for row in rows:
        for value in row.values() if isinstance(row, dict) else (row or ()):
            if hasattr(value, "obj"):  # psycopg's Json wrapper
                value = json.dumps(value.obj)
            if isinstance(value, str):
                total += len(value.encode())
            elif isinstance(value, bytes | memoryview):
                total += len(value)
            elif value is not None:
                total += 8
    return total


@contextmanager
def campaign_row_writes(url: str) -> Iterator[list[int]]:
    """The bytes each INSERT / UPDATE of the campaigns table binds, appended as they run."""
    writes: list[int] = []

    def seen(_conn: Any, _cursor: Any, statement: str, params: Any, *_: Any) -> None:
        words = statement.split(None, 3)
        table = words[2] if words[0] == "INSERT" else words[1] if words[0] == "UPDATE" else ""
        if table.strip('"') == "campaigns":
            writes.append(bound_bytes(params))

    engine = engine_for(url)
    event.listen(engine, "before_cursor_execute", seen)
    try:
        yield writes
    finally:
        event.remove(engine, "before_cursor_execute", seen)


def leaves(state: Any) -> int:
    """The number of plain values in a JSON document."""
    if isinstance(state, dict):
        return sum(leaves(v) for v in state.values())
    if isinstance(state, list):
        return sum(leaves(v) for v in state)
    return 1


def test_a_result_writes_no_state_and_the_snapshot_does_not_grow(
    settings: Any, started_campaign: Any, policy: queue.QueuePolicy, worker_id: int
) -> None:
    url, n_iter = settings.database_url, 12
    campaign_id = started_campaign(n_iter=n_iter)  # PG, p = 4, the null-quantile rule
    with session_scope(url) as session:
        stored = session.get_one(Campaign, campaign_id).engine_state
        assert stored is not None
        twin = Engine.restore(stored)  # the same engine, told in memory, never stored
    open_writes: list[int] = []  # bytes to the campaign row of each result that closes nothing
    snapshots: list[dict[str, Any]] = []
    while True:
        with session_scope(url) as session:
            claimed = queue.claim(session, policy, worker_id, 1, campaign_ids=[campaign_id])
            if not claimed:
                break
            (lease,) = claimed
            metrics = walked(fitness(lease.values))
            with campaign_row_writes(url) as writes:
                trial = queue.submit_result(
                    session, lease.trial_id, lease.lease_id, metrics, None, None
                )
                session.flush()
            twin.tell(trial.run_key, trial.iteration, trial.policy_index, fitness(lease.values))
            closed = twin.step()
            campaign = session.get_one(Campaign, campaign_id)
            if closed:
                assert campaign.engine_state == twin.state()
                snapshots.append(twin.state())
            else:
                open_writes.append(sum(writes))
            assert campaigns.load_engine(session, campaign).state() == twin.state()
    assert len(snapshots) == n_iter and twin.finished
    # a result that closes nothing binds three numbers at most: experiments, the best walk (when
    # it beat it) and the row's id
    assert len(open_writes) == n_iter * 3 and max(open_writes) <= 3 * 8
    assert {leaves(s) for s in snapshots} == {leaves(snapshots[0])}


def test_the_loaded_engine_of_a_split_tree_is_the_uninterrupted_one(
    settings: Any, started_campaign: Any, policy: queue.QueuePolicy, worker_id: int
) -> None:
    """With several runs, one closes while another is mid-iteration: the snapshot then holds a
    part of the other's fitnesses, and telling them again from the trials is a no-op."""
    url = settings.database_url
    split = {"algorithm": "pgpr", "split": True, "relevance": "fixed", "T_r": 10.0}
    campaign_id = started_campaign(n_iter=5, PR_start=2, **split)  # every R fails at i = 2
    with session_scope(url) as session:
        stored = session.get_one(Campaign, campaign_id).engine_state
        assert stored is not None
        twin = Engine.restore(stored)
    partial_snapshots = 0
    while True:
        with session_scope(url) as session:
            leases = queue.claim(session, policy, worker_id, 50, campaign_ids=[campaign_id])
        if not leases:
            break
        # the runs' results interleaved: run 1 (p = 2) closes while run 0 (p = 4) is half told
        for lease in sorted(leases, key=lambda held: (held.policy_index, held.run_key)):
            with session_scope(url) as session:
                metrics = walked(fitness(lease.values))
                trial = queue.submit_result(
                    session, lease.trial_id, lease.lease_id, metrics, None, None
                )
                twin.tell(trial.run_key, trial.iteration, trial.policy_index, metrics.fitness)
                if twin.step():
                    snapshot = twin.state()
                    partial_snapshots += any(run["told"] for run in snapshot["runs"])
                campaign = session.get_one(Campaign, campaign_id)
                assert campaign.engine_state is not None
                assert campaigns.load_engine(session, campaign).state() == twin.state()
    assert twin.finished and len(twin.runs) == 2 and partial_snapshots > 0
