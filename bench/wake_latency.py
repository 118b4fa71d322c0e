"""Wake-up latency of the long poll: how soon after a new iteration's trials are queued the two
workers lease its first two trials (one through its result's own claim, one woken while it
waits on the server), through `stridelab serve` and two `stridelab worker` processes.

    .venv/bin/python bench/wake_latency.py --iterations 8 --json                 # SQLite
    .venv/bin/python bench/wake_latency.py --iterations 8 --postgresql --json    # PostgreSQL

This is the figure tests/server/test_long_poll.py once bounded at 100 ms; the test now checks
the mechanism (a claim woken long before its own timeout), and the speed is measured here.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench_common import admin_client, machine, report, throwaway_pg_database, tokens
from sqlalchemy import select

from backend.db.migrate import upgrade
from backend.db.models import Trial, TrialAttempt
from backend.db.session import session_scope

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PORT = 8766
TASK = {"kind": "circle", "duration_s": 2.0, "radius_m": 1.0, "speed_m_per_s": 0.15}


@contextmanager
def database(postgresql: bool) -> Iterator[str]:
    if postgresql:
        with throwaway_pg_database(None) as url:
            yield url
        return
    with tempfile.TemporaryDirectory() as folder:
        yield f"sqlite:///{Path(folder) / 'bench.db'}"


def run_campaign(url: str, iterations: int, folder: Path) -> int:
    """A PG campaign of ``iterations`` (p = 4, 2 s walks) through a server and two workers."""
    upgrade(url)
    admin_token, worker_token = tokens(url)
    env = {**os.environ, "STRIDELAB_DATABASE_URL": url, "STRIDELAB_WORKER_TOKEN": worker_token}
    env["STRIDELAB_STATIC_DIR"] = str(folder / "none")
    base = f"http://127.0.0.1:{PORT}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    server = subprocess.Popen([str(STRIDELAB), "serve", "--port", str(PORT)], env=env, **quiet)
    try:
        api = admin_client(base, admin_token)
        spec: dict[str, Any] = {
            "name": "wake-up",
            "algorithm": "pg",
            "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
            "n_iter": iterations,
            "task": TASK,
            "rewalks": 0,
        }
        campaign_id = int(
            api.post("/api/campaigns", params={"start": "true"}, json=spec).json()["id"]
        )
        work = [str(STRIDELAB), "worker", "--server", base, "--exit-when-idle", "--idle-s", "5"]
        workers = [subprocess.Popen(work, env=env, **quiet) for _ in range(2)]
        for worker in workers:
            worker.wait()
        assert api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished"
    finally:
        server.terminate()
        server.wait()
    return campaign_id


def wake_ups_ms(url: str, campaign_id: int) -> list[float]:
    """Queued-to-leased of the two first leases of every iteration after the first, in ms."""
    query = (
        select(Trial.iteration, Trial.created_at, TrialAttempt.started_at)
        .join(TrialAttempt, TrialAttempt.trial_id == Trial.id)
        .where(Trial.campaign_id == campaign_id, TrialAttempt.attempt == 1, Trial.iteration > 1)
    )
    by_iteration: dict[int, list[float]] = {}
    with session_scope(url) as session:
        for iteration, queued_at, leased_at in session.execute(query):
            waited_ms = (leased_at - queued_at).total_seconds() * 1000
            by_iteration.setdefault(iteration, []).append(waited_ms)
    return [ms for waits in by_iteration.values() for ms in sorted(waits)[:2]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=8)
    parser.add_argument("--postgresql", action="store_true", help="a throwaway PG database")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with database(args.postgresql) as url, tempfile.TemporaryDirectory() as folder:
        campaign_id = run_campaign(url, args.iterations, Path(folder))
        waits = wake_ups_ms(url, campaign_id)
    report(
        {
            "database": "postgresql" if args.postgresql else "sqlite",
            "wake_ups": len(waits),
            "p50_ms": round(statistics.median(waits), 1),
            "max_ms": round(max(waits), 1),
            "under_100_ms": sum(ms < 100 for ms in waits),
            "load_average_1min": os.getloadavg()[0],
            **machine(),
        },
        args.json,
    )


if __name__ == "__main__":
    main()
