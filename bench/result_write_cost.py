"""The write cost of one result: a PG campaign of 100 iterations on the paper's 8 learned
parameters (p = 16 results an iteration, the `null-quantile` relevance rule at its 200 draws)
taken in, result by result, through the real queue and campaign services (`queue.claim`, then
`queue.submit_result` in its own transaction, as the server does) with a cheap analytic fitness
instead of a walk, on SQLite and on a throwaway PostgreSQL database.

Per result it records the bytes the result's transaction sends to the `campaigns` row (the
bound values of its UPDATEs: the counters, and the engine's snapshot when an iteration closes),
the bytes it sends to every table, and the wall time of the transaction; it prints their means
over the first and the last 10 iterations and the last-to-first ratios.

    .venv/bin/python bench/result_write_cost.py --json
"""

from __future__ import annotations

import argparse
import json
import secrets
import statistics
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench_common import machine, report, throwaway_pg_database, unwalked_metrics
from sqlalchemy import event

from backend.db.enums import Role
from backend.db.migrate import upgrade
from backend.db.session import engine_for, session_scope
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns

POLICY = queue.QueuePolicy(lease_s=3600.0, max_attempts=3, max_proposals=3)
WINDOW = 10  # iterations at each end


def fitness(values: dict[str, float]) -> float:
    """A smooth analytic fitness of the parameter set (no simulation): a bowl."""
    return 3.0 - sum((v - 0.01 * i) ** 2 for i, (_, v) in enumerate(sorted(values.items())))


def size(value: Any) -> int:
    """Bytes of one bound value as sent (text as UTF-8; a number, a date: 8)."""
    if value is None:
        return 0
    if hasattr(value, "obj"):  # psycopg's Json wrapper, as PostgreSQL's JSON columns bind
        return len(json.dumps(value.obj).encode())
    if isinstance(value, str):
        return len(value.encode())
    if isinstance(value, bytes | bytearray | memoryview):
        return len(value)
    return 8


class WriteMeter:
    """The bytes of the bound values of every INSERT / UPDATE a database engine sends."""

    def __init__(self) -> None:
        self.campaign_bytes = 0
        self.all_bytes = 0

    def __call__(self, _conn: Any, _cursor: Any, statement: str, params: Any, *_: Any) -> None:
        words = statement.lstrip().split(None, 3)
        if not words or words[0].upper() not in ("INSERT", "UPDATE"):
            return
        table = words[2] if words[0].upper() == "INSERT" else words[1]
        rows = params if isinstance(params, list) else [params]
        sent = sum(
            size(v)
            for row in rows
            for v in (row.values() if isinstance(row, dict) else (row or ()))
        )
        self.all_bytes += sent
        if table.strip('"') == "campaigns":
            self.campaign_bytes += sent

    @contextmanager
    def watching(self, url: str) -> Iterator[None]:
        engine = engine_for(url)
        event.listen(engine, "before_cursor_execute", self)
        try:
            yield
        finally:
            event.remove(engine, "before_cursor_execute", self)


def campaign(url: str, n_iter: int) -> tuple[int, int]:
    """A running PG campaign of the paper's parameters; its id and a worker's."""
    upgrade(url)
    with session_scope(url) as session:
        user = auth.create_user(session, f"bench-{secrets.token_hex(3)}", Role.scientist, None)
        worker = auth.create_user(session, f"bench-w-{secrets.token_hex(3)}", Role.worker, None)
        worker_id = queue.register_worker(session, worker.id, "bench", "bench").id
        spec = CampaignSpec.model_validate(
            {"name": "write cost", "algorithm": "pg", "n_iter": n_iter, "rewalks": 0, "seed": 3}
        )
        made = campaigns.create_from_spec(session, spec, user.id)
        campaigns.start(session, made)
        return made.id, worker_id


def run(url: str, n_iter: int) -> dict[str, Any]:
    campaign_id, worker_id = campaign(url, n_iter)
    per_iteration: dict[int, list[tuple[int, int, float]]] = {}
    meter = WriteMeter()
    with meter.watching(url):
        while True:
            with session_scope(url) as session:
                claimed = queue.claim(session, POLICY, worker_id, 1, campaign_ids=[campaign_id])
            if not claimed:
                break
            (lease,) = claimed
            metrics = unwalked_metrics(fitness(lease.values))
            before = (meter.campaign_bytes, meter.all_bytes)
            started = time.perf_counter()
            with session_scope(url) as session:
                trial = queue.submit_result(
                    session, lease.trial_id, lease.lease_id, metrics, None, None
                )
                iteration = trial.iteration
            wall_s = time.perf_counter() - started
            per_iteration.setdefault(iteration, []).append(
                (meter.campaign_bytes - before[0], meter.all_bytes - before[1], wall_s)
            )
    iterations = sorted(per_iteration)
    assert len(iterations) == n_iter, f"{len(iterations)} iterations ran, not {n_iter}"

    def mean(window: list[int], column: int) -> float:
        return statistics.fmean(r[column] for i in window for r in per_iteration[i])

    first, last = iterations[:WINDOW], iterations[-WINDOW:]
    figures: dict[str, Any] = {"results": sum(len(r) for r in per_iteration.values())}
    for column, name in ((0, "campaign_row_bytes"), (1, "all_bytes"), (2, "ms")):
        scale = 1000.0 if name == "ms" else 1.0
        a, b = mean(first, column) * scale, mean(last, column) * scale
        figures[f"{name}_per_result_first_{WINDOW}"] = round(a, 2)
        figures[f"{name}_per_result_last_{WINDOW}"] = round(b, 2)
        figures[f"{name}_ratio_last_to_first"] = round(b / a, 3)
    closing = [per_iteration[i][-1][0] for i in iterations]  # the result that closes each
    marks = sorted({1, min(10, n_iter), (n_iter + 1) // 2, n_iter})
    figures["campaign_row_bytes_closing_result_at_iteration"] = {i: closing[i - 1] for i in marks}
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--database-url", default=None, help="PostgreSQL (default: throwaway)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result: dict[str, Any] = {"machine": machine(), "iterations": args.iterations}
    with tempfile.TemporaryDirectory() as folder:
        sqlite_url = f"sqlite:///{Path(folder) / 'bench.db'}"
        result["sqlite"] = run(sqlite_url, args.iterations)
        engine_for(sqlite_url).dispose()
    with throwaway_pg_database(args.database_url) as pg_url:
        result["postgresql"] = run(pg_url, args.iterations)
    report(result, args.json)


if __name__ == "__main__":
    main()
