"""The campaign page follows a live campaign from its events: a trial's result shows without
rereading the campaign's lists, new trials come as ``?after=`` deltas, and a dropped stream
resumes with Last-Event-ID without losing what happened meanwhile. The test is the worker."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import httpx
import pytest
from playwright.sync_api import Page, Request, expect
from server.support import REQUEST_TIMEOUT_S, SHORT_TASK, metrics

from backend.db.session import session_scope
from backend.queue import leases as queue
from sim_worker.simulation.metrics import TrialMetrics

from .lab import (
    ADMIN_PASSWORD,
    ADMIN_USER,
    STRIDELAB,
    Lab,
    free_port,
    start_process,
    stop_processes,
    wait_healthy,
)

pytestmark = pytest.mark.browser
LISTS = ("/runs", "/iterations", "/trials", "/trial-points")
POLICY = queue.QueuePolicy(lease_s=60.0, max_attempts=3, max_proposals=2)

SPEC = {
    "name": "live page",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],  # p = 2 trials an iteration
    "n_iter": 2,
    "task": SHORT_TASK,
    "rewalks": 0,
}


class Server:
    """`stridelab serve` on a fixed port, to be stopped and started again."""

    def __init__(self, var_dir: Path) -> None:
        self.database_url = f"sqlite:///{var_dir / 'lab.db'}"
        self.env = {
            **os.environ,
            "STRIDELAB_DATABASE_URL": self.database_url,
            "STRIDELAB_VAR_DIR": str(var_dir),
            "STRIDELAB_EVENTS_POLL_S": "0.2",
        }
        self.url = f"http://127.0.0.1:{free_port()}"
        self.log = var_dir / "serve.log"
        self.process: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        port = self.url.rsplit(":", 1)[1]
        args = [STRIDELAB, "serve", "--host", "127.0.0.1", "--port", port]
        self.process = start_process(args, self.env, self.log)
        wait_healthy(self.url, self.process, self.log)

    def stop(self) -> None:
        if self.process is not None:
            stop_processes([self.process])


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A lab without workers (the test walks the trials itself) whose server can restart."""
    server = Server(tmp_path_factory.mktemp("lab"))
    subprocess.run([STRIDELAB, "migrate"], env=server.env, check=True, capture_output=True)
    user = ["user", "create", ADMIN_USER, "--role", "admin", "--password", ADMIN_PASSWORD]
    subprocess.run([STRIDELAB, *user], env=server.env, check=True, capture_output=True)
    server.start()
    yield server
    server.stop()


@pytest.fixture(scope="module")
def lab(server: Server) -> Lab:
    return Lab(server.url, ADMIN_USER, ADMIN_PASSWORD, Path(server.env["STRIDELAB_VAR_DIR"]))


class Walker:
    """The worker side over the REST API: claim a trial and send its made-up result."""

    def __init__(self, lab: Lab) -> None:
        self.http = httpx.Client(
            base_url=lab.url,
            headers={"Authorization": f"Bearer {lab.api_token()}"},
            timeout=REQUEST_TIMEOUT_S,
        )
        self.worker_id = self.call("POST", "/api/workers", json={"name": "browser-test"})["id"]

    def call(self, method: str, path: str, **kwargs: Any) -> Any:
        answer = self.http.request(method, path, **kwargs)
        answer.raise_for_status()
        return answer.json()

    def walk(self, fitness: float) -> int:
        body = {"worker_id": self.worker_id, "limit": 1}
        [trial] = self.call("POST", "/api/queue/claim", json=body)
        path = f"/api/queue/trials/{trial['trial_id']}/result"
        self.call("POST", path, json={"lease_id": trial["lease_id"], "metrics": metrics(fitness)})
        return int(trial["trial_id"])

    def walk_in_process(self, database_url: str, fitness: float) -> int:
        """The same through the services, while no server runs."""
        with session_scope(database_url) as session:
            [claimed] = queue.claim(session, POLICY, self.worker_id, 1)
            result = TrialMetrics.model_validate(metrics(fitness))
            queue.submit_result(session, claimed.trial_id, claimed.lease_id, result, None, None)
            return claimed.trial_id


def test_the_campaign_page_applies_trial_events_without_refetching(
    page: Page, lab: Lab, server: Server
) -> None:
    walker = Walker(lab)
    campaign = walker.call("POST", "/api/campaigns", params={"start": "true"}, json=SPEC)
    lists = f"/api/campaigns/{campaign['id']}/"
    reads: list[Request] = []
    page.on("request", lambda r: reads.append(r) if lists in r.url else None)
    page.goto(f"{lab.url}/campaigns/{campaign['id']}")
    table = page.get_by_test_id("trial-table")
    expect(table.locator("tbody tr")).to_have_count(2)
    expect(page.locator(".page-head [data-live]")).to_have_attribute("data-live", "live")

    def lists_read() -> list[tuple[str, str]]:
        """The list reads (runs, iterations, trials; with their query): of every request, and
        of those since the last call."""
        urls = [urlparse(r.url) for r in reads if r.resource_type == "fetch"]
        return [(u.path.rsplit("/", 1)[1], u.query) for u in urls if u.path.endswith(LISTS)]

    loaded = len(lists_read())
    first = walker.walk(0.777)
    row = table.locator(f'tr[data-trial-id="{first}"]')
    expect(row).to_contain_text("succeeded")
    expect(row).to_contain_text("0.777")
    expect(page.get_by_test_id("experiments-used")).to_have_text("1")
    assert lists_read()[loaded:] == []  # the event carried the result: no list was read again

    second = walker.walk(0.5)  # iteration 1 closes and iteration 2's trials are queued
    expect(table.locator("tbody tr")).to_have_count(4)
    expect(table.locator(f'tr[data-trial-id="{second}"]')).to_contain_text("0.500")
    iterations = page.get_by_test_id("iteration-table")
    expect(iterations.locator("tbody tr")).to_have_count(2)
    expect(iterations.locator("tbody tr").last).to_contain_text("closed")
    deltas = {name for name, query in lists_read() if "after=" in query}
    assert deltas == {"iterations", "trials"}, lists_read()

    # A dropped stream (the server restarts): what happened meanwhile comes when it resumes.
    server.stop()
    expect(page.locator(".page-head [data-live]")).to_have_attribute("data-live", "offline")
    missed = walker.walk_in_process(server.database_url, 0.625)
    server.start()
    expect(table.locator(f'tr[data-trial-id="{missed}"]')).to_contain_text("0.625")
    streams = [r for r in reads if urlparse(r.url).path.endswith("/events")]
    assert len(streams) >= 2 and all(r.headers.get("last-event-id") for r in streams)
    # Each list was read whole once, when it first showed (the charts appear with iteration 1);
    # the runs (a handful of rows) are read again when an iteration closes.
    whole = [read for read in lists_read() if "after=" not in read[1] and read[0] != "runs"]
    assert len(whole) == len(set(whole)), whole
