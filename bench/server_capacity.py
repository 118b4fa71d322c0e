"""Server capacity: one `stridelab serve` on a throwaway PostgreSQL database fed by W light HTTP
workers that claim a trial, hold it for --hold-s without simulating, and post a result that
claims the next one (one request per trial). Prints, per W: sustained trials/s over the steady
window, claim latency p50 / p99 as the workers see it, and the server's CPU per trial.

    .venv/bin/python bench/server_capacity.py --json
    .venv/bin/python bench/server_capacity.py --workers 128 --processes 2 --json
"""

from __future__ import annotations

import argparse
import asyncio
import multiprocessing
import os
import random
import statistics
import subprocess
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import psycopg
from bench_common import machine, report, throwaway_pg_database, tokens, unwalked_metrics
from sqlalchemy.engine import make_url

from backend.db.migrate import upgrade

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PORT = 8766
TICKS_PER_S = os.sysconf("SC_CLK_TCK")
# The paper's 8 parameters (16 trials an iteration), 500 iterations: work for a long run.
CAMPAIGN: dict[str, Any] = {
    "name": "capacity",
    "algorithm": "pg",
    "n_iter": 500,
    "task": {"kind": "circle", "duration_s": 2.0, "radius_m": 1.0, "speed_m_per_s": 0.15},
    "rewalks": 0,
}


@dataclass
class Tally:
    """What one client process saw: result times, (start, seconds) of each claiming request."""

    results_at: list[float] = field(default_factory=list)
    claims: list[tuple[float, float]] = field(default_factory=list)
    empty_claims: int = 0
    refused: int = 0
    server_errors: dict[str, int] = field(default_factory=dict)
    cpu_s: float = 0.0


def metrics(rng: random.Random) -> dict[str, Any]:
    """A full, valid TrialMetrics (the server validates it strictly) with a random fitness."""
    return unwalked_metrics(rng.uniform(0.0, 2.0)).model_dump(mode="json")


async def post(api: httpx.AsyncClient, tally: Tally, path: str, body: Any) -> httpx.Response:
    """POST, retrying a 5xx answer or a dropped connection as the real worker does."""
    while True:
        try:
            answer = await api.post(path, json=body)
        except httpx.TransportError as error:
            kind = type(error).__name__
        else:
            if answer.status_code < 500:
                return answer
            kind = f"HTTP {answer.status_code}"
        tally.server_errors[kind] = tally.server_errors.get(kind, 0) + 1
        await asyncio.sleep(0.2)


def taken(answer: httpx.Response) -> Any:
    """The answer's JSON; an unexpected refusal stops the bench with its text."""
    if answer.status_code >= 400:
        raise RuntimeError(f"HTTP {answer.status_code} {answer.request.url}: {answer.text}")
    return answer.json()


async def light_worker(
    api: httpx.AsyncClient, tally: Tally, hold_s: float, stop_at: float, extra: dict[str, Any]
) -> None:
    """Claim, hold ``hold_s``, post the result with the next claim, until ``stop_at``."""
    rng = random.Random()
    answer = await post(api, tally, "/api/workers", {"name": "light", "hostname": "bench"})
    claim = {"worker_id": taken(answer)["id"], "limit": 1, **extra}
    claimed: list[dict[str, Any]] = []
    while True:
        if not claimed:
            if time.time() >= stop_at:
                return
            began = time.time()
            answer = await post(api, tally, "/api/queue/claim", claim)
            tally.claims.append((began, time.time() - began))
            claimed = taken(answer)
            if not claimed:
                tally.empty_claims += 1
                await asyncio.sleep(0.05 if not extra else 0.0)
                continue
        trial = claimed.pop()
        await asyncio.sleep(hold_s)
        last = time.time() >= stop_at
        body = {"lease_id": trial["lease_id"], "metrics": metrics(rng)}
        began = time.time()
        path = f"/api/queue/trials/{trial['trial_id']}/result"
        answer = await post(api, tally, path, body if last else {**body, "claim": claim})
        if answer.status_code == 409:
            tally.refused += 1
            continue
        tally.results_at.append(time.time())
        if not last:
            tally.claims.append((began, time.time() - began))
        claimed = taken(answer)["claimed"]
        if last:
            return


def client_process(
    base: str, token: str, n_workers: int, hold_s: float, stop_at: float, extra: dict[str, Any]
) -> Tally:
    """``n_workers`` light workers on one event loop and one connection pool."""

    async def run() -> Tally:
        tally = Tally()
        limits = httpx.Limits(max_connections=n_workers, max_keepalive_connections=n_workers)
        headers = {"Authorization": f"Bearer {token}"}
        async with httpx.AsyncClient(
            base_url=base, headers=headers, limits=limits, timeout=120
        ) as api:
            workers = (light_worker(api, tally, hold_s, stop_at, extra) for _ in range(n_workers))
            await asyncio.gather(*workers)
        return tally

    began = time.process_time()
    tally = asyncio.run(run())
    tally.cpu_s = time.process_time() - began
    return tally


def process_cpu_s(pid: int) -> float:
    """User + system CPU seconds of one process (/proc/<pid>/stat); 0 if it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return 0.0
    return (int(fields[11]) + int(fields[12])) / TICKS_PER_S  # utime, stime


def descendants(pid: int) -> list[int]:
    """``pid`` and every process under it."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (FileNotFoundError, ProcessLookupError, ValueError):
            continue
    found = [pid]
    for candidate in found:
        found.extend(child for child, parent in parents.items() if parent == candidate)
    return found


def cpu_snapshot(server_pid: int, url: str) -> dict[str, dict[int, float]]:
    """CPU seconds so far of the server's processes and of the database's backends."""
    plain = make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)
    with psycopg.connect(plain) as connection:
        query = "SELECT pid FROM pg_stat_activity WHERE datname = current_database()"
        backends = [row[0] for row in connection.execute(query)]
    return {
        "server": {pid: process_cpu_s(pid) for pid in descendants(server_pid)},
        "database": {pid: process_cpu_s(pid) for pid in backends},
    }


def cpu_used_s(before: dict[int, float], after: dict[int, float]) -> float:
    """CPU seconds between two snapshots, over the processes alive in both."""
    return sum(after[pid] - before[pid] for pid in after if pid in before)


def percentile_ms(seconds: list[float], q: float) -> float:
    ordered = sorted(seconds)
    return round(1e3 * ordered[min(len(ordered) - 1, int(q * len(ordered)))], 2)


def measure_round(
    base: str, token: str, url: str, server_pid: int, n_workers: int, args: argparse.Namespace
) -> dict[str, Any]:
    """W light workers for warm-up + window seconds; figures over the window only."""
    extra = {"wait_s": args.wait_s} if args.wait_s is not None else {}
    clients = min(args.client_processes, n_workers)
    shares = [n_workers // clients + (i < n_workers % clients) for i in range(clients)]
    window_from = time.time() + args.warmup_s
    window_to = window_from + args.window_s
    calls = [(base, token, share, args.hold_s, window_to, extra) for share in shares]
    with multiprocessing.get_context("spawn").Pool(clients) as pool:
        pending = pool.starmap_async(client_process, calls)
        time.sleep(max(0.0, window_from - time.time()))
        before = cpu_snapshot(server_pid, url)
        time.sleep(max(0.0, window_to - time.time()))
        after = cpu_snapshot(server_pid, url)
        tallies = pending.get()
    in_window = sum(window_from <= t < window_to for tally in tallies for t in tally.results_at)
    latencies = [s for tally in tallies for began, s in tally.claims if began >= window_from]
    server_s = cpu_used_s(before["server"], after["server"])
    database_s = cpu_used_s(before["database"], after["database"])
    results = sum(len(tally.results_at) for tally in tallies)
    return {
        "workers": n_workers,
        "trials_per_s": round(in_window / args.window_s, 1),
        "claim_p50_ms": percentile_ms(latencies, 0.5),
        "claim_p99_ms": percentile_ms(latencies, 0.99),
        "server_cpu_ms_per_trial": round(1e3 * server_s / max(1, in_window), 3),
        "server_cores_busy": round(server_s / args.window_s, 2),
        "database_cpu_ms_per_trial": round(1e3 * database_s / max(1, in_window), 3),
        "client_cpu_ms_per_trial": round(1e3 * sum(t.cpu_s for t in tallies) / max(1, results), 3),
        "idle_claims": sum(t.empty_claims for t in tallies),
        "refused_results": sum(t.refused for t in tallies),
        "server_errors_retried": dict(sum((Counter(t.server_errors) for t in tallies), Counter())),
        "results": results,
        "mean_claim_ms": round(1e3 * statistics.fmean(latencies), 2) if latencies else None,
    }


def counted_once(url: str, results_posted: int) -> bool:
    """Every result the workers saw taken is one succeeded trial, counted once by its campaign,
    with one succeeded attempt; nothing is left leased."""
    plain = make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)
    with psycopg.connect(plain) as connection:
        mismatched = connection.execute(
            "SELECT c.id FROM campaigns c LEFT JOIN trials t ON t.campaign_id = c.id"
            " AND t.purpose = 'policy' AND t.status = 'succeeded'"
            " GROUP BY c.id HAVING c.experiments <> count(t.id)"
        ).fetchall()
        doubled = connection.execute(
            "SELECT trial_id FROM trial_attempts WHERE outcome = 'succeeded'"
            " GROUP BY trial_id HAVING count(*) > 1"
        ).fetchall()
        row = connection.execute(
            "SELECT count(*) FILTER (WHERE status = 'succeeded'),"
            " count(*) FILTER (WHERE status = 'leased') FROM trials"
        ).fetchone()
    assert row is not None
    succeeded, leased = row
    problems = {"campaigns": mismatched, "doubled": doubled, "leased": leased}
    assert not mismatched and not doubled and not leased, problems
    assert succeeded == results_posted, (succeeded, results_posted)
    return True


def serve(url: str, folder: Path, processes: int) -> subprocess.Popen[bytes]:
    env = {**os.environ, "STRIDELAB_DATABASE_URL": url, "STRIDELAB_STATIC_DIR": str(folder)}
    command = [str(STRIDELAB), "serve", "--port", str(PORT), "--processes", str(processes)]
    with (folder / "serve.log").open("wb") as log:
        return subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)


def wait_healthy(base: str, server: subprocess.Popen[bytes]) -> None:
    for _ in range(600):
        if server.poll() is not None:
            raise RuntimeError("the server exited")
        try:
            if httpx.get(f"{base}/api/health").status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    raise RuntimeError("the server did not start")


def claim_waits(base: str) -> bool:
    """Whether this server's ClaimRequest has ``wait_s`` (a long-poll claim)."""
    schema = httpx.get(f"{base}/api/openapi.json").json()
    return "wait_s" in schema["components"]["schemas"]["ClaimRequest"]["properties"]


def run(url: str, args: argparse.Namespace) -> dict[str, Any]:
    upgrade(url)
    admin_token, worker_token = tokens(url)
    base = f"http://127.0.0.1:{PORT}"
    with tempfile.TemporaryDirectory() as folder:
        server = serve(url, Path(folder), args.processes)
        try:
            wait_healthy(base, server)
            if args.wait_s is None and claim_waits(base):
                args.wait_s = 1.0
            headers = {"Authorization": f"Bearer {admin_token}"}
            for index in range(args.campaigns):
                spec = {**CAMPAIGN, "name": f"capacity-{index}", "seed": index}
                made = httpx.post(
                    f"{base}/api/campaigns", params={"start": "true"}, json=spec, headers=headers
                )
                made.raise_for_status()
            pid = server.pid
            rounds = [measure_round(base, worker_token, url, pid, w, args) for w in args.workers]
        finally:
            server.terminate()
            server.wait()
    return {
        "server_processes": args.processes,
        "hold_s": args.hold_s,
        "window_s": args.window_s,
        "claim_wait_s": args.wait_s or 0.0,
        "campaigns": args.campaigns,
        "client_processes": args.client_processes,
        **machine(),
        "every_trial_counted_once": counted_once(url, sum(r["results"] for r in rounds)),
        "rounds": rounds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[8, 32, 128])
    parser.add_argument("--processes", type=int, default=1, help="server processes")
    parser.add_argument("--hold-s", type=float, default=0.1, help="each trial's hold")
    parser.add_argument("--warmup-s", type=float, default=5.0)
    parser.add_argument("--window-s", type=float, default=20.0, help="the measured window")
    parser.add_argument("--campaigns", type=int, default=32, help="running campaigns (16 / it.)")
    parser.add_argument("--client-processes", type=int, default=2)
    parser.add_argument("--wait-s", type=float, help="claim long poll (default: 1 if served)")
    parser.add_argument("--database-url", help="default: a throwaway PostgreSQL database")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with throwaway_pg_database(args.database_url) as url:
        report(run(url, args), args.json)


if __name__ == "__main__":
    main()
