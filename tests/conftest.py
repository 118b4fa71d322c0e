"""Shared fixtures: a database on SQLite and on PostgreSQL, settings, users and tokens, an
in-process API client, and a live lab (a real uvicorn server and real worker processes).

PostgreSQL is the server at 127.0.0.1:5432 (user postgres, or STRIDELAB_TEST_PG_URL); each test
session makes a throwaway database ``stridelab_test_<random>``, migrated once and emptied before
each test, and drops it at the end. An unreachable PostgreSQL fails the tests, never skips them.
"""

from __future__ import annotations

import os
import secrets
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import psycopg
import pytest
from browser.lab import free_port, start_process, stop_processes, wait_healthy
from fastapi.testclient import TestClient
from server.support import lab_tokens
from sqlalchemy import text
from sqlalchemy.engine import make_url

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.migrate import upgrade
from backend.db.models import Base
from backend.db.session import engine_for, session_scope
from backend.main import create_app
from backend.services import auth

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PG_ADMIN_URL = os.environ.get("STRIDELAB_TEST_PG_URL", "postgresql://postgres@127.0.0.1:5432/test")
TEST_LEASE_S = 3.0


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """xdist groups (`make test` runs `--dist loadgroup`): a module's tests in one process, so
    that its lab starts once, and all the browser tests in one process, so that two pages never
    compete with each other for the two cores (beside each other, on a slow afternoon, a 20 s
    click timed out)."""
    for item in items:
        group = "browser" if item.get_closest_marker("browser") else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))


def _pg_connect() -> psycopg.Connection[Any]:
    try:
        return psycopg.connect(PG_ADMIN_URL, autocommit=True, connect_timeout=5)
    except psycopg.OperationalError as error:
        pytest.fail(f"PostgreSQL at {PG_ADMIN_URL} is unreachable (run `make postgres`): {error}")


def _sqlalchemy_pg_url(database: str) -> str:
    url = make_url(PG_ADMIN_URL).set(drivername="postgresql+psycopg", database=database)
    return url.render_as_string(hide_password=False)


@pytest.fixture(scope="session")
def pg_database() -> Iterator[str]:
    """A throwaway, migrated PostgreSQL database for this test session, dropped at the end."""
    name = f"stridelab_test_{secrets.token_hex(4)}"
    with _pg_connect() as connection:
        connection.execute(f'CREATE DATABASE "{name}"')
    url = _sqlalchemy_pg_url(name)
    try:
        upgrade(url)
        yield url
    finally:
        engine_for(url).dispose()
        with _pg_connect() as connection:
            connection.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def _emptied(url: str) -> str:
    """The session's PostgreSQL database with every table emptied (ids restart at 1)."""
    tables = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
    with engine_for(url).begin() as connection:
        connection.execute(text(f"TRUNCATE {tables} RESTART IDENTITY CASCADE"))
    return url


@pytest.fixture
def sqlite_database_url(tmp_path: Path) -> str:
    """A fresh, migrated SQLite database file."""
    url = f"sqlite:///{tmp_path / 'stridelab.db'}"
    upgrade(url)
    return url


@pytest.fixture(params=["sqlite", "postgresql"])
def database_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh, migrated database: each test using it runs on SQLite and on PostgreSQL."""
    if request.param == "sqlite":
        url = f"sqlite:///{tmp_path / 'stridelab.db'}"
        upgrade(url)
        return url
    return _emptied(request.getfixturevalue("pg_database"))


@pytest.fixture(params=["sqlite", "postgresql"])
def blank_database_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """An empty, unmigrated database (for migration tests), on SQLite and on PostgreSQL."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'blank.db'}"
        return
    name = f"stridelab_blank_{secrets.token_hex(4)}"
    with _pg_connect() as connection:
        connection.execute(f'CREATE DATABASE "{name}"')
    url = _sqlalchemy_pg_url(name)
    try:
        yield url
    finally:
        engine_for(url).dispose()
        with _pg_connect() as connection:
            connection.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@pytest.fixture
def settings(database_url: str, tmp_path: Path) -> Settings:
    """Settings for tests: short leases, quick sweeps, no dashboard."""
    return Settings(
        database_url=database_url,
        var_dir=tmp_path / "var",
        lease_s=TEST_LEASE_S,
        expiry_sweep_s=0.5,
        events_poll_s=0.1,
        static_dir=tmp_path / "no-static",
    )


@pytest.fixture
def make_token(settings: Settings) -> Callable[[Role], str]:
    """``make_token(role)``: a new user with that role and an API token for it."""

    def make(role: Role) -> str:
        with session_scope(settings.database_url) as session:
            user = auth.create_user(session, f"{role}-{secrets.token_hex(3)}", role, "password-1")
            return auth.issue_token(session, user, "test", TokenKind.api).token

    return make


@pytest.fixture
def api(settings: Settings) -> Iterator[TestClient]:
    """The app in process (lifespan run: migrations, recovery, the lease sweeper)."""
    with TestClient(create_app(settings)) as client:
        yield client


@dataclass
class LiveLab:
    """A real uvicorn server (subprocess) on ``url`` and the worker processes started on it."""

    settings: Settings
    port: int
    admin_token: str
    worker_token: str
    log_dir: Path
    server: subprocess.Popen[bytes] | None = None
    workers: list[subprocess.Popen[bytes]] = field(default_factory=list)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def env(self) -> dict[str, str]:
        s = self.settings
        return {
            **os.environ,
            "STRIDELAB_DATABASE_URL": s.database_url,
            "STRIDELAB_VAR_DIR": str(s.var_dir),
            "STRIDELAB_LEASE_S": str(s.lease_s),
            "STRIDELAB_EXPIRY_SWEEP_S": str(s.expiry_sweep_s),
            "STRIDELAB_EVENTS_POLL_S": str(s.events_poll_s),
            "STRIDELAB_STATIC_DIR": str(s.static_dir),
            "STRIDELAB_WORKER_TOKEN": self.worker_token,
        }

    def start_server(self, timeout_s: float = 30.0) -> None:
        log = self.log_dir / f"server-{time.monotonic_ns()}.log"
        serve = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(self.port)]
        self.server = start_process(serve, self.env(), log)
        wait_healthy(self.url, self.server, log, timeout_s)

    def kill_server(self) -> None:
        assert self.server is not None
        self.server.send_signal(signal.SIGKILL)
        self.server.wait(timeout=10)
        self.server = None

    def start_worker(self, *args: str) -> subprocess.Popen[bytes]:
        name = f"w{len(self.workers)}"
        work = [str(STRIDELAB), "worker", "--server", self.url, "--name", name, *args]
        process = start_process(work, self.env(), self.log_dir / f"worker-{name}.log")
        self.workers.append(process)
        return process

    def logs(self) -> str:
        """The tail of every log, for assertion messages."""
        return "\n".join(
            f"--- {log.name}\n{log.read_text()[-2000:]}" for log in sorted(self.log_dir.iterdir())
        )

    def client(self) -> httpx.Client:
        return httpx.Client(
            base_url=self.url, headers={"Authorization": f"Bearer {self.admin_token}"}, timeout=30
        )

    def stop(self) -> None:
        stop_processes([*self.workers, *([self.server] if self.server else [])])


@pytest.fixture
def live_lab(settings: Settings, tmp_path: Path) -> Iterator[LiveLab]:
    """A running server with an admin token and a worker token; start workers with
    ``live_lab.start_worker()``. Everything is stopped at the end of the test."""
    admin_token, worker_token = lab_tokens(settings.database_url, "admin-password")
    (tmp_path / "logs").mkdir()
    lab = LiveLab(settings, free_port(), admin_token, worker_token, tmp_path / "logs")
    lab.start_server()
    try:
        yield lab
    finally:
        lab.stop()
