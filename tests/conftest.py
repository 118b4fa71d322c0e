"""Shared fixtures: a database on SQLite and on PostgreSQL, settings, users and tokens, an
in-process API client, and a live lab (a real uvicorn server and real worker processes).

Set-up is paid once: a SQLite template file is migrated once per test session (per xdist
process) and copied for each test; PostgreSQL is the server at 127.0.0.1:5432 (user postgres, or
STRIDELAB_TEST_PG_URL), where each session migrates a template database once, copies it
(CREATE DATABASE ... TEMPLATE) into its throwaway ``stridelab_test_<random>``, emptied before each
test, and into one database per module for the module-scoped fixtures, and drops them all at the
end. Password hashes use a cheap argon2 cost (below). A test that opens no database asks for no
database fixture, so it runs once. An unreachable PostgreSQL fails the tests, never skips them.
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import psycopg
import pytest
from browser.lab import free_port, start_process, stop_processes, wait_healthy
from fastapi.testclient import TestClient
from server.support import DEADLINE_S, lab_tokens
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
# A lease no test outlives by accident: a test that plays the worker (claims, walks in process,
# then reports) holds its lease without heartbeats, for as long as a loaded machine makes it take.
# Tests of expiry set their own lease (tests/server/test_faults.py, test_queue.py, test_worker.py).
TEST_LEASE_S = 600.0
DATABASE_KINDS = ("sqlite", "postgresql")
# Cheap password hashes for this process and every server, worker and CLI it starts (argon2id
# with 1 pass over 8 KiB: microseconds, where the production cost takes 0.3 to 0.7 s a hash);
# tests/server/test_password_hashing.py checks the production cost. Read at the first hash.
os.environ |= {
    "STRIDELAB_ARGON2_TIME_COST": "1",
    "STRIDELAB_ARGON2_MEMORY_KIB": "8",
    "STRIDELAB_ARGON2_PARALLELISM": "1",
}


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


def _create_pg_database(prefix: str, template: str | None = None) -> str:
    """A new PostgreSQL database (a copy of ``template``, if given); its SQLAlchemy URL."""
    name = f"{prefix}_{secrets.token_hex(4)}"
    copy = f' TEMPLATE "{make_url(template).database}"' if template else ""
    with _pg_connect() as connection:
        connection.execute(f'CREATE DATABASE "{name}"{copy}')
    return _sqlalchemy_pg_url(name)


def _drop_pg_database(url: str) -> None:
    engine_for(url).dispose()
    with _pg_connect() as connection:
        connection.execute(f'DROP DATABASE IF EXISTS "{make_url(url).database}" WITH (FORCE)')


@pytest.fixture(scope="session")
def pg_template() -> Iterator[str]:
    """A PostgreSQL database migrated once per test session, never connected to again: the
    template the session's and the modules' databases are copied from (CREATE DATABASE ...
    TEMPLATE, 40 ms where a migration takes 0.2 to 3 s)."""
    url = _create_pg_database("stridelab_template")
    try:
        upgrade(url)
        engine_for(url).dispose()  # a template must have no connection when it is copied
        yield url
    finally:
        _drop_pg_database(url)


@pytest.fixture(scope="session")
def pg_database(pg_template: str) -> Iterator[str]:
    """A throwaway, migrated PostgreSQL database for this test session, dropped at the end."""
    url = _create_pg_database("stridelab_test", pg_template)
    try:
        yield url
    finally:
        _drop_pg_database(url)


def _emptied(url: str) -> str:
    """The session's PostgreSQL database with every table emptied (ids restart at 1): 60 ms,
    where a fresh copy of the template costs 40 ms to make and 115 ms to drop."""
    tables = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
    with engine_for(url).begin() as connection:
        connection.execute(text(f"TRUNCATE {tables} RESTART IDENTITY CASCADE"))
    return url


@pytest.fixture(scope="session")
def sqlite_template(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A SQLite database file migrated once per test session (per xdist process), copied for
    each test that needs a fresh database (a file copy is under a millisecond, a migration 0.5
    to 3 s)."""
    path = tmp_path_factory.mktemp("template") / "stridelab.db"
    url = f"sqlite:///{path}"
    upgrade(url)
    engine_for(url).dispose()  # its last connection closed: the WAL is checkpointed and gone
    return path


def _sqlite_copy(template: Path, folder: Path) -> str:
    """A fresh, migrated SQLite database in ``folder``: a copy of the template (a test asking
    for two of them in one folder gets the one database, as when each was migrated in place)."""
    target = folder / "stridelab.db"
    if not target.exists():
        shutil.copyfile(template, target)
    return f"sqlite:///{target}"


@pytest.fixture
def sqlite_database_url(sqlite_template: Path, tmp_path: Path) -> str:
    """A fresh, migrated SQLite database file."""
    return _sqlite_copy(sqlite_template, tmp_path)


@pytest.fixture
def postgresql_database_url(pg_database: str) -> str:
    """The session's migrated PostgreSQL database, emptied."""
    return _emptied(pg_database)


@pytest.fixture(params=DATABASE_KINDS)
def database_url(request: pytest.FixtureRequest) -> str:
    """A fresh, migrated database: each test using it runs on SQLite and on PostgreSQL."""
    return str(request.getfixturevalue(f"{request.param}_database_url"))


@contextmanager
def _module_database(
    kind: str, request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[str]:
    """A fresh, migrated database of that kind for a module (on PostgreSQL its own database, so
    that the tests using ``database_url`` meanwhile leave it alone), dropped at the end."""
    if kind == "sqlite":
        yield _sqlite_copy(
            request.getfixturevalue("sqlite_template"), tmp_path_factory.mktemp("db")
        )
        return
    url = _create_pg_database("stridelab_module", request.getfixturevalue("pg_template"))
    try:
        yield url
    finally:
        _drop_pg_database(url)


@pytest.fixture(scope="module", params=DATABASE_KINDS)
def module_database_url(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[str]:
    """A fresh, migrated database shared by a module's tests, on SQLite and PostgreSQL."""
    with _module_database(request.param, request, tmp_path_factory) as url:
        yield url


@pytest.fixture(params=DATABASE_KINDS)
def blank_database_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """An empty, unmigrated database (for migration tests), on SQLite and on PostgreSQL."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'blank.db'}"
        return
    url = _create_pg_database("stridelab_blank")
    try:
        yield url
    finally:
        _drop_pg_database(url)


def _test_settings(database_url: str, folder: Path) -> Settings:
    return Settings(
        database_url=database_url,
        var_dir=folder / "var",
        lease_s=TEST_LEASE_S,
        expiry_sweep_s=0.5,
        events_poll_s=0.1,
        static_dir=folder / "no-static",
    )


@pytest.fixture
def settings(database_url: str, tmp_path: Path) -> Settings:
    """Settings for tests: long leases, quick sweeps, no dashboard."""
    return _test_settings(database_url, tmp_path)


@pytest.fixture
def settings_on(tmp_path: Path) -> Callable[[str], Settings]:
    """``settings_on(url)``: ``settings`` on that database (for a test that uses two)."""
    return lambda url: _test_settings(url, tmp_path / make_url(url).get_backend_name())


@pytest.fixture(scope="module")
def module_settings(module_database_url: str, tmp_path_factory: pytest.TempPathFactory) -> Settings:
    """``settings`` on the module's shared database (``module_database_url``)."""
    return _test_settings(module_database_url, tmp_path_factory.mktemp("module"))


@pytest.fixture(scope="module")
def module_settings_by_kind(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Settings]]:
    """``module_settings`` on a SQLite and a PostgreSQL database at once, by kind: for a module
    whose tests send each request to both (tests/server/test_fuzz.py)."""
    with ExitStack() as stack:
        yield {
            kind: _test_settings(
                stack.enter_context(_module_database(kind, request, tmp_path_factory)),
                tmp_path_factory.mktemp(kind),
            )
            for kind in DATABASE_KINDS
        }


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

    def start_server(self) -> None:
        log = self.log_dir / f"server-{time.monotonic_ns()}.log"
        serve = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(self.port)]
        self.server = start_process(serve, self.env(), log)
        wait_healthy(self.url, self.server, log)

    def kill_server(self) -> None:
        assert self.server is not None
        self.server.send_signal(signal.SIGKILL)
        self.server.wait(timeout=DEADLINE_S)
        self.server = None

    def start_worker(self, *args: str) -> subprocess.Popen[bytes]:
        name = f"w{len(list(self.log_dir.glob('worker-*.log')))}"  # one log each, kept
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


@contextmanager
def _running_lab(settings: Settings, folder: Path) -> Iterator[LiveLab]:
    admin_token, worker_token = lab_tokens(settings.database_url, "admin-password")
    (folder / "logs").mkdir()
    lab = LiveLab(settings, free_port(), admin_token, worker_token, folder / "logs")
    try:
        lab.start_server()
        yield lab
    finally:
        lab.stop()


@pytest.fixture
def live_lab(settings: Settings, tmp_path: Path) -> Iterator[LiveLab]:
    """A running server with an admin token and a worker token; start workers with
    ``live_lab.start_worker()``. Everything is stopped at the end of the test."""
    with _running_lab(settings, tmp_path) as lab:
        yield lab


@pytest.fixture(scope="module")
def module_lab(
    module_settings: Settings, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[LiveLab]:
    """``live_lab`` started once for a module (on ``module_settings``), stopped at its end."""
    with _running_lab(module_settings, tmp_path_factory.mktemp("lab")) as lab:
        yield lab


@pytest.fixture
def shared_lab(module_lab: LiveLab) -> Iterator[LiveLab]:
    """The module's lab (``module_lab``), for tests that need a running lab but not a fresh
    one: the workers a test starts are stopped at its end, the server and data go on."""
    before = len(module_lab.workers)
    yield module_lab
    stop_processes(module_lab.workers[before:])
    del module_lab.workers[before:]
