"""Lineage and housekeeping: a branch records its parent (both directions); rename, notes, tags,
archive (hidden from the list, kept) and moving a campaign into or out of a study."""

from __future__ import annotations

from collections.abc import Callable

from fastapi.testclient import TestClient

from backend.db.enums import Role
from server.support import SHORT_TASK, bearer

SPEC = {"name": "parent", "algorithm": "pg", "n_iter": 1, "task": SHORT_TASK}


def test_a_branch_records_its_parent_both_ways(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist = bearer(make_token(Role.scientist))
    parent = api.post("/api/campaigns", json=SPEC, headers=scientist).json()["id"]
    made = api.post(
        "/api/campaigns",
        params={"parent_id": parent},
        json={**SPEC, "name": "child"},
        headers=scientist,
    )
    assert made.status_code == 201 and made.json()["parent_id"] == parent
    child = made.json()["id"]
    down = api.get(f"/api/campaigns/{parent}/lineage", headers=scientist).json()
    assert down == {"parent": None, "children": [{"id": child, "name": "child", "kind": "branch"}]}
    up = api.get(f"/api/campaigns/{child}/lineage", headers=scientist).json()
    assert up == {"parent": {"id": parent, "name": "parent", "kind": "branch"}, "children": []}
    unknown = api.post("/api/campaigns", params={"parent_id": 999999}, json=SPEC, headers=scientist)
    assert unknown.status_code == 422 and unknown.json()["detail"][0]["loc"][-1] == "parent_id"


def test_rename_annotate_tag_archive_and_move_to_a_study(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist = bearer(make_token(Role.scientist))
    campaign_id = api.post("/api/campaigns", json=SPEC, headers=scientist).json()["id"]
    path = f"/api/campaigns/{campaign_id}"
    study = api.post("/api/studies", json={"name": "s", "description": ""}, headers=scientist)
    change = {
        "name": "renamed",
        "notes": "left knee loose",
        "tags": ["knee", "v2", "knee"],
        "study_id": study.json()["id"],
    }
    edited = api.patch(path, json=change, headers=scientist)
    assert edited.status_code == 200, edited.text
    got = edited.json()
    assert (got["name"], got["notes"], got["tags"]) == (
        "renamed",
        "left knee loose",
        ["knee", "v2"],
    )
    assert got["study_id"] == study.json()["id"] and got["archived_at"] is None
    assert api.patch(path, json={"study_id": None}, headers=scientist).json()["study_id"] is None
    assert api.patch(path, json={}, headers=scientist).json()["name"] == "renamed"  # unchanged

    archived = api.patch(path, json={"archived": True}, headers=scientist).json()
    assert archived["archived_at"] is not None
    listed = [c["id"] for c in api.get("/api/campaigns", headers=scientist).json()]
    assert campaign_id not in listed  # hidden from the list
    assert api.get(path, headers=scientist).status_code == 200  # kept
    everything = api.get("/api/campaigns", params={"archived": True}, headers=scientist).json()
    assert campaign_id in [c["id"] for c in everything]
    api.patch(path, json={"archived": False}, headers=scientist)
    assert campaign_id in [c["id"] for c in api.get("/api/campaigns", headers=scientist).json()]

    for bad, field in (
        ({"study_id": 999999}, "study_id"),
        ({"tags": ["x" * 41]}, "tags"),
        ({"name": ""}, "name"),
        ({"colour": "red"}, "colour"),
    ):
        refused = api.patch(path, json=bad, headers=scientist)
        assert refused.status_code == 422 and field in refused.json()["detail"][0]["loc"], bad
    viewer = bearer(make_token(Role.viewer))
    assert api.patch(path, json={"name": "x"}, headers=viewer).status_code == 403
