"""The worker process: heartbeats keep a trial longer than its lease; SIGTERM hands it back."""

from __future__ import annotations

import os
import signal
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest

from backend.core.config import Settings
from server.support import DEADLINE_S, wait_for

# The heartbeat test holds a walk for PAUSE_S, several leases: heartbeats (every third of a
# lease) must keep it. Its margins are seconds, in proportion to the lease, not fractions of a
# second of scheduling, so a loaded machine does not decide it.
LEASE_S = 6.0
PAUSE_S = 4 * LEASE_S
LONG_WALK = {"kind": "circle", "duration_s": 120.0, "radius_m": 1.0, "speed_m_per_s": 0.15}
SPEC = {
    "name": "long walks",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],
    "n_iter": 1,
    "task": LONG_WALK,
    "rewalks": 0,  # the two policies' walks only
}


@pytest.fixture
def settings(settings: Settings) -> Settings:
    """Leases shorter than one (paused) walk: only heartbeats keep them."""
    return settings.model_copy(update={"lease_s": LEASE_S, "expiry_sweep_s": 0.1})


def simulation_children(worker_pid: int) -> list[int]:
    """The worker's simulation process (multiprocessing's spawned child)."""
    found = []
    for task in Path(f"/proc/{worker_pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"spawn_main" in cmdline:
                found.append(int(child))
    return found


def attempts_of(api: Any, campaign_id: int) -> list[dict[str, Any]]:
    trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
    return [a for t in trials for a in api.get(f"/api/trials/{t['id']}/attempts").json()]


def test_heartbeats_keep_a_trial_longer_than_its_lease(live_lab: Any) -> None:
    with live_lab.client() as api:
        campaign_id = api.post("/api/campaigns", params={"start": "true"}, json=SPEC).json()["id"]
        worker = live_lab.start_worker("--exit-when-idle")
        children = wait_for(
            lambda: simulation_children(worker.pid), f"the simulation child\n{live_lab.logs()}"
        )

        def leased() -> bool:
            trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
            return any(t["status"] == "leased" for t in trials)

        # Stop the simulation as soon as a trial is leased: its walk lasts PAUSE_S longer,
        # while the worker's heartbeat thread goes on.
        wait_for(leased, f"a leased trial\n{live_lab.logs()}")
        for child in children:
            os.kill(child, signal.SIGSTOP)
        paused_at = datetime.now(UTC)
        try:
            time.sleep(PAUSE_S)
        finally:
            resumed_at = datetime.now(UTC)
            for child in children:
                os.kill(child, signal.SIGCONT)

        def finished() -> bool:
            return bool(api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished")

        wait_for(finished, f"the campaign to finish\n{live_lab.logs()}")
        attempts = attempts_of(api, campaign_id)
    # No lease expired (no attempt but the two that succeeded), and one of them was held
    # through the whole pause, several leases long.
    assert [a["outcome"] for a in attempts] == ["succeeded", "succeeded"], attempts
    assert any(
        datetime.fromisoformat(a["started_at"]) < paused_at
        and datetime.fromisoformat(a["ended_at"]) > resumed_at
        for a in attempts
    ), (paused_at, resumed_at, attempts)


def test_sigterm_hands_the_trial_back(live_lab: Any) -> None:
    with live_lab.client() as api:
        campaign_id = api.post("/api/campaigns", params={"start": "true"}, json=SPEC).json()["id"]
        worker = live_lab.start_worker()

        def leased() -> bool:
            trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
            return any(t["status"] == "leased" for t in trials)

        wait_for(leased, f"a leased trial\n{live_lab.logs()}")
        worker.send_signal(signal.SIGTERM)
        assert worker.wait(timeout=DEADLINE_S) == 0, live_lab.logs()
        outcomes = [a["outcome"] for a in attempts_of(api, campaign_id)]
        trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
    assert "released" in outcomes and "expired" not in outcomes, outcomes
    assert all(t["failures"] == 0 for t in trials)
    assert any(t["status"] == "queued" for t in trials)
