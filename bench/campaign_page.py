"""The campaign page with 5,000 trials: time to first render, and time to apply a burst of live
events (whole iterations' results landing at once), with the main thread's long tasks, in
headless Chromium against the real server on a throwaway SQLite database (needs `make frontend`).

    .venv/bin/python bench/campaign_page.py --json
"""

from __future__ import annotations

import argparse
import json
import os
import random
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
from bench_common import machine, report, unwalked_metrics
from playwright.sync_api import Page, sync_playwright
from sqlalchemy import func, select

from backend.db.enums import Role, TokenKind
from backend.db.migrate import upgrade
from backend.db.models import Campaign, Trial
from backend.db.session import session_scope
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns
from backend.services.events import last_event_id

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
POLICY = queue.QueuePolicy(lease_s=3600.0, max_attempts=3, max_proposals=2)
# Long tasks (> 50 ms) on the page's main thread, from before its first script runs.
LONG_TASKS = """
window.__longTasks = [];
new PerformanceObserver((list) => {
  for (const e of list.getEntries()) window.__longTasks.push([e.startTime, e.duration]);
}).observe({ type: "longtask", buffered: true });
"""


# The learning curve's trial dots drawn: on canvas (the count its last draw drew), or as SVG
# dots (a dashboard before the canvas chart, measured with --static).
SCATTER_DRAWN = (
    '[data-testid="x-plot"][data-points]:not([data-points="0"]),'
    ' [data-testid="x-curve"] [data-testid="trial-point"]'
)


# Timed in the page when they are all there (checked every frame), not after a round trip each.
FIRST_RENDER = f"""() => document.querySelector('[data-testid="trial-table"] tbody tr')
  && document.querySelector('{SCATTER_DRAWN}')
  && document.querySelector('.page-head [data-live="live"]') && performance.now()"""
BURST_APPLIED = """([closed, newest]) =>
  document.querySelector('[data-testid=campaign-progress]').innerText.startsWith(closed)
  && document.querySelector(`[data-testid="trial-table"] tr[data-trial-id="${newest}"]`)
  && performance.now()"""


def shown_at(page: Page, condition: str, arg: Any = None) -> float:
    """performance.now() in the first animation frame where ``condition`` holds."""
    return float(page.wait_for_function(condition, arg=arg, polling="raf").json_value())


def scatter_points(page: Page) -> int:
    canvas = page.locator('[data-testid="x-plot"]')
    if canvas.count():
        return int(canvas.get_attribute("data-points") or 0)
    return page.locator('[data-testid="trial-point"]').count()


def walk_queued(url: str, worker_id: int, rng: random.Random) -> int:
    """Send a made-up result for every queued trial (one transaction); how many."""
    with session_scope(url) as session:
        claimed = queue.claim(session, POLICY, worker_id, 1000)
        for trial in claimed:
            fitness = rng.uniform(0.0, 1.0)
            metrics = unwalked_metrics(fitness, fell=fitness < 0.1)
            queue.submit_result(session, trial.trial_id, trial.lease_id, metrics, None, None)
    return len(claimed)


def seed(url: str, n_trials: int) -> tuple[int, int, str]:
    """A running campaign (the paper's section 6.1 PG) walked until it has ``n_trials``
    trials; its id, a worker id and an admin token."""
    upgrade(url)
    with session_scope(url) as session:
        admin = auth.create_user(session, "bench-admin", Role.admin, "bench-password")
        token = auth.issue_token(session, admin, "bench", TokenKind.api).token
        spec = CampaignSpec(name="5,000 trials", algorithm="pg", n_iter=500)
        campaign = campaigns.create_from_spec(session, spec, admin.id)
        campaigns.start(session, campaign)
        worker_id = queue.register_worker(session, admin.id, "bench", "bench").id
        campaign_id = campaign.id
    rng = random.Random(0)
    while count_trials(url, campaign_id) < n_trials:
        walk_queued(url, worker_id, rng)
    return campaign_id, worker_id, token


def copy_database(source: Path, target: Path) -> None:
    """A consistent copy of a SQLite database (its write-ahead log included)."""
    with sqlite3.connect(source) as reading, sqlite3.connect(target) as writing:
        reading.backup(writing)


def count_trials(url: str, campaign_id: int) -> int:
    with session_scope(url) as session:
        query = select(func.count()).where(Trial.campaign_id == campaign_id)
        return int(session.scalar(query) or 0)


def serve(url: str, var_dir: Path, port: int, static: Path | None) -> subprocess.Popen[bytes]:
    env = {
        **os.environ,
        **({"STRIDELAB_STATIC_DIR": str(static)} if static else {}),
        "STRIDELAB_DATABASE_URL": url,
        "STRIDELAB_VAR_DIR": str(var_dir),
        "STRIDELAB_EVENTS_POLL_S": "0.1",
    }
    args = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(port)]
    log = (var_dir / "serve.log").open("wb")
    server = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            healthy = httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=2).is_success
            if healthy and server.poll() is None:  # this server, not another on the port
                return server
        except httpx.HTTPError:
            time.sleep(0.2)
    server.kill()
    raise RuntimeError("the server did not start")


def long_tasks_ms(page: Page, since_ms: float) -> tuple[int, float, float]:
    """The long tasks since ``since_ms``: how many, their total and the longest (ms)."""
    tasks: list[list[float]] = page.evaluate("window.__longTasks")
    late = [d for start, d in tasks if start >= since_ms]
    return len(late), round(sum(late), 1), round(max(late, default=0.0), 1)


def measure(base: str, campaign_id: int, token: str, burst: Any) -> dict[str, Any]:
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path="/usr/bin/chromium")
        context = browser.new_context(viewport={"width": 1400, "height": 900})
        context.add_init_script(f"localStorage.setItem('stridelab.token', {token!r});")
        context.add_init_script(LONG_TASKS)
        page = context.new_page()
        page.set_default_timeout(120_000)
        page.goto(f"{base}/campaigns/{campaign_id}")
        first_render_ms = shown_at(page, FIRST_RENDER)
        load_tasks = long_tasks_ms(page, 0.0)
        points = scatter_points(page)

        burst_start_ms = page.evaluate("performance.now()")
        events, closed, newest, write_s = burst()
        written_ms = page.evaluate("performance.now()")
        applied_ms = shown_at(page, BURST_APPLIED, [f"{closed} /", newest])
        burst_tasks = long_tasks_ms(page, burst_start_ms)
        browser.close()
    return {
        "first_render_ms": round(first_render_ms),
        "first_render_long_tasks": load_tasks[0],
        "first_render_long_tasks_ms": load_tasks[1],
        "first_render_longest_task_ms": load_tasks[2],
        "scatter_points": points,
        "burst_events": events,
        "burst_write_s": round(write_s, 2),
        "burst_applied_after_write_ms": round(applied_ms - written_ms),
        "burst_long_tasks": burst_tasks[0],
        "burst_long_tasks_ms": burst_tasks[1],
        "burst_longest_task_ms": burst_tasks[2],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=5000)
    parser.add_argument("--burst-iterations", type=int, default=3)
    parser.add_argument("--seeded", type=Path, help="seed into this file once, copy it later")
    parser.add_argument("--static", type=Path, help="another dashboard build (a before)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        database = Path(folder) / "bench.db"
        url = f"sqlite:///{database}"
        started = time.perf_counter()
        if args.seeded and args.seeded.exists():
            copy_database(args.seeded, database)
            campaign_id, worker_id, token = json.loads(args.seeded.with_suffix(".json").read_text())
        else:
            campaign_id, worker_id, token = seed(url, args.trials)
            if args.seeded:
                copy_database(database, args.seeded)
                seeded = [campaign_id, worker_id, token]
                args.seeded.with_suffix(".json").write_text(json.dumps(seeded))
        seed_s = time.perf_counter() - started
        trials = count_trials(url, campaign_id)
        rng = random.Random(1)

        def burst() -> tuple[int, int, int, float]:
            """Whole iterations' results, as fast as the server takes them: the events they
            make, the iterations closed and the newest trial after them, and the seconds it
            took."""
            with session_scope(url) as session:
                before = last_event_id(session)
            t0 = time.perf_counter()
            for _ in range(args.burst_iterations):
                walk_queued(url, worker_id, rng)
            write_s = time.perf_counter() - t0
            with session_scope(url) as session:
                events = last_event_id(session) - before
                campaign = session.get(Campaign, campaign_id)
                assert campaign is not None
                newest = session.scalar(select(func.max(Trial.id)))
            return events, campaign.iteration, int(newest or 0), write_s

        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        server = serve(url, Path(folder), port, args.static)
        try:
            figures = measure(f"http://127.0.0.1:{port}", campaign_id, token, burst)
        finally:
            server.terminate()
            server.wait(10)
    result = {"trials": trials, "seed_s": round(seed_s, 1), **figures, **machine()}
    report(result, args.json)


if __name__ == "__main__":
    sys.exit(main())
