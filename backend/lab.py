"""`stridelab lab` (what `make run` starts): migrate, the first admin, the server, the workers.

Ctrl-C (SIGINT) or SIGTERM stops the workers first, while the server still takes their hand-backs
(each releases its running trial to the queue), then the server: a clean stop in a few seconds.
"""

from __future__ import annotations

import errno
import os
import socket
import subprocess
import sys
import threading
from pathlib import Path
from types import FrameType

import uvicorn
from sqlalchemy import func, select, update

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.migrate import upgrade
from backend.db.models import ApiToken, User
from backend.db.session import session_scope
from backend.db.types import utcnow
from backend.main import create_app
from backend.services import auth
from backend.serving import uvicorn_options

ADMIN_USERNAME = "admin"
LAB_WORKER_USER = "lab-workers"
SERVER_STOP_S = 2  # open streams (the dashboard's live events) are cut after this
WORKER_KILLED = "after SIGTERM: killed"  # the end of the line the lab prints for each it kills


def first_admin(settings: Settings) -> tuple[str, str | None]:
    """Create the admin on first start (random password, saved 0600); (username, password)."""
    credentials = settings.var_dir / "initial-admin.txt"
    with session_scope(settings.database_url) as session:
        if session.scalar(select(func.count()).select_from(User)):
            return ADMIN_USERNAME, None
        password = auth.new_password()
        auth.create_user(session, ADMIN_USERNAME, Role.admin, password)
    settings.var_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(credentials, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as file:
        file.write(f"username: {ADMIN_USERNAME}\npassword: {password}\n")
    return ADMIN_USERNAME, password


def lab_worker_token(settings: Settings) -> str:
    """A fresh token for this start's workers; the previous starts' tokens are revoked."""
    with session_scope(settings.database_url) as session:
        user = session.scalar(select(User).where(User.username == LAB_WORKER_USER))
        if user is None:
            user = auth.create_user(session, LAB_WORKER_USER, Role.worker, None)
        session.execute(
            update(ApiToken)
            .where(ApiToken.user_id == user.id, ApiToken.revoked_at.is_(None))
            .values(revoked_at=utcnow())
        )
        return auth.issue_token(session, user, "lab", TokenKind.api).token


def register_worker_token(settings: Settings, token: str) -> None:
    """Accept a given worker token (compose passes one to the workers); idempotent."""
    if not token.startswith(auth.TOKEN_PREFIX) or len(token) < auth.MIN_TOKEN_CHARS:
        raise ValueError(
            f"STRIDELAB_WORKER_TOKEN must start with {auth.TOKEN_PREFIX} and have at least "
            f"{auth.MIN_TOKEN_CHARS} characters"
        )
    with session_scope(settings.database_url) as session:
        digest = auth.token_digest(token)
        if session.scalar(select(ApiToken.id).where(ApiToken.token_sha256 == digest)):
            return
        user = session.scalar(select(User).where(User.username == LAB_WORKER_USER))
        if user is None:
            user = auth.create_user(session, LAB_WORKER_USER, Role.worker, None)
        auth.store_token(session, user, "compose", TokenKind.api, token, None)


def spawn_workers(url: str, token: str, count: int) -> list[subprocess.Popen[bytes]]:
    """Worker processes; the token travels in the environment, not on the command line."""
    stridelab = Path(sys.executable).parent / "stridelab"
    env = {**os.environ, "STRIDELAB_WORKER_TOKEN": token}
    return [
        subprocess.Popen(
            [str(stridelab), "worker", "--server", url, "--name", f"lab-{index}"], env=env
        )
        for index in range(count)
    ]


class PortTaken(Exception):
    """The lab's port is in use (or cannot be bound); the message says how to pick another."""


def check_port(host: str, port: int) -> None:
    """Bind ``host:port`` once, before anything is printed or started, and let it go."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as error:
            why = "is already in use" if error.errno == errno.EADDRINUSE else f"fails: {error}"
            raise PortTaken(
                f"port {port} on {host} {why}. Choose another: `stridelab lab --port 8010` "
                "or `STRIDELAB_PORT=8010 make run`"
            ) from None


class LabServer(uvicorn.Server):
    """uvicorn, whose stop signal stops the lab's workers first (they hand their trials back to
    this server), then the server. A second signal stops at once."""

    def __init__(
        self, config: uvicorn.Config, workers: list[subprocess.Popen[bytes]], worker_stop_s: float
    ) -> None:
        super().__init__(config)
        self.workers = workers
        self.worker_stop_s = worker_stop_s
        self._stopping: threading.Thread | None = None

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        if self._stopping is not None:  # a second Ctrl-C: no more waiting
            for process in self.workers:
                process.kill()
            self.should_exit = self.force_exit = True
            return
        self._stopping = threading.Thread(target=self._stop_workers, name="lab-stop", daemon=True)
        self._stopping.start()

    def _stop_workers(self) -> None:
        stop_workers(self.workers, self.worker_stop_s)
        self.should_exit = True


def stop_workers(workers: list[subprocess.Popen[bytes]], within_s: float) -> None:
    """SIGTERM to each worker (each hands its trial back), then SIGKILL any that outlasts
    ``within_s`` (its trial is queued again when its lease expires)."""
    for process in workers:
        if process.poll() is None:
            process.terminate()
    for process in workers:
        try:
            process.wait(timeout=within_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
            print(f"worker {process.pid} still ran {within_s} s {WORKER_KILLED}", flush=True)


def run_lab(settings: Settings, host: str | None, port: int | None, workers: int | None) -> None:
    host, port = host or settings.host, port or settings.port
    check_port(host, port)
    upgrade(settings.database_url)
    username, password = first_admin(settings)
    url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '::') else host}:{port}"
    count = workers if workers is not None else os.cpu_count() or 1
    processes = spawn_workers(url, lab_worker_token(settings), count)
    print(f"\nStrideLab is at {url}  ({count} simulation workers)")
    if password is not None:
        print(
            f"First admin: {username} / {password}  (saved in {settings.var_dir}/initial-admin.txt)"
        )
    else:
        print(
            f"Log in as {username}; the first password is in {settings.var_dir}/initial-admin.txt"
        )
    sys.stdout.flush()
    config = uvicorn.Config(
        create_app(settings),
        host=host,
        port=port,
        access_log=False,
        timeout_graceful_shutdown=SERVER_STOP_S,
        **uvicorn_options(settings),
    )
    try:
        LabServer(config, processes, settings.lab_worker_stop_s).run()
    finally:
        stop_workers(processes, settings.lab_worker_stop_s)
    print("StrideLab stopped")
