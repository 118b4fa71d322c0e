"""Waking the claims that wait for work (the long poll of POST /api/queue/claim).

A transaction that makes trials claimable (a trial queued or requeued, a campaign set running)
wakes, when it commits, every claim waiting in this process; on PostgreSQL it also sends
``NOTIFY stridelab_queue`` (delivered at commit), which a listener thread in each server process
turns into the same wake-up, so several server processes on one database wake each other. A
waiting claim also gives up after its ``wait_s`` and claims again, so a change made where no
wake-up reaches (another process on SQLite) costs at most that wait.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from itertools import chain

import psycopg
from sqlalchemy import event, inspect
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, UOWTransaction

from backend.db.enums import CampaignStatus, TrialStatus
from backend.db.models import Campaign, Trial

log = logging.getLogger("stridelab.queue")
CHANNEL = "stridelab_queue"
_FLAG = "wakes_claims"


class QueueWake:
    """A generation counter and the claims waiting on it (from any thread, to any event loop)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._generation = 0
        self._waiters: list[tuple[asyncio.AbstractEventLoop, asyncio.Future[None]]] = []

    @property
    def generation(self) -> int:
        return self._generation

    def notify(self) -> None:
        with self._lock:
            self._generation += 1
            waiters, self._waiters = self._waiters, []
        for loop, future in waiters:
            loop.call_soon_threadsafe(_resolve, future)

    async def wait(self, seen_generation: int, timeout_s: float) -> None:
        """Until a wake-up after ``seen_generation`` (at once if there was one), or the timeout."""
        loop = asyncio.get_running_loop()
        future: asyncio.Future[None] = loop.create_future()
        with self._lock:
            if self._generation != seen_generation:
                return
            self._waiters.append((loop, future))
        try:
            await asyncio.wait_for(future, timeout_s)
        except TimeoutError:
            with self._lock:
                if (loop, future) in self._waiters:
                    self._waiters.remove((loop, future))


def _resolve(future: asyncio.Future[None]) -> None:
    if not future.done():
        future.set_result(None)


WAKE = QueueWake()


@event.listens_for(Session, "after_flush")
def _note_claimable(session: Session, _flush: UOWTransaction) -> None:
    if session.info.get(_FLAG):
        return
    for row in chain(session.new, session.dirty):
        if _became_claimable(row):
            session.info[_FLAG] = True
            connection = session.connection()
            if connection.dialect.name == "postgresql":
                connection.exec_driver_sql(f"NOTIFY {CHANNEL}")
            return


def _became_claimable(row: object) -> bool:
    """A trial set to queued, or a campaign set to running, by this flush."""
    if isinstance(row, Trial):
        return TrialStatus.queued in inspect(row).attrs.status.history.added
    if isinstance(row, Campaign):
        return CampaignStatus.running in inspect(row).attrs.status.history.added
    return False


@event.listens_for(Session, "after_commit")
def _wake_claims(session: Session) -> None:
    if session.info.pop(_FLAG, False):
        WAKE.notify()


@event.listens_for(Session, "after_rollback")
def _forget(session: Session) -> None:
    session.info.pop(_FLAG, None)


class NotifyListener:
    """A thread that LISTENs on PostgreSQL and wakes this process's waiting claims."""

    RECONNECT_S = 2.0

    def __init__(self, database_url: str) -> None:
        url = make_url(database_url).set(drivername="postgresql")
        self.dsn = url.render_as_string(hide_password=False)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._listen, daemon=True, name="queue-listen")

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def _listen(self) -> None:
        while not self._stop.is_set():
            try:
                with psycopg.connect(self.dsn, autocommit=True) as connection:
                    connection.execute(f"LISTEN {CHANNEL}")
                    while not self._stop.is_set():
                        for _ in connection.notifies(timeout=1.0, stop_after=1):
                            WAKE.notify()
            except psycopg.Error as error:
                log.warning("queue listener: %s; reconnecting", error)
                self._stop.wait(self.RECONNECT_S)


def start_listener(database_url: str) -> NotifyListener | None:
    """The NOTIFY listener for a PostgreSQL database (none is needed for SQLite)."""
    if make_url(database_url).get_backend_name() != "postgresql":
        return None
    listener = NotifyListener(database_url)
    listener.start()
    return listener
