"""End to end: a shortened paper PG campaign through a real uvicorn server and two real worker
processes, followed live over server-sent events, ends with a best fitness above the initial."""

from __future__ import annotations

import json
import threading
from typing import Any

import httpx

from backend.schemas.spec import CampaignSpec
from server.support import DEADLINE_S, example_spec, wait_for
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial

N_ITER = 3
TASK: dict[str, Any] = {"kind": "circle", "duration_s": 4.0, "radius_m": 1.0, "speed_m_per_s": 0.15}


def follow_events(url: str, token: str, campaign_id: int, into: list[dict[str, Any]]) -> None:
    """Collect the campaign's SSE events until it finishes."""
    headers = {"Authorization": f"Bearer {token}"}
    path = f"{url}/api/campaigns/{campaign_id}/events?after=0"
    with httpx.stream("GET", path, headers=headers, timeout=120) as response:
        for line in response.iter_lines():
            if line.startswith("data: "):
                into.append(json.loads(line[6:]))
                if into[-1]["kind"] == "campaign" and into[-1]["status"] == "finished":
                    return


def test_a_paper_pg_campaign_finishes_through_the_server_and_two_workers(live_lab: Any) -> None:
    spec = example_spec("paper-pg.yaml", n_iter=N_ITER, task=TASK)
    with live_lab.client() as api:
        made = api.post("/api/campaigns", params={"start": "true"}, json=spec)
        assert made.status_code == 201, made.text
        campaign_id = made.json()["id"]
        events: list[dict[str, Any]] = []
        listener = threading.Thread(
            target=follow_events,
            args=(live_lab.url, live_lab.admin_token, campaign_id, events),
            daemon=True,
        )
        listener.start()
        workers = [live_lab.start_worker(), live_lab.start_worker()]

        def finished() -> dict[str, Any] | None:
            campaign: dict[str, Any] = api.get(f"/api/campaigns/{campaign_id}").json()
            return campaign if campaign["status"] == "finished" else None

        campaign = wait_for(finished, f"the campaign to finish\n{live_lab.logs()}")
        assert all(w.poll() is None for w in workers), live_lab.logs()
        iterations = api.get(f"/api/campaigns/{campaign_id}/iterations").json()
        trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
        done = [w["trials_done"] for w in api.get("/api/workers").json()]
        recording = api.get(f"/api/trials/{trials[0]['id']}/recording")
        csv_rows = api.get(f"/api/campaigns/{campaign_id}/export.csv").text.splitlines()
    listener.join(timeout=DEADLINE_S)

    p = 16  # Lambda k = 2 * 8
    rewalks = 4 * (N_ITER + 1)  # X^0 .. X^N_ITER, 4 held-out walks each (the default)
    assert [i["iteration"] for i in iterations] == list(range(1, N_ITER + 1))
    assert all(i["status"] == "closed" and i["n_policies"] == p for i in iterations)
    assert all(i["x_fitness"] is not None and i["x_fitness_sd"] >= 0 for i in iterations)
    assert len(trials) == N_ITER * p + rewalks and {t["status"] for t in trials} == {"succeeded"}
    assert sum(t["purpose"] == "rewalk" for t in trials) == rewalks
    assert campaign["experiments"] == N_ITER * p  # the re-walks are counted apart
    assert len(done) == 2 and all(n > 0 for n in done) and sum(done) == len(trials)
    assert len(csv_rows) == 1 + len(trials)
    walked = [e for e in events if e["kind"] == "rewalk"]
    assert sorted(e["iteration"] for e in walked) == list(range(N_ITER + 1))
    assert campaign["best_fitness"] == max(e["x_fitness"] for e in walked)  # the best set

    walk = Recording.from_bytes(recording.content)
    assert abs(walk.duration_s - TASK["duration_s"]) < 0.1 or walk.fall_time_s is not None

    changes = [(e["iteration"], e["status"]) for e in events if e["kind"] == "iteration"]
    assert changes == [(i, s) for i in range(1, N_ITER + 1) for s in ("open", "closed")]
    closed = [e for e in events if e["kind"] == "iteration" and e["status"] == "closed"]
    assert [e["n_policies"] for e in closed] == [i["n_policies"] for i in iterations]

    parsed = CampaignSpec.model_validate(spec)
    initial = {p.name: float(p.initial or 0.0) for p in parsed.complete_parameters()}
    initial_fitness = run_trial(
        initial, Task.model_validate(TASK), seed=0, weights=FitnessWeights(**spec["weights"])
    ).metrics.fitness
    assert campaign["best_walk_fitness"] > initial_fitness
    assert iterations[-1]["best_walk_fitness"] == campaign["best_walk_fitness"]
