"""Ctrl-C on `stridelab lab` (what `make run` runs) with a campaign in flight: the server and every
worker stop, and the trials they were walking are back in the queue (issue 23, item 5).

Issue 23 asks that no process be left 10 s after Ctrl-C. The tests show the mechanism and the
configured bounds that make the stop that short; the stop's measured time is bench/lab_stop.py's
(issue 19: no test compares a measured duration with a bound)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import httpx
import pytest
from browser.lab import free_port, stop_processes, wait_healthy
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import AttemptOutcome, TrialStatus
from backend.db.models import Trial, TrialAttempt
from backend.db.session import session_scope
from backend.lab import SERVER_STOP_S, WORKER_KILLED
from server.support import DEADLINE_S, lab_admin, start_lab, wait_for

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
# Issue 23's bound on the stop: no process of the lab is left 10 s after Ctrl-C (the lab then
# took 36-43 s and left its workers running).
STOPPED_WITHIN_S = 10.0
# 20 s walks: each takes seconds of simulation, so both workers are mid-walk at the signal.
SPEC = {
    "name": "stopped",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
    "n_iter": 2,
    "rewalks": 0,
    "task": {"kind": "line", "duration_s": 20.0, "speed_m_per_s": 0.1},
}


def live_processes(group: int) -> list[str]:
    """The processes of a process group that still run (zombies excluded): 'pid command'."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2 :].split()  # state ppid pgrp ...
        if int(fields[2]) == group and fields[0] != "Z":
            found.append(f"{stat.parent.name} {text[: text.rindex(')') + 1]}")
    return found


def gone(group: int) -> list[str]:
    """Wait for the group to be empty (up to DEADLINE_S: a hang); what still runs after it."""
    deadline = time.monotonic() + DEADLINE_S
    while (left := live_processes(group)) and time.monotonic() < deadline:
        time.sleep(0.1)
    return left


def test_the_stops_configured_bounds_fit_in_ten_seconds() -> None:
    """A worker is killed once it has had ``lab_worker_stop_s`` to hand its trial back, and the
    server then cuts its open streams after SERVER_STOP_S: configured ages compared, no clock."""
    worker_stop_s = Settings.model_fields["lab_worker_stop_s"].default
    assert worker_stop_s + SERVER_STOP_S <= STOPPED_WITHIN_S


@pytest.mark.parametrize("whole_group", [True, False], ids=["ctrl-c", "sigint-to-lab"])
def test_ctrl_c_stops_the_lab_and_hands_the_trials_back(
    settings: Settings, tmp_path: Path, whole_group: bool
) -> None:
    """Ctrl-C signals the terminal's whole process group (the lab and its workers); a SIGINT to
    the lab alone must stop its workers too. The workers may take as long as a loaded machine
    needs (``lab_worker_stop_s`` at DEADLINE_S): each must stop by handing its trial back, never
    by the lab's kill."""
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    var, log = tmp_path / "lab-var", tmp_path / "lab.log"
    patient = settings.model_copy(update={"lab_worker_stop_s": DEADLINE_S})
    lab = start_lab(patient, var, log, port, workers=2, own_group=True)
    try:
        wait_healthy(url, lab, log)
        credentials = lab_admin(var)
        login = httpx.post(f"{url}/api/auth/login", json=credentials, timeout=30)
        headers = {"Authorization": f"Bearer {login.json()['access_token']}"}
        with httpx.Client(base_url=url, headers=headers, timeout=30) as api:
            made = api.post("/api/campaigns", params={"start": "true"}, json=SPEC)
            assert made.status_code == 201, made.text
            trials = f"/api/campaigns/{made.json()['id']}/trials"

            def both_leased() -> list[int] | None:
                leased = [t["id"] for t in api.get(trials, params={"status": "leased"}).json()]
                return leased if len(leased) == 2 else None

            walking = wait_for(
                both_leased,
                f"both workers walking\n{log.read_text()}",
            )
        if whole_group:
            os.killpg(lab.pid, signal.SIGINT)
        else:
            lab.send_signal(signal.SIGINT)
        left = gone(lab.pid)
        assert not left, f"still running {DEADLINE_S} s after SIGINT: {left}"
    finally:
        stop_processes([lab])
        for pid in (int(line.split()[0]) for line in live_processes(lab.pid)):
            os.kill(pid, signal.SIGKILL)
    output = log.read_text()
    assert "Traceback" not in output and WORKER_KILLED not in output, output
    with session_scope(settings.database_url) as session:
        statuses = set(session.scalars(select(Trial.status)))
        outcomes = set(session.scalars(select(TrialAttempt.outcome)))
        handed = {t.id: t for t in session.scalars(select(Trial).where(Trial.id.in_(walking)))}
        released = set(
            session.scalars(
                select(TrialAttempt.trial_id).where(TrialAttempt.outcome == AttemptOutcome.released)
            )
        )
    assert TrialStatus.leased not in statuses and AttemptOutcome.running not in outcomes
    # A walk in flight at the signal is back in the queue, unfailed (or, if it had just ended, its
    # result was taken first); the walks are 20 s, so at least one was handed back.
    back = [t for t in handed.values() if t.status == TrialStatus.queued]
    assert back and all(t.id in released and t.failures == 0 for t in back), handed
    assert all(t.status in (TrialStatus.queued, TrialStatus.succeeded) for t in handed.values())
