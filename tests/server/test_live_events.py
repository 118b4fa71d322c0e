"""Live events carry what changed (typed by backend.schemas.events), and the campaign's trial and
iteration lists take ``?after=`` (rows new since a page) and name the event they are current to."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from fastapi.testclient import TestClient

from backend.api.routes.events import _read
from backend.core.config import Settings
from backend.db.enums import Role
from backend.schemas.events import LiveEvent
from server.support import SHORT_TASK, bearer, metrics

SPEC = {
    "name": "live",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],  # p = 2 policies an iteration
    "n_iter": 2,
    "task": SHORT_TASK,
    "rewalks": 1,
}


class Lab:
    """A started campaign, and a worker that walks every queued trial with made-up fitness."""

    def __init__(self, api: TestClient, make_token: Callable[[Role], str]) -> None:
        self.api = api
        self.scientist = bearer(make_token(Role.scientist))
        self.worker = bearer(make_token(Role.worker))
        made = api.post(
            "/api/campaigns", params={"start": "true"}, json=SPEC, headers=self.scientist
        )
        self.id: int = made.json()["id"]
        self.path = f"/api/campaigns/{self.id}"
        self.worker_id = api.post("/api/workers", json={"name": "w"}, headers=self.worker).json()[
            "id"
        ]
        self.fitness: dict[int, float] = {}

    def walk_all(self, fell: bool = False) -> list[int]:
        """Walk every trial queued now (falling, if ``fell``); their ids."""
        body = {"worker_id": self.worker_id, "limit": 16}
        claimed = self.api.post("/api/queue/claim", json=body, headers=self.worker).json()
        for n, trial in enumerate(claimed):
            self.fitness[trial["trial_id"]] = fitness = 0.25 + 0.125 * n + 0.01 * len(self.fitness)
            answer = self.api.post(
                f"/api/queue/trials/{trial['trial_id']}/result",
                json={"lease_id": trial["lease_id"], "metrics": metrics(fitness, fell=fell)},
                headers=self.worker,
            )
            assert answer.status_code == 200, answer.text
        return [t["trial_id"] for t in claimed]

    def get(self, what: str, **params: Any) -> Any:
        answer = self.api.get(f"{self.path}/{what}", params=params, headers=self.scientist)
        assert answer.status_code == 200, answer.text
        return answer


def events_of(settings: Settings, campaign_id: int, after: int = 0) -> list[Any]:
    """The campaign's events as its SSE stream sends them, each read as a LiveEvent."""
    return [
        LiveEvent.model_validate(e).root for e in _read(settings.database_url, after, campaign_id)
    ]


def test_events_carry_the_new_state_of_what_changed(
    api: TestClient, make_token: Callable[[Role], str], settings: Settings
) -> None:
    lab = Lab(api, make_token)
    walked = lab.walk_all() + lab.walk_all() + lab.walk_all()  # the last: X^2's re-walk
    events = events_of(settings, lab.id)
    kinds = [e.kind for e in events]
    assert kinds[:3] == ["campaign", "campaign", "iteration"] and kinds[-1] == "campaign"
    assert [e.status for e in events if e.kind == "campaign"] == ["draft", "running", "finished"]

    iterations = {(i["run_key"], i["iteration"]): i for i in lab.get("iterations").json()}
    changes = [(e.iteration, e.status) for e in events if e.kind == "iteration"]
    assert changes == [(1, "open"), (1, "closed"), (2, "open"), (2, "closed")]
    for event in (e for e in events if e.kind == "iteration"):
        row = iterations[(event.run, event.iteration)]
        assert event.n_policies == row["n_policies"] == 2
        if event.status == "closed":
            assert (event.mean_fitness, event.best_walk_fitness) == (
                row["mean_fitness"],
                row["best_walk_fitness"],
            )
            sent = event.model_dump(mode="json")  # as the stream sends it, against the row's JSON
            assert event.experiments == row["experiments"] and sent["report"] == row["report"]
        else:
            assert event.report is None and event.mean_fitness is None

    trials = {t["id"]: t for t in lab.get("trials").json()}
    trial_events = [e for e in events if e.kind == "trial"]
    assert sorted(e.trial_id for e in trial_events) == sorted(walked)
    for event in trial_events:
        row = trials[event.trial_id]
        assert event.status == "succeeded" and event.fitness == lab.fitness[event.trial_id]
        sent = event.model_dump(mode="json")
        assert sent["metrics"] == row["metrics"] and event.purpose == row["purpose"]
        assert (event.run, event.iteration, event.policy_index) == (
            row["run_key"],
            row["iteration"],
            row["policy_index"],
        )
        assert event.counted == row["counted"] and event.attempts == row["attempts"] == 1

    rewalks = [e for e in events if e.kind == "rewalk"]
    assert [e.iteration for e in rewalks] == [0, 1, 2]
    assert rewalks[1].x_fitness == iterations[(0, 1)]["x_fitness"]
    assert all(e.campaign_id == lab.id for e in events)
    assert [e.id for e in events] == sorted(e.id for e in events)


def test_lists_after_a_cursor_return_only_the_new_rows(
    api: TestClient, make_token: Callable[[Role], str], settings: Settings
) -> None:
    lab = Lab(api, make_token)
    trials = lab.get("trials", order="-id", limit=40)
    newest = trials.json()[0]["id"]
    nothing = lab.get("trials", after=newest)
    assert nothing.json() == [] and nothing.headers["X-Total-Count"] == "0"
    iterations = lab.get("iterations")
    opened = max(i["id"] for i in iterations.json())
    assert lab.get("iterations", after=opened).json() == []

    lab.walk_all()  # iteration 1 closes: iteration 2's policies and X^1's re-walk are queued
    new = lab.get("trials", after=newest)
    assert {(t["iteration"], t["purpose"]) for t in new.json()} == {(2, "policy"), (1, "rewalk")}
    assert len(new.json()) == 3 and int(new.headers["X-Total-Count"]) == 3
    assert all(t["id"] > newest for t in new.json())
    assert [t["id"] for t in lab.get("trials", after=newest, purpose="policy").json()] == [
        t["id"] for t in new.json() if t["purpose"] == "policy"
    ]
    assert [i["iteration"] for i in lab.get("iterations", after=opened).json()] == [2]
    assert [i["iteration"] for i in lab.get("iterations", after=0).json()] == [1, 2]

    # the events after a list's X-Last-Event-Id hold every change the list was read without
    cursor = int(iterations.headers["X-Last-Event-Id"])
    since = events_of(settings, lab.id, after=cursor)
    assert {e.kind for e in since} == {"trial", "iteration", "rewalk"}
    assert not events_of(settings, lab.id, after=int(new.headers["X-Last-Event-Id"]))

    for what in ("trials", "iterations", "trial-points"):
        refused = api.get(f"{lab.path}/{what}", params={"after": -1}, headers=lab.scientist)
        assert refused.status_code == 422
        assert refused.json()["detail"][0]["loc"] == ["query", "after"]


def test_trial_points_are_the_policy_trials_with_what_the_scatter_draws(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    lab = Lab(api, make_token)
    queued = lab.get("trial-points").json()
    assert [(p["fitness"], p["fell"]) for p in queued] == [(None, False), (None, False)]
    newest = queued[-1]["id"]
    lab.walk_all()  # iteration 1's policies (and X^0's re-walk) walk
    lab.walk_all(fell=True)  # iteration 2's policies (and X^1's re-walk) fall
    policies = lab.get("trials", purpose="policy").json()
    points = lab.get("trial-points")
    assert int(points.headers["X-Last-Event-Id"]) > 0
    drawn = ("id", "run_key", "iteration", "policy_index", "fitness")
    assert [tuple(p[k] for k in drawn) for p in points.json()] == [
        tuple(t[k] for k in drawn) for t in policies
    ]
    assert len(policies) == 4 and None not in (p["fitness"] for p in points.json())
    assert [p["fell"] for p in points.json()] == [t["metrics"]["fell"] for t in policies]
    assert [p["fell"] for p in points.json()] == [False, False, True, True]
    after = lab.get("trial-points", after=newest).json()
    assert [p["id"] for p in after] == [t["id"] for t in policies if t["id"] > newest]
    assert [p["iteration"] for p in after] == [2, 2]


def test_a_trial_put_back_in_the_queue_emits_its_new_state(
    api: TestClient, make_token: Callable[[Role], str], settings: Settings
) -> None:
    lab = Lab(api, make_token)
    body = {"worker_id": lab.worker_id, "limit": 2}
    failed, released = api.post("/api/queue/claim", json=body, headers=lab.worker).json()
    for trial, end, extra in (
        (failed, "failure", {"error": "the walk crashed"}),
        (released, "release", {}),
    ):
        answer = api.post(
            f"/api/queue/trials/{trial['trial_id']}/{end}",
            json={"lease_id": trial["lease_id"], **extra},
            headers=lab.worker,
        )
        assert answer.status_code == 200, answer.text
    changes = {e.trial_id: e for e in events_of(settings, lab.id) if e.kind == "trial"}
    assert sorted(changes) == sorted([failed["trial_id"], released["trial_id"]])
    requeued, handed_back = changes[failed["trial_id"]], changes[released["trial_id"]]
    assert (requeued.status, requeued.failures, requeued.error) == ("queued", 1, "the walk crashed")
    assert (handed_back.status, handed_back.failures, handed_back.attempts) == ("queued", 0, 1)
