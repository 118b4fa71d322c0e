"""Operator scoring over the REST API, on SQLite and PostgreSQL: the queue, bad entries, roles,
idempotent submissions, conflicts, corrections with their audit trail, invalid runs, stale flags."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from backend.core.config import Settings
from backend.db.enums import CampaignStatus, Role, TrialStatus
from backend.db.models import Campaign, Iteration, Trial, TrialScore
from backend.db.session import session_scope
from backend.main import create_app
from backend.queue import leases as queue
from backend.schemas.operator import ScoreIn
from backend.schemas.spec import RealScoring
from backend.services import auth, scoring
from realrobot.support import LINE_TASK, Person, entry, next_trial, post


@pytest.fixture
def setup(
    person: Callable[[Role], Person],
    robot: Callable[[str], int],
    real_campaign: Callable[..., int],
) -> tuple[int, int, Person]:
    """Robot Nao-34 with a started real campaign (p = 2), and an operator."""
    robot_id = robot("Nao-34")
    return robot_id, real_campaign("Nao-34"), person(Role.operator)


def fitness_of(body: dict[str, Any]) -> float:
    """The campaign's default weights, applied to an entry."""
    weights = RealScoring()
    fell_penalty = weights.fall_penalty if body.get("fell") else 0.0
    distance_m, stability = float(body["distance_m"]), float(body["stability"])
    return (
        weights.distance_weight_per_m * distance_m
        + weights.stability_weight * stability
        - (fell_penalty)
    )


def state(url: str, campaign_id: int) -> tuple[int, int, list[tuple[int, int, str]], int]:
    """(experiments, closed iterations, [(iteration, policy, status)], number of entries)."""
    with session_scope(url) as session:
        campaign = session.get_one(Campaign, campaign_id)
        trials = session.execute(
            select(Trial.iteration, Trial.policy_index, Trial.status)
            .where(Trial.campaign_id == campaign_id)
            .order_by(Trial.id)
        ).all()
        entries = session.scalar(select(func.count(TrialScore.id))) or 0
        rows = [(int(i), int(m), str(status)) for i, m, status in trials]
        return campaign.experiments, campaign.iteration, rows, entries


def test_the_iterations_p_scores_advance_the_campaign(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    robot_id, campaign_id, operator = setup
    first = next_trial(api, operator, robot_id)
    assert first is not None
    assert (first["iteration"], first["position"], first["n_policies"]) == (1, 1, 2)
    assert first["task_text"] == "Walk straight for 20 s (nominal 0.15 m/s)."
    assert set(first["parameters"]) >= {"X_tot", "Z_sw", "ss_ratio"}
    body = entry(1.25, 6.0, fell=False, note="a little drift to the left")
    answer = post(api, operator, robot_id, first["id"], "score", body)
    assert answer.status_code == 200, answer.text
    done = answer.json()
    assert done["effect"] == "scored" and not done["iteration_closed"]
    assert done["trial"]["fitness"] == pytest.approx(fitness_of(body))
    assert done["trial"]["status"] == "scored"
    experiments, closed, _, _ = state(settings.database_url, campaign_id)
    assert (experiments, closed) == (0, 0)  # not told before the iteration is complete

    second = next_trial(api, operator, robot_id)
    assert second is not None and second["id"] == done["next_trial_id"]
    assert (second["iteration"], second["position"]) == (1, 2)
    body = entry(0.8, 9.0, fell=True)
    done = post(api, operator, robot_id, second["id"], "score", body).json()
    assert done["effect"] == "scored" and done["iteration_closed"]
    assert done["trial"]["status"] == "succeeded"
    assert [s["applied"] for s in done["trial"]["scores"]] == [True]
    experiments, closed, trials, _ = state(settings.database_url, campaign_id)
    assert (experiments, closed) == (2, 1)
    assert [t[2] for t in trials[:2]] == ["succeeded", "succeeded"]
    third = next_trial(api, operator, robot_id)
    assert third is not None and third["id"] == done["next_trial_id"]
    assert (third["iteration"], third["position"]) == (2, 1)
    assert "campaign advanced" in done["message"]

    # The last iteration's last score says the campaign is finished, and nothing waits.
    post(api, operator, robot_id, third["id"], "score", entry()).raise_for_status()
    fourth = next_trial(api, operator, robot_id)
    assert fourth is not None and (fourth["iteration"], fourth["position"]) == (2, 2)
    done = post(api, operator, robot_id, fourth["id"], "score", entry()).json()
    assert done["iteration_closed"] and done["next_trial_id"] is None
    assert done["message"].endswith(f"campaign #{campaign_id} is finished")
    assert next_trial(api, operator, robot_id) is None


def test_simulation_workers_never_claim_a_real_trial(
    settings: Settings, setup: tuple[int, int, Person]
) -> None:
    _, campaign_id, _ = setup
    policy = queue.QueuePolicy(settings.lease_s, settings.max_attempts, settings.max_proposals)
    with session_scope(settings.database_url) as session:
        user = auth.create_user(session, "sim-worker", Role.worker, None)
        worker = queue.register_worker(session, user.id, "w", "host")
        assert queue.claim(session, policy, worker.id, 10) == []
    _, _, trials, _ = state(settings.database_url, campaign_id)
    assert [status for _, _, status in trials] == ["awaiting_operator"] * 2


BAD_ENTRIES: list[tuple[dict[str, Any] | str, str, str]] = [
    (entry(distance_m=-0.5), "distance_m", "greater than or equal to 0"),
    (entry(distance_m="far"), "distance_m", "number"),
    (entry(distance_m="1.5"), "distance_m", "number"),
    (entry(stability=11), "stability", "scale [0, 10]"),
    (entry(stability=-1), "stability", "scale [0, 10]"),
    (entry(distance_m=250.0), "distance_m", "not plausible"),
    (entry(fell="yes"), "fell", "boolean"),
    ({k: v for k, v in entry().items() if k != "distance_m"}, "distance_m", "required"),
    (entry(idempotency_key="x"), "idempotency_key", "at least 8"),
    (entry(speed=3), "speed", "not permitted"),
    *(  # raw JSON: NaN and the infinities are not numbers a measurement can take
        (f'{{"idempotency_key": "raw-number", "distance_m": {d}, "stability": {s}}}', field, "")
        for raw in ("NaN", "Infinity", "-Infinity", "1e999")
        for d, s, field in ((raw, "5", "distance_m"), ("1", raw, "stability"))
    ),
]


def test_a_bad_entry_is_named_and_changes_nothing(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    robot_id, campaign_id, operator = setup
    head = next_trial(api, operator, robot_id)
    assert head is not None
    before = state(settings.database_url, campaign_id)
    for body, field, words in BAD_ENTRIES:
        answer = post(api, operator, robot_id, head["id"], "score", body)
        assert answer.status_code == 422, (body, answer.text)
        (error,) = answer.json()["detail"]
        assert error["loc"][-1] == field and words in error["msg"], (body, error)
    assert state(settings.database_url, campaign_id) == before


def test_a_trial_of_another_robot_or_out_of_turn_or_scored_is_refused(
    api: TestClient,
    settings: Settings,
    setup: tuple[int, int, Person],
    robot: Callable[[str], int],
    real_campaign: Callable[..., int],
) -> None:
    robot_id, campaign_id, operator = setup
    other_robot = robot("Nao-40")
    real_campaign("Nao-40")
    theirs = next_trial(api, operator, other_robot)
    mine = next_trial(api, operator, robot_id)
    assert theirs is not None and mine is not None
    before = state(settings.database_url, campaign_id)
    answer = post(api, operator, robot_id, theirs["id"], "score", entry())
    assert answer.status_code == 409
    assert "belongs to robot 'Nao-40', not 'Nao-34'" in answer.json()["detail"]
    second_id = mine["id"] + 1  # trials of one iteration are made in policy order
    answer = post(api, operator, robot_id, second_id, "score", entry())
    assert answer.status_code == 409
    assert f"run trial {mine['id']} first" in answer.json()["detail"]
    assert state(settings.database_url, campaign_id) == before

    assert post(api, operator, robot_id, mine["id"], "score", entry()).status_code == 200
    before = state(settings.database_url, campaign_id)
    answer = post(api, operator, robot_id, mine["id"], "score", entry(2.0, 8.0))
    assert answer.status_code == 409
    assert f"already scored by {operator.username}" in answer.json()["detail"]
    assert "send a correction" in answer.json()["detail"]
    assert state(settings.database_url, campaign_id) == before


def test_a_viewer_cannot_score_and_an_operator_cannot_create_campaigns(
    api: TestClient,
    settings: Settings,
    setup: tuple[int, int, Person],
    person: Callable[[Role], Person],
) -> None:
    robot_id, campaign_id, operator = setup
    viewer = person(Role.viewer)
    head = next_trial(api, operator, robot_id)
    assert head is not None
    before = state(settings.database_url, campaign_id)
    for action, body in (("score", entry()), ("invalidate", {"idempotency_key": "v" * 8})):
        answer = post(api, viewer, robot_id, head["id"], action, body)
        assert answer.status_code == 403
        assert "operator role" in answer.json()["detail"]
    assert state(settings.database_url, campaign_id) == before
    spec = {"name": "mine", "algorithm": "pg", "task": LINE_TASK}
    answer = api.post("/api/campaigns", json=spec, headers=operator.headers)
    assert answer.status_code == 403 and "scientist role" in answer.json()["detail"]
    handoff = {"source_campaign_id": campaign_id}
    answer = api.post(f"/api/robots/{robot_id}/handoff", json=handoff, headers=operator.headers)
    assert answer.status_code == 403
    answer = api.post("/api/robots", json={"name": "Nao-99"}, headers=operator.headers)
    assert answer.status_code == 403
    with session_scope(settings.database_url) as session:
        assert session.scalar(select(func.count(Campaign.id))) == 1


def test_a_double_submit_scores_once(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    robot_id, campaign_id, operator = setup
    head = next_trial(api, operator, robot_id)
    assert head is not None
    body = entry(1.0, 5.0)
    first = post(api, operator, robot_id, head["id"], "score", body)
    again = post(api, operator, robot_id, head["id"], "score", body)
    assert (first.status_code, again.status_code) == (200, 200)
    assert (first.json()["effect"], again.json()["effect"]) == ("scored", "replayed")
    assert len(again.json()["trial"]["scores"]) == 1
    reused = post(api, operator, robot_id, head["id"], "score", {**body, "distance_m": 2.0})
    assert reused.status_code == 409 and "already used" in reused.json()["detail"]
    assert state(settings.database_url, campaign_id)[3] == 1


def test_concurrent_submits_of_one_entry_score_once(
    settings: Settings, setup: tuple[int, int, Person], user_row: Callable[[int], Any]
) -> None:
    robot_id, campaign_id, operator = setup
    user = user_row(operator.user_id)
    with session_scope(settings.database_url) as session:
        head = scoring.next_trial(session, robot_id)
        assert head is not None
        trial_id = head.id
    body = ScoreIn.model_validate(entry(1.0, 5.0))
    effects: list[str] = []
    start = threading.Barrier(4)

    def submit() -> None:
        start.wait()
        with session_scope(settings.database_url) as session:
            effects.append(scoring.submit_score(session, robot_id, trial_id, user, body).effect)

    threads = [threading.Thread(target=submit) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert sorted(effects) == ["replayed", "replayed", "replayed", "scored"]
    assert state(settings.database_url, campaign_id)[3] == 1


def test_a_second_operator_on_the_same_trial_gets_a_conflict(
    api: TestClient,
    settings: Settings,
    setup: tuple[int, int, Person],
    person: Callable[[Role], Person],
) -> None:
    robot_id, campaign_id, alice = setup
    bob = person(Role.operator)
    head = next_trial(api, alice, robot_id)
    assert head is not None
    assert post(api, alice, robot_id, head["id"], "score", entry(1.0, 5.0)).status_code == 200
    before = state(settings.database_url, campaign_id)
    answer = post(api, bob, robot_id, head["id"], "score", entry(3.0, 2.0))
    assert answer.status_code == 409
    assert f"already scored by {alice.username}" in answer.json()["detail"]
    assert state(settings.database_url, campaign_id) == before


def test_corrections_keep_an_audit_trail_and_rewrite_only_an_open_iteration(
    api: TestClient,
    settings: Settings,
    setup: tuple[int, int, Person],
    person: Callable[[Role], Person],
) -> None:
    robot_id, _, alice = setup
    bob = person(Role.operator)
    first = next_trial(api, alice, robot_id)
    assert first is not None
    post(api, alice, robot_id, first["id"], "score", entry(1.0, 5.0))
    fixed = entry(1.4, 6.0, note="tape measure slipped")
    done = post(api, bob, robot_id, first["id"], "correct", fixed).json()
    assert done["effect"] == "corrected"
    assert done["trial"]["fitness"] == pytest.approx(fitness_of(fixed))
    assert done["trial"]["correction_rewrites_history"] is True
    old, new = done["trial"]["scores"]
    assert (old["operator"], new["operator"]) == (alice.username, bob.username)
    assert old["superseded_by_id"] == new["id"] and new["superseded_by_id"] is None
    assert old["created_at"] <= new["created_at"]
    assert old["distance_m"] == 1.0 and new["note"] == "tape measure slipped"

    second = next_trial(api, alice, robot_id)
    assert second is not None
    last = entry(0.5, 3.0)
    assert post(api, alice, robot_id, second["id"], "score", last).json()["iteration_closed"]
    with session_scope(settings.database_url) as session:
        closed = session.scalars(select(Iteration).where(Iteration.iteration == 1)).one()
        assert closed.mean_fitness == pytest.approx((fitness_of(fixed) + fitness_of(last)) / 2)
    late = entry(9.0, 10.0, note="remembered it wrong")
    done = post(api, alice, robot_id, first["id"], "correct", late).json()
    assert done["effect"] == "recorded_only" and "keeps fitness" in done["message"]
    assert done["trial"]["fitness"] == pytest.approx(fitness_of(fixed))
    assert done["trial"]["correction_rewrites_history"] is False
    trail = done["trial"]["scores"]
    assert [(s["distance_m"], s["applied"]) for s in trail] == [
        (1.0, False),
        (1.4, True),
        (9.0, False),
    ]
    queue = api.get(f"/api/operator/robots/{robot_id}/next", headers=alice.headers).json()
    assert queue["last_trial"]["id"] == first["id"]  # the latest entry, to correct again
    assert queue["on_robot"]["trial_id"] == second["id"]  # a correction runs nothing
    with session_scope(settings.database_url) as session:
        closed = session.scalars(select(Iteration).where(Iteration.iteration == 1)).one()
        assert closed.mean_fitness == pytest.approx((fitness_of(fixed) + fitness_of(last)) / 2)


def test_an_invalid_run_repeats_the_same_policy(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    robot_id, campaign_id, operator = setup
    head = next_trial(api, operator, robot_id)
    assert head is not None
    reason = {"idempotency_key": "battery-0001", "reason": "the battery died"}
    done = post(api, operator, robot_id, head["id"], "invalidate", reason).json()
    assert done["effect"] == "invalidated" and done["trial"]["status"] == "invalidated"
    again = next_trial(api, operator, robot_id)
    assert again is not None and again["id"] == done["next_trial_id"] != head["id"]
    same = ("iteration", "policy_index", "parameters")
    assert {k: again[k] for k in same} == {k: head[k] for k in same}
    assert again["proposal"] == 1
    # The robot has the invalid run's set loaded: the page marks the changes against it.
    queue = api.get(f"/api/operator/robots/{robot_id}/next", headers=operator.headers).json()
    assert queue["on_robot"] == {
        "trial_id": head["id"],
        "campaign_id": campaign_id,
        "parameters": head["parameters"],
    }
    assert queue["last_trial"] is None  # an invalid run is no score to correct
    with session_scope(settings.database_url) as session:
        assert session.get_one(Campaign, campaign_id).status == CampaignStatus.running
    assert post(api, operator, robot_id, again["id"], "score", entry()).status_code == 200


def test_a_trial_waiting_too_long_is_flagged_not_failed(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    robot_id, _, operator = setup
    head = next_trial(api, operator, robot_id)
    assert head is not None and head["stale"] is False  # the default: 15 minutes
    assert api.get("/api/operator/stale", headers=operator.headers).json() == []
    threading.Event().wait(0.1)
    hasty = settings.model_copy(update={"operator_stale_s": 0.05})
    with TestClient(create_app(hasty)) as api:
        head = next_trial(api, operator, robot_id)
        assert head is not None and head["stale"] is True
        assert head["status"] == TrialStatus.awaiting_operator
        stale = api.get("/api/operator/stale", headers=operator.headers).json()
        assert [t["id"] for t in stale] == [head["id"]]


def test_the_parameter_file_is_the_trials_set(
    api: TestClient, setup: tuple[int, int, Person]
) -> None:
    robot_id, campaign_id, operator = setup
    head = next_trial(api, operator, robot_id)
    assert head is not None
    answer = api.get(f"/api/operator/trials/{head['id']}/parameters.json", headers=operator.headers)
    assert answer.status_code == 200
    assert f"trial-{head['id']}-parameters.json" in answer.headers["content-disposition"]
    file = answer.json()
    assert file["format"] == "stridelab.parameters/1"
    assert (file["trial_id"], file["campaign_id"], file["robot"]) == (
        head["id"],
        campaign_id,
        "Nao-34",
    )
    assert file["parameters"] == head["parameters"] and file["task"]["kind"] == "line"


def test_a_finished_real_campaign_keeps_its_final_x_as_its_outcome(
    api: TestClient, settings: Settings, setup: tuple[int, int, Person]
) -> None:
    """No re-walks on a real robot: the outcome is the final X^i, not the best-scored trial."""
    robot_id, campaign_id, operator = setup
    scored = 0
    while (head := next_trial(api, operator, robot_id)) is not None:
        body = entry(2.0 + 0.5 * scored, 7.0)
        assert post(api, operator, robot_id, head["id"], "score", body).status_code == 200
        scored += 1
    kept = api.get(f"/api/campaigns/{campaign_id}/outcome", headers=operator.headers).json()
    iterations = api.get(f"/api/campaigns/{campaign_id}/iterations", headers=operator.headers)
    final = iterations.json()[-1]
    assert (kept["finished"], kept["rule"], kept["iteration"]) == (True, "final", 2)
    assert kept["parameters"] == final["report"]["x_after"] and kept["robot"] == "Nao-34"
    assert kept["fitness"] is None and kept["policies_mean_fitness"] == final["mean_fitness"]
