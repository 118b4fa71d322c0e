"""A real lab for browser tests and screenshots: `stridelab serve` and simulation workers as
subprocesses, on a free port, with a fresh SQLite database in a temporary folder.

The process helpers here (free port, start with a log, health wait, stop) are also the live lab
of the server tests (tests/conftest.py); this module needs no pytest (scripts/screenshots.py)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
from server.support import REQUEST_TIMEOUT_S

from backend.db.enums import Role
from backend.db.migrate import upgrade
from backend.db.session import session_scope
from backend.services import auth

REPO = Path(__file__).resolve().parents[2]
# How long a page action (a click, a fill) or an expect() waits for the page to be ready or to show
# what it asserts: a deadline for a state that never comes on a busy machine (a 20 s click timed
# out beside a loaded CI host), never a bound that a test measures.
PAGE_DEADLINE_MS = 60_000
STRIDELAB = str(Path(sys.executable).with_name("stridelab"))
ADMIN_USER = "admin"
ADMIN_PASSWORD = "browser-test-password"
# How long a server may take to answer /api/health after its start: a deadline for a server that
# never comes up (its log is shown), not a speed bound; starts took over 30 s at load 12.
START_TIMEOUT_S = 180.0
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def chromium_path() -> str:
    return os.environ.get("STRIDELAB_CHROMIUM", "/usr/bin/chromium")


@dataclass(frozen=True)
class Lab:
    url: str
    username: str
    password: str
    var_dir: Path

    def api_token(self) -> str:
        """A session token of the admin, for preparing data over the REST API."""
        answer = httpx.post(
            f"{self.url}/api/auth/login",
            json={"username": self.username, "password": self.password},
            timeout=REQUEST_TIMEOUT_S,
        )
        answer.raise_for_status()
        token: str = answer.json()["access_token"]
        return token


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def _cli(env: dict[str, str], *args: str) -> str:
    done = subprocess.run(
        [STRIDELAB, *args], env=env, cwd=REPO, capture_output=True, text=True, timeout=120
    )
    if done.returncode != 0:
        raise RuntimeError(f"stridelab {' '.join(args)} failed: {done.stderr[-2000:]}")
    return done.stdout


def wait_healthy(
    url: str, server: subprocess.Popen[bytes], log: Path, timeout_s: float = START_TIMEOUT_S
) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if server.poll() is not None:
            raise RuntimeError(f"the server exited: {log.read_text()[-2000:]}")
        try:
            if httpx.get(f"{url}/api/health", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    stop_processes([server])  # else it outlives the failed test
    raise RuntimeError(f"the server did not answer within {timeout_s} s: {log.read_text()[-2000:]}")


def start_process(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    """``args`` in the repository's root, stdout and stderr to ``log``."""
    with log.open("wb") as out:
        return subprocess.Popen(args, env=env, cwd=REPO, stdout=out, stderr=subprocess.STDOUT)


def stop_processes(processes: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM to all that still run, then wait for each (15 s) and SIGKILL it if it hangs."""
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
    for process in processes:
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5)


@contextmanager
def _process(args: list[str], env: dict[str, str], log: Path) -> Iterator[subprocess.Popen[bytes]]:
    process = start_process(args, env, log)
    try:
        yield process
    finally:
        stop_processes([process])


@contextmanager
def running_lab(var_dir: Path, workers: int = 1) -> Iterator[Lab]:
    """Migrate, create the admin and a worker token, start the server and ``workers`` workers.

    The migration and the admin are made in this process (two CLI processes fewer to start);
    the worker token by `stridelab token create --new-worker`, which no other test runs."""
    var_dir.mkdir(parents=True, exist_ok=True)
    database_url = f"sqlite:///{var_dir / 'lab.db'}"
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": database_url,
        "STRIDELAB_VAR_DIR": str(var_dir),
        "STRIDELAB_EVENTS_POLL_S": "0.2",
    }
    upgrade(database_url)
    with session_scope(database_url) as session:
        auth.create_user(session, ADMIN_USER, Role.admin, ADMIN_PASSWORD)
    token = _cli(env, "token", "create", "--user", "sim-worker", "--new-worker").strip().split()[-1]
    url = f"http://127.0.0.1:{free_port()}"
    port = url.rsplit(":", 1)[1]
    with ExitStack() as stack:
        serve = [STRIDELAB, "serve", "--host", "127.0.0.1", "--port", port]
        server = stack.enter_context(_process(serve, env, var_dir / "serve.log"))
        wait_healthy(url, server, var_dir / "serve.log")
        for k in range(workers):
            work = [STRIDELAB, "worker", "--server", url, "--token", token, "--name", f"w{k}"]
            stack.enter_context(_process(work, env, var_dir / f"worker-{k}.log"))
        yield Lab(url, ADMIN_USER, ADMIN_PASSWORD, var_dir)


def succeeded_trial(lab: Lab, spec: dict[str, Any], timeout_s: float = 90.0) -> int:
    """Start a campaign of ``spec`` (the lab's worker runs it); a trial of it that succeeded."""
    with httpx.Client(
        base_url=lab.url, headers={"Authorization": f"Bearer {lab.api_token()}"}
    ) as client:
        campaign = client.post("/api/campaigns", json=spec, params={"start": True})
        assert campaign.status_code == 201, campaign.text
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            trials = client.get(f"/api/campaigns/{campaign.json()['id']}/trials").json()
            done = [t["id"] for t in trials if t["status"] == "succeeded"]
            if done:
                return int(done[0])
            time.sleep(0.5)
    raise TimeoutError("no trial succeeded")
