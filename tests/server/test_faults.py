"""Faults: a worker SIGKILLed mid-trial, and the server killed and restarted mid-campaign. The
campaign still finishes, every trial is counted once, and the final parameters equal those of
an uninterrupted run with the same seed. One lab serves the module's tests (``shared_lab``): the
restart test leaves it running again."""

from __future__ import annotations

import signal
from collections import Counter
from typing import Any

import httpx
import pytest

from backend.core.config import Settings
from backend.queue.local_run import LocalRun
from backend.schemas.spec import CampaignSpec
from server.support import DEADLINE_S, SHORT_TASK, wait_for

# The killed worker's lease must run out for its trial to be retried; the live workers heartbeat
# every third of it, so only a stall of two thirds of a lease (6.7 s) would let one of theirs lapse.
LEASE_S = 10.0

SPEC: dict[str, Any] = {
    "name": "faults",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}, {"name": "K_R"}],
    "n_iter": 2,
    "task": {**SHORT_TASK, "duration_s": 3.0},
    "seed": 11,
}


@pytest.fixture(scope="module")
def expected(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The final parameters and each X^i's re-walked fitness of an uninterrupted local run of
    SPEC (its seed fixes them: one run serves every test and database of the module)."""
    folder = tmp_path_factory.mktemp("uninterrupted")
    summary = LocalRun(CampaignSpec.model_validate(SPEC), folder, workers=1).run(lambda _: None)
    assert summary["status"] == "finished"
    walked = [summary["x0_fitness"], *(line["x_fitness"] for line in summary["iterations"])]
    return {"values": summary["final_values"], "x_fitness": walked}


@pytest.fixture(scope="module")
def module_settings(module_settings: Settings) -> Settings:
    """The module's lab with leases that expire within the test (``LEASE_S``)."""
    return module_settings.model_copy(update={"lease_s": LEASE_S})


def start(api: httpx.Client) -> int:
    made = api.post("/api/campaigns", params={"start": "true"}, json=SPEC)
    assert made.status_code == 201, made.text
    campaign_id: int = made.json()["id"]
    return campaign_id


def experiments(api: httpx.Client, campaign_id: int) -> int:
    count: int = api.get(f"/api/campaigns/{campaign_id}").json()["experiments"]
    return count


def check_counted_once_and_final(
    api: httpx.Client, campaign_id: int, expected: dict[str, Any], logs: str
) -> list[dict[str, Any]]:
    """Wait for the end; each policy and each re-walk has exactly one counted trial; the same
    final parameters and re-walked fitnesses as without the fault."""

    def finished() -> bool:
        return bool(api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished")

    wait_for(finished, f"the campaign to finish\n{logs}")
    campaign = api.get(f"/api/campaigns/{campaign_id}").json()
    trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
    iterations = api.get(f"/api/campaigns/{campaign_id}/iterations").json()
    counted = Counter(
        (t["purpose"], t["run_key"], t["iteration"], t["policy_index"])
        for t in trials
        if t["counted"]
    )
    p = 6  # Lambda k = 2 * 3
    policies = [("policy", 0, i, m) for i in (1, 2) for m in range(p)]
    rewalks = [("rewalk", 0, i, k) for i in (0, 1, 2) for k in range(4)]
    assert sorted(counted) == sorted(policies + rewalks)
    assert set(counted.values()) == {1}, "a policy or a re-walk was counted twice"
    assert campaign["experiments"] == 2 * p == sum(i["n_policies"] for i in iterations)
    assert all(t["status"] == "succeeded" for t in trials if t["counted"])
    assert iterations[-1]["report"]["x_after"] == expected["values"]
    root = api.get(f"/api/campaigns/{campaign_id}/runs").json()[0]
    walked = [root["x0_fitness"], *(i["x_fitness"] for i in iterations)]
    assert walked == expected["x_fitness"]
    return list(trials)


def test_a_worker_killed_mid_trial_loses_nothing(shared_lab: Any, expected: dict[str, Any]) -> None:
    with shared_lab.client() as api:
        campaign_id = start(api)
        doomed = shared_lab.start_worker()
        wait_for(lambda: experiments(api, campaign_id) >= 2, "two results")
        doomed.send_signal(signal.SIGKILL)  # it holds the lease of the trial it is running
        doomed.wait(timeout=DEADLINE_S)
        shared_lab.start_worker()
        trials = check_counted_once_and_final(api, campaign_id, expected, shared_lab.logs())
        attempts = [a for t in trials for a in api.get(f"/api/trials/{t['id']}/attempts").json()]
    expired = [a for a in attempts if a["outcome"] == "expired"]
    # The killed worker held the lease of the walk it was running, and one more if it was still
    # uploading the walk before (a worker claims its next trial before it uploads the last).
    assert 1 <= len(expired) <= 2, attempts
    assert len({a["worker_id"] for a in expired}) == 1, "only the killed worker's leases expire"
    assert {a["outcome"] for a in attempts} == {"succeeded", "expired"}


def test_a_server_restarted_mid_campaign_loses_nothing(
    shared_lab: Any, expected: dict[str, Any]
) -> None:
    with shared_lab.client() as api:
        campaign_id = start(api)
        workers = [shared_lab.start_worker(), shared_lab.start_worker()]
        wait_for(lambda: experiments(api, campaign_id) >= 3, "three results")
    shared_lab.kill_server()
    shared_lab.start_server()
    with shared_lab.client() as api:
        check_counted_once_and_final(api, campaign_id, expected, shared_lab.logs())
    assert all(w.poll() is None for w in workers), "a worker died with the server"
