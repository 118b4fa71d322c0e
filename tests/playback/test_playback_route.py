"""The playback routes: a stored trial's walk, a real-robot trial's commanded gait, comparisons."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any
from urllib.parse import parse_qs, urlsplit

import pytest
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.models import Recording as RecordingRow
from backend.db.session import session_scope
from backend.main import create_app

from .viser_file import decode_viser_file
from .walks import WALK_S, short_walk

TASK = {"kind": "circle", "duration_s": WALK_S}


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def start_campaign(api: TestClient, token: str, **spec: Any) -> list[int]:
    """Create and start a campaign; the ids of its first trials."""
    body = {"name": "playback", "algorithm": "pg", "task": TASK, **spec}
    answer = api.post("/api/campaigns", json=body, params={"start": True}, headers=bearer(token))
    assert answer.status_code == 201, answer.text
    trials = api.get(f"/api/campaigns/{answer.json()['id']}/trials", headers=bearer(token))
    assert trials.status_code == 200, trials.text
    return [t["id"] for t in trials.json()]


def store_recording(settings: Settings, trial_id: int, seed: int) -> None:
    data = short_walk(seed).to_bytes()
    with session_scope(settings.database_url) as session:
        session.add(
            RecordingRow(
                trial_id=trial_id,
                kind="simulated",
                data=data,
                size_bytes=len(data),
                duration_s=short_walk(seed).duration_s,
                n_frames=short_walk(seed).n_frames,
            )
        )


@pytest.fixture
def scientist(make_token: Callable[[Role], str]) -> str:
    return make_token(Role.scientist)


def test_stored_trial_plays_back_and_is_cached(
    api: TestClient, settings: Settings, scientist: str, make_token: Callable[[Role], str]
) -> None:
    trial_id = start_campaign(api, scientist)[0]
    url = f"/api/trials/{trial_id}/playback.viser"
    viewer = make_token(Role.viewer)
    assert api.get(url, headers=bearer(viewer)).status_code == 404  # not run yet
    store_recording(settings, trial_id, seed=1)
    assert api.get(url).status_code == 401
    assert api.get(url, params={"token": "nope"}).status_code == 401
    assert api.get(url, headers=bearer(make_token(Role.worker))).status_code == 403
    # A session or API token never goes in the URL ...
    assert api.get(url, params={"token": viewer}).status_code == 401
    # ... viser's client fetches the file with a link's one-file token.
    link = api.post("/api/playback/links", json={"trial_ids": [trial_id]}, headers=bearer(viewer))
    assert link.status_code == 201, link.text
    token = parse_qs(urlsplit(link.json()["file_url"]).query)["token"][0]
    answer = api.get(link.json()["file_url"], headers={"Origin": "null"})
    assert answer.status_code == 200, answer.text
    # The dashboard's sandboxed viser frame (an opaque origin) may read it.
    assert answer.headers["Access-Control-Allow-Origin"] == "*"
    playback = decode_viser_file(answer.content)
    assert playback.duration_s == pytest.approx(short_walk(1).duration_s, abs=1e-9)
    assert f"/trial_{trial_id}/robot/torso" in playback.created()
    cached = list((settings.var_dir / "playback").glob("*.viser"))
    assert [p.read_bytes() for p in cached] == [answer.content]
    again = api.get(url, headers={**bearer(viewer), "If-None-Match": answer.headers["ETag"]})
    assert again.status_code == 304
    # The link opens its own camera only; a viewer's bearer token, any.
    assert api.get(url, params={"token": token, "camera": "free"}).status_code == 401
    free = api.get(url, params={"camera": "free"}, headers=bearer(viewer))
    assert free.status_code == 200 and free.headers["ETag"] != answer.headers["ETag"]
    bad = api.get(url, params={"token": token, "camera": "orbit"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["query", "camera"]


def test_real_robot_trial_plays_back_its_commanded_gait(api: TestClient, scientist: str) -> None:
    robot = api.post("/api/robots", json={"name": "nao-7"}, headers=bearer(scientist))
    assert robot.status_code == 201, robot.text
    trial_id = start_campaign(api, scientist, robot_kind="real", robot_name="nao-7")[0]
    answer = api.get(f"/api/trials/{trial_id}/playback.viser", headers=bearer(scientist))
    assert answer.status_code == 200, answer.text
    playback = decode_viser_file(answer.content)
    assert playback.duration_s == pytest.approx(WALK_S)
    label = playback.created()[f"/trial_{trial_id}/label"]["props"]["text"]
    assert label == f"trial {trial_id} (commanded)"


def test_two_trials_play_on_one_timeline(
    api: TestClient, settings: Settings, scientist: str
) -> None:
    first, second = start_campaign(api, scientist)[:2]
    store_recording(settings, first, seed=1)
    store_recording(settings, second, seed=2)
    answer = api.get(
        "/api/playback/compare.viser",
        params={"trial_ids": f"{first},{second}", "offset_m": 1.0},
        headers=bearer(scientist),
    )
    assert answer.status_code == 200, answer.text
    playback = decode_viser_file(answer.content)
    created = playback.created()
    assert {f"/trial_{first}/robot/torso", f"/trial_{second}/robot/torso"} <= set(created)
    for trial_ids in ("1", "1,x", "1,1", "1,2,3,4,5"):
        bad = api.get(
            "/api/playback/compare.viser",
            params={"trial_ids": trial_ids},
            headers=bearer(scientist),
        )
        assert bad.status_code == 422, trial_ids
        assert bad.json()["detail"][0]["loc"] == ["query", "trial_ids"]
    missing = api.get(
        "/api/playback/compare.viser",
        params={"trial_ids": f"{first},999999"},
        headers=bearer(scientist),
    )
    assert missing.status_code == 404 and "999999" in missing.text


def test_the_cache_is_bounded_its_offsets_normalised_and_a_link_fixes_them(
    settings: Settings, make_token: Callable[[Role], str]
) -> None:
    """Offsets a few millimetres apart share one file; new files evict the least recently used
    past the byte budget; a link's token opens its own offset and camera only."""
    cache = settings.var_dir / "playback"
    with TestClient(create_app(settings)) as probe:  # one file's size, to set the budget by
        scientist = make_token(Role.scientist)
        first, second = start_campaign(probe, scientist)[:2]
        store_recording(settings, first, seed=1)
        store_recording(settings, second, seed=2)
        compare = "/api/playback/compare.viser"
        pair = f"{first},{second}"
        one = probe.get(compare, params={"trial_ids": pair}, headers=bearer(scientist))
        assert one.status_code == 200, one.text
        file_bytes = len(one.content)
    budget = int(file_bytes * 2.5)
    bounded = settings.model_copy(update={"playback_cache_bytes": budget})
    with TestClient(create_app(bounded)) as api:
        near = [
            api.get(compare, params={"trial_ids": pair, "offset_m": o}, headers=bearer(scientist))
            for o in (1.0, 1.004, 0.996)
        ]
        assert {a.headers["ETag"] for a in near} == {near[0].headers["ETag"]}
        for offset in (2.0, 3.0, 4.0, 5.0):
            answer = api.get(
                compare, params={"trial_ids": pair, "offset_m": offset}, headers=bearer(scientist)
            )
            assert answer.status_code == 200
            files = list(cache.glob("*.viser"))
            assert sum(p.stat().st_size for p in files) <= budget, [p.stat() for p in files]
            assert f"{answer.headers['ETag'].strip(chr(34))}.viser" in {p.name for p in files}
        link = api.post(
            "/api/playback/links",
            json={"trial_ids": [first, second], "offset_m": 0.5},
            headers=bearer(scientist),
        )
        assert link.status_code == 201, link.text
        query = parse_qs(urlsplit(link.json()["file_url"]).query)
        assert query["offset_m"] == ["0.50"]
        token = query["token"][0]
        opens = {"trial_ids": pair, "token": token, "camera": "free"}
        assert api.get(compare, params={**opens, "offset_m": 0.51}).status_code == 200
        assert api.get(compare, params={**opens, "offset_m": 1.0}).status_code == 401
        assert (
            api.get(compare, params={**opens, "offset_m": 0.5, "camera": "follow"}).status_code
            == 401
        )
