"""`stridelab worker`: claim trials over HTTP, run them, upload metrics and recordings.

The worker needs only the server's URL and a worker token, never the database, and speaks only
the queue's contract (sim_worker.worker.contract). Trials run in a child process; the worker
heartbeats the lease from a thread. When a walk ends the worker claims the next trial first and
uploads the result from a thread while that trial runs; when the queue is empty it uploads at once
and claims in the same request (the last result of an iteration queues the next one). A claim that
finds nothing waits on the server (a long poll, woken when trials are queued), so no worker sleeps
while there is work. On SIGTERM or SIGINT it finishes the request in flight, hands its running or
just claimed trial back (release), kills the child and exits. A server that is briefly
unreachable (restarting) is retried with back-off, for up to RETRY_FOR_S, or STOP_RETRY_S once
stopping (a server that went away first: the trial's lease then expires and it is queued again).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from multiprocessing.connection import Connection
from types import FrameType
from typing import TypeVar

import httpx

from sim_worker.worker.contract import (
    ClaimedTrial,
    ClaimRequest,
    ResultAnswer,
    ResultRequest,
    result_request,
    run_claimed,
)
from sim_worker.worker.http_api import ApiError
from sim_worker.worker.queue_client import QueueClient

log = logging.getLogger("stridelab.worker")
T = TypeVar("T")

RETRY_FOR_S = 300.0  # how long an unreachable server is retried before giving up
STOP_RETRY_S = 2.0  # ... and once stopping: the hand-back must not hold the stop up
HEARTBEATS_PER_LEASE = 3


@dataclass(frozen=True)
class WorkerOptions:
    server: str
    token: str
    name: str
    max_trials: int | None = None  # stop after this many results (tests, benchmarks)
    wait_s: float = 5.0  # how long one claim waits on the server for work (the stop latency)
    idle_s: float | None = None  # stop once a claim has waited this long and found nothing


@dataclass(frozen=True)
class _Walked:
    """A trial walked in the child process, ready to upload."""

    fitness: float
    result: ResultRequest


class _Stopped(Exception):
    """Stopping, and the server cannot be reached: nothing more to send."""


class _Lease:
    """The heartbeat thread of one claimed trial; ``lost`` is set when the server refuses it."""

    def __init__(self, client: QueueClient, trial_id: int, lease_id: str, lease_s: float) -> None:
        self.client, self.trial_id, self.lease_id = client, trial_id, lease_id
        self.period_s = lease_s / HEARTBEATS_PER_LEASE
        self.lost = threading.Event()
        self.uploading = threading.Event()  # the result is on its way: its answer says the rest
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True, name=f"hb-{trial_id}")
        self._thread.start()

    def _beat(self) -> None:
        while not self._stop.wait(self.period_s):
            try:
                self.client.heartbeat(self.trial_id, self.lease_id)
            except ApiError as error:
                if error.status_code == 409:
                    if not self.uploading.is_set():  # else the result was taken, or is refused
                        log.warning("trial %s: lease lost (%s)", self.trial_id, error.detail)
                    self.lost.set()
                    return
            except httpx.HTTPError as error:
                log.warning("trial %s: heartbeat failed: %s", self.trial_id, error)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()


class _Simulator:
    """A child process that runs trials, so that encoding and HTTP in the worker never wait for
    the simulation (the GIL) and a trial handed back on a signal is simply killed."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self.connection, child = context.Pipe()
        self.process = context.Process(target=_simulate_forever, args=(child,), daemon=True)
        self.process.start()
        self.connection.recv()  # ready: imported, so the first lease is not spent starting up

    def submit(self, claimed: ClaimedTrial) -> None:
        self.connection.send(claimed)

    def wait(self, timeout_s: float) -> bool:
        return bool(self.connection.poll(timeout_s))

    def result(self) -> _Walked | BaseException:
        try:
            outcome: _Walked | BaseException = self.connection.recv()
        except EOFError:
            return RuntimeError(f"the simulation process died ({self.process.exitcode})")
        return outcome

    def stop(self) -> None:
        self.process.terminate()
        self.process.join()


def _simulate_forever(connection: Connection) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the worker decides; it terminates us
    connection.send("ready")
    while True:
        try:
            claimed = connection.recv()
        except EOFError:
            return
        connection.send(_safe_run(claimed))


class Worker:
    def __init__(self, options: WorkerOptions) -> None:
        self.options = options
        self.client = QueueClient(options.server, options.token)
        self.stopping = threading.Event()
        self._stop_by = 0.0  # once stopping: when the server stops being retried
        self.results = 0

    def _retrying(self, call: Callable[[], T]) -> T:
        """``call()``, retrying connection errors and 5xx answers for up to RETRY_FOR_S; once
        stopping, for up to STOP_RETRY_S after the stop (then _Stopped). A stop cuts a wait
        between tries short."""
        deadline, delay_s = time.monotonic() + RETRY_FOR_S, 0.2
        while True:
            try:
                return call()
            except (httpx.TransportError, ApiError) as error:
                if isinstance(error, ApiError) and error.status_code < 500:
                    raise
                if self.stopping.is_set() and time.monotonic() > self._stop_by:
                    raise _Stopped(str(error)) from None
                if time.monotonic() > deadline:
                    raise
                log.info("server unreachable (%s); retrying in %.1f s", error, delay_s)
                if self.stopping.is_set():
                    time.sleep(min(delay_s, STOP_RETRY_S / 4))
                else:
                    self.stopping.wait(delay_s)
                delay_s = min(delay_s * 2, 5.0)

    def stop(self, signum: int, _frame: FrameType | None) -> None:
        log.info("signal %s: handing back and stopping", signum)
        if not self.stopping.is_set():
            self._stop_by = time.monotonic() + STOP_RETRY_S
        self.stopping.set()

    def run(self) -> int:
        """Work until stopped; returns the number of results the server took."""
        self.simulator = _Simulator()
        try:
            self._work()
        except _Stopped as error:
            log.warning("stopping with the server unreachable (%s); its leases will expire", error)
        finally:
            self.simulator.stop()
            self.client.close()
        return self.results

    def _work(self) -> None:
        worker_id = self._retrying(
            lambda: self.client.register_worker(self.options.name, socket.gethostname())
        )
        log.info("worker %s registered as %s", self.options.name, worker_id)
        claimed: list[ClaimedTrial] = []
        idle_s = self.options.wait_s if self.options.idle_s is None else self.options.idle_s
        idle = ClaimRequest(worker_id=worker_id, wait_s=idle_s)
        at_once = ClaimRequest(worker_id=worker_id)
        with ThreadPoolExecutor(1, thread_name_prefix="upload") as uploads:
            pending: Future[list[ClaimedTrial]] | None = None
            while not self.stopping.is_set() and not self._enough(pending is not None):
                if not claimed:
                    claimed = self._retrying(lambda: self.client.claim(idle))
                if not claimed:
                    if self.options.idle_s is not None:
                        break
                    continue
                done = self._run(claimed.pop())
                if done is None:
                    continue
                if not self.stopping.is_set() and not self._enough((pending is not None) + 1):
                    claimed = self._retrying(lambda: self.client.claim(at_once))
                _wait(pending)
                pending = None
                if claimed:  # the next trial runs while this result uploads
                    pending = uploads.submit(self._upload, *done, None)
                else:  # this result may queue the next iteration: claim (and wait) with it
                    claimed = self._upload(*done, idle)
            _wait(pending)
        for trial in claimed:  # stopping with a trial claimed but not started: hand it back
            self._quietly(partial(self.client.release, trial.trial_id, trial.lease_id))

    def _enough(self, in_hand: int) -> bool:
        """Whether the results taken and the ``in_hand`` trials reach ``max_trials``."""
        limit = self.options.max_trials
        return limit is not None and self.results + in_hand >= limit

    def _run(self, claimed: ClaimedTrial) -> tuple[_Lease, _Walked] | None:
        """Run a claimed trial; its outcome to upload, or None when there is nothing to send."""
        trial_id, lease_id = claimed.trial_id, claimed.lease_id
        lease = _Lease(self.client, trial_id, lease_id, claimed.lease_s)
        self.simulator.submit(claimed)
        finished = False
        while not finished and not self.stopping.is_set():
            finished = self.simulator.wait(0.2)
        if not finished:  # stopping: hand the trial back unfinished
            lease.stop()
            if not lease.lost.is_set():
                self._quietly(lambda: self.client.release(trial_id, lease_id))
            return None
        outcome = self.simulator.result()
        if isinstance(outcome, RuntimeError) and not self.simulator.process.is_alive():
            self.simulator = _Simulator()  # it crashed: the trial counts as failed, go on
        if isinstance(outcome, BaseException):
            lease.stop()
            log.error("trial %s failed: %r", trial_id, outcome)
            if not lease.lost.is_set():
                self._quietly(lambda: self.client.report_failure(trial_id, lease_id, repr(outcome)))
            return None
        return lease, outcome

    def _upload(
        self, lease: _Lease, walked: _Walked, claim: ClaimRequest | None
    ) -> list[ClaimedTrial]:
        """Send a result (its lease heartbeats until it is taken); with ``claim``, claim the
        worker's next trials in the same request (none when stopping or enough)."""
        try:
            if lease.lost.is_set():  # the server gave the trial to another worker
                return []
            if self.stopping.is_set() or self._enough(1):
                claim = None
            result = walked.result.model_copy(update={"claim": claim})
            trial_id = lease.trial_id
            lease.uploading.set()
            answer: ResultAnswer | None = self._quietly(
                lambda: self.client.submit_result(trial_id, result)
            )
        finally:
            lease.stop()
        if answer is None:
            return []
        self.results += 1
        log.info("trial %s: fitness %.4f", trial_id, walked.fitness)
        return answer.claimed

    def _quietly(self, call: Callable[[], T]) -> T | None:
        """Send to the server; a 409 (lease gone, result already taken) is logged, not raised."""
        try:
            return self._retrying(call)
        except ApiError as error:
            if error.status_code != 409:
                raise
            log.warning("refused by the server: %s", error.detail)
            return None


def _wait(pending: Future[list[ClaimedTrial]] | None) -> None:
    """Wait for a background upload; its error (not a 409) is raised here."""
    if pending is not None:
        pending.result()


def _safe_run(claimed: ClaimedTrial) -> _Walked | BaseException:
    """Walk the trial and encode its upload here, off the worker's upload thread."""
    try:
        outcome = run_claimed(claimed)
        return _Walked(outcome.metrics.fitness, result_request(claimed.lease_id, outcome))
    except Exception as error:  # reported to the server as a failed attempt
        return error


def main(options: WorkerOptions) -> int:
    """Run a worker in this process with SIGTERM / SIGINT handling."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    logging.getLogger("httpx").setLevel(logging.WARNING)
    worker = Worker(options)
    signal.signal(signal.SIGTERM, worker.stop)
    signal.signal(signal.SIGINT, worker.stop)
    return worker.run()


def default_name() -> str:
    return f"{socket.gethostname()}-{os.getpid()}"
