"""Engines and sessions. SQLite: WAL, a busy timeout and BEGIN IMMEDIATE (one writer at a time,
so a transaction never fails to upgrade its lock); PostgreSQL: a plain pool without a pre-ping
(a round trip on every checkout): a connection found dead fails its request once (503, see
backend.main), and SQLAlchemy then renews every older connection of the pool."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any

from sqlalchemy import Connection, Engine, create_engine, event, update
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DBAPIError, InterfaceError, OperationalError
from sqlalchemy.exc import TimeoutError as PoolTimeout
from sqlalchemy.orm import Session, sessionmaker

from backend.db.models import Readiness
from backend.db.types import utcnow

SQLITE_BUSY_TIMEOUT_MS = 30_000
_HOLDS_WRITER = "holds_sqlite_writer"
POOL_SIZE, POOL_OVERFLOW = 10, 20  # PostgreSQL: up to 30 connections a process
LEASE_POOL_SIZE = 5  # PostgreSQL: up to 10 more connections a process, for claims only
SESSION_SLOTS = 20  # requests holding a session at once (backend.api.deps.get_session)


@lru_cache(maxsize=8)
def is_sqlite(url: str) -> bool:
    return make_url(url).get_backend_name() == "sqlite"


def make_engine(url: str) -> Engine:
    """An engine for ``url``; creates the SQLite file's folder."""
    if not is_sqlite(url):
        return create_engine(url, pool_size=POOL_SIZE, max_overflow=POOL_OVERFLOW)
    database = make_url(url).database
    if database and database != ":memory:":
        Path(database).parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": 30})

    @event.listens_for(engine, "connect")
    def _configure(dbapi_connection: Any, _record: Any) -> None:
        dbapi_connection.isolation_level = None  # let SQLAlchemy's BEGIN below take effect
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_TIMEOUT_MS}")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    writer = _Writer()
    event.listen(engine, "begin", writer.begin)
    for ended in ("commit", "rollback"):
        event.listen(engine, ended, lambda connection: writer.end(connection.info))
    for dropped in ("reset", "invalidate"):  # a transaction the pool ends, or a lost connection
        event.listen(engine.pool, dropped, lambda _dbapi, record, _arg: writer.end(record.info))
    return engine


class _Writer:
    """One SQLite transaction at a time in this process, handed over in order as soon as the
    last one ends. BEGIN IMMEDIATE alone would do, but SQLite's busy handler sleeps between its
    tries (up to 100 ms each), so under load a waiting claim woke late. The lock is released
    just before COMMIT or ROLLBACK runs; a BEGIN that meets that moment waits SQLite's first
    1 ms sleep. Other processes (the CLI) still meet the busy timeout."""

    def __init__(self) -> None:
        self._lock = threading.Lock()

    def begin(self, connection: Connection) -> None:
        if not self._lock.acquire(timeout=SQLITE_BUSY_TIMEOUT_MS / 1000):
            raise TimeoutError("another transaction of this process held SQLite for too long")
        try:
            connection.exec_driver_sql("BEGIN IMMEDIATE")
        except BaseException:
            self._lock.release()
            raise
        connection.info[_HOLDS_WRITER] = True

    def end(self, connection_info: dict[Any, Any]) -> None:
        if connection_info.pop(_HOLDS_WRITER, False):
            self._lock.release()


@lru_cache(maxsize=8)
def engine_for(url: str) -> Engine:
    """One engine per URL per process."""
    return make_engine(url)


@lru_cache(maxsize=8)
def session_factory(url: str) -> sessionmaker[Session]:
    """One session factory per URL per process (making one costs more than a small query)."""
    return sessionmaker(engine_for(url), expire_on_commit=False)


@lru_cache(maxsize=8)
def _lease_engine(url: str) -> Engine:
    """PostgreSQL in autocommit, on a pool of its own whose commits do not wait for the WAL
    flush (see ``lease_scope``)."""
    return create_engine(
        url,
        isolation_level="AUTOCOMMIT",
        connect_args={"options": "-c synchronous_commit=off"},
        pool_size=LEASE_POOL_SIZE,
        max_overflow=LEASE_POOL_SIZE,
    )


@contextmanager
def lease_scope(url: str) -> Iterator[Connection]:
    """A Core connection for the claim, a single statement on PostgreSQL: autocommit (one round
    trip, no BEGIN or COMMIT) without waiting for the WAL flush. A claim that a database crash
    loses within that moment leaves its trial queued (it is claimed again) and its worker's
    lease unknown (its result is refused), so nothing is counted twice; results wait for the
    flush. SQLite: a transaction, whose BEGIN IMMEDIATE keeps the claim's statements alone."""
    if is_sqlite(url):
        with engine_for(url).begin() as connection:
            yield connection
        return
    with _lease_engine(url).connect() as connection:
        yield connection


@contextmanager
def session_scope(url: str) -> Iterator[Session]:
    """A session that commits on success and rolls back on error."""
    with session_factory(url)() as session, session.begin():
        yield session


READ_ONLY_SQLSTATE = "25006"  # PostgreSQL: read_only_sql_transaction


def database_unavailable(error: BaseException) -> str | None:
    """One line saying why the database cannot serve now (lost, unreachable, read-only, full,
    its pool exhausted), or None for any other error (a bug, raised on)."""
    if isinstance(error, PoolTimeout):
        return "database unavailable: every pooled connection is busy"
    if not isinstance(error, DBAPIError):
        return None
    orig = error.orig
    read_only = getattr(orig, "sqlstate", None) == READ_ONLY_SQLSTATE
    if not (
        error.connection_invalidated
        or read_only
        or isinstance(error, OperationalError | InterfaceError)
    ):
        return None
    first_line = str(orig).strip().splitlines()[0][:200] if str(orig).strip() else ""
    return f"database unavailable ({type(orig).__name__}): {first_line}"


def check_writable(url: str) -> None:
    """Write the readiness row (raises the database's error when it takes no write)."""
    with session_scope(url) as session:
        now = utcnow()
        done = session.execute(update(Readiness).where(Readiness.id == 1).values(checked_at=now))
        if not getattr(done, "rowcount", 0):
            session.add(Readiness(id=1, checked_at=now))
