"""What the bench scripts share: best-of timing, the machine, a throwaway PostgreSQL database,
bench tokens, and how a result is printed."""

from __future__ import annotations

import argparse
import json
import os
import platform
import secrets
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import httpx
import psycopg
from sqlalchemy.engine import make_url

from backend.db.enums import Role, TokenKind
from backend.db.session import engine_for, session_scope
from backend.services import auth
from sim_worker.simulation.metrics import TrialMetrics

PG_ADMIN_URL = "postgresql://postgres@127.0.0.1:5432/test"


def timing_arguments(doc: str | None, duration_s: float, repeats: int) -> argparse.Namespace:
    """--duration (s of walk), --repeats (best of) and --json, with these defaults."""
    parser = argparse.ArgumentParser(description=doc)
    parser.add_argument("--duration", type=float, default=duration_s)
    parser.add_argument("--repeats", type=int, default=repeats)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    return parser.parse_args()


def best_wall_s(runs: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """The least wall time of each run over ``repeats`` rounds, interleaved against load drift."""
    best = dict.fromkeys(runs, float("inf"))
    for _ in range(repeats):
        for name, run in runs.items():
            started = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - started)
    return best


def machine() -> dict[str, Any]:
    return {
        "cpu": platform.processor() or platform.machine(),
        "cpus_available": len(os.sched_getaffinity(0)),
    }


def report(result: dict[str, Any], as_json: bool) -> None:
    """One JSON object, or one aligned ``key: value`` line per figure."""
    if as_json:
        print(json.dumps(result))
        return
    for key, value in result.items():
        print(f"{key:>40}: {value}")


@contextmanager
def throwaway_pg_database(database_url: str | None) -> Iterator[str]:
    """``database_url``, or a new PostgreSQL database (at PG_ADMIN_URL's server) dropped after."""
    if database_url is not None:
        yield database_url
        return
    name = f"stridelab_bench_{secrets.token_hex(4)}"
    with psycopg.connect(PG_ADMIN_URL, autocommit=True) as connection:
        connection.execute(f'CREATE DATABASE "{name}"')
    url = make_url(PG_ADMIN_URL).set(drivername="postgresql+psycopg", database=name)
    rendered = url.render_as_string(hide_password=False)
    try:
        yield rendered
    finally:
        engine_for(rendered).dispose()
        with psycopg.connect(PG_ADMIN_URL, autocommit=True) as connection:
            connection.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def admin_client(base_url: str, admin_token: str, timeout_s: float = 60.0) -> httpx.Client:
    """A client of the server at ``base_url`` as the admin, once the server answers."""
    api = httpx.Client(base_url=base_url, headers={"Authorization": f"Bearer {admin_token}"})
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            api.get("/api/health")
            return api
        except httpx.TransportError:
            time.sleep(0.1)
    raise TimeoutError(f"no answer from {base_url} within {timeout_s} s")


def tokens(url: str) -> tuple[str, str]:
    """API tokens of a new admin ("bench") and a new worker user ("bench-workers")."""
    with session_scope(url) as session:
        admin = auth.create_user(session, "bench", Role.admin, None)
        worker = auth.create_user(session, "bench-workers", Role.worker, None)
        return (
            auth.issue_token(session, admin, "bench", TokenKind.api).token,
            auth.issue_token(session, worker, "bench", TokenKind.api).token,
        )


def unwalked_metrics(fitness: float, *, fell: bool = False) -> TrialMetrics:
    """A full, valid TrialMetrics with ``fitness``, for benches that do not simulate."""
    return TrialMetrics(
        fell=fell,
        fall_time_s=1.5 if fell else None,
        d_re_m=fitness,
        e_m=0.1,
        mean_path_error_m=0.05,
        L=2.0,
        P=0.5,
        fitness=fitness,
        turned_rad=0.0,
        sim_time_s=2.0,
        wall_time_s=0.0,
    )
