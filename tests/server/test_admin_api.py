"""The API behind the admin's page (users' roles and accounts, tokens and log-in sessions), the
paged trial list, a walk's top-down path, compressed answers, and `stridelab lab`'s port check
and the CLI's one-line errors."""

from __future__ import annotations

import os
import socket
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.session import session_scope
from backend.lab import PortTaken, check_port
from backend.services import auth
from server.support import SHORT_TASK

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def login(api: TestClient, username: str, password: str) -> str:
    answer = api.post("/api/auth/login", json={"username": username, "password": password})
    assert answer.status_code == 200, answer.text
    token: str = answer.json()["access_token"]
    return token


def test_an_admin_changes_roles_disables_users_and_ends_sessions(
    api: TestClient, settings: Settings
) -> None:
    with session_scope(settings.database_url) as session:
        auth.create_user(session, "root", Role.admin, "root-password")
    admin = bearer(login(api, "root", "root-password"))
    made = api.post(
        "/api/users",
        json={"username": "ops", "password": "ops-password", "role": "operator"},
        headers=admin,
    )
    assert made.status_code == 201
    user_id = made.json()["id"]
    ops_token = login(api, "ops", "ops-password")
    assert api.get("/api/users", headers=bearer(ops_token)).status_code == 403
    promoted = api.patch(f"/api/users/{user_id}", json={"role": "scientist"}, headers=admin)
    assert promoted.json()["role"] == "scientist"

    listed = api.get("/api/tokens", headers=admin).json()
    sessions = [t for t in listed if t["kind"] == "session"]
    assert {t["username"] for t in sessions} == {"root", "ops"}  # open log-in sessions
    ops_session = next(t for t in sessions if t["username"] == "ops")
    ended = api.delete(f"/api/tokens/{ops_session['id']}", headers=admin)
    assert ended.status_code == 200 and ended.json()["revoked_at"] is not None
    assert api.get("/api/auth/me", headers=bearer(ops_token)).status_code == 401
    listed = api.get("/api/tokens", headers=admin).json()
    assert ops_session["id"] not in [t["id"] for t in listed]  # an ended session leaves

    again = login(api, "ops", "ops-password")
    disabled = api.patch(f"/api/users/{user_id}", json={"active": False}, headers=admin)
    assert disabled.json()["active"] is False
    assert api.get("/api/auth/me", headers=bearer(again)).status_code == 401
    root_id = api.get("/api/auth/me", headers=admin).json()["id"]
    for change in ({"active": False}, {"role": "viewer"}):
        refused = api.patch(f"/api/users/{root_id}", json=change, headers=admin)
        assert refused.status_code == 409 and "yourself" in refused.text


def test_trials_come_in_pages_and_a_walk_has_a_path(
    api: TestClient,
    make_token: Callable[[Role], str],
    started_campaign: Callable[..., int],
    worker_id: int,
    settings: Settings,
) -> None:
    from backend.queue import leases as queue
    from backend.services.recordings import recording_meta
    from sim_worker.worker.contract import run_claimed

    campaign_id = started_campaign(task=SHORT_TASK)
    policy = queue.QueuePolicy(settings.lease_s, settings.max_attempts, settings.max_proposals)
    with session_scope(settings.database_url) as session:
        claim = queue.claim(session, policy, worker_id, 1)[0]
    outcome = run_claimed(claim)
    trial_id = claim.trial_id
    with session_scope(settings.database_url) as session:
        recording = outcome.recording.to_bytes()
        queue.submit_result(
            session,
            claim.trial_id,
            claim.lease_id,
            outcome.metrics,
            recording,
            recording_meta(recording),
        )
    viewer = bearer(make_token(Role.viewer))
    url = f"/api/campaigns/{campaign_id}/trials"
    everything = api.get(url, headers=viewer)
    total = int(everything.headers["X-Total-Count"])
    assert total == len(everything.json()) >= 2
    page = api.get(url, params={"order": "-id", "limit": 1}, headers=viewer)
    assert len(page.json()) == 1 and page.headers["X-Total-Count"] == str(total)
    assert page.json()[0]["id"] == max(t["id"] for t in everything.json())
    best = api.get(url, params={"order": "-fitness", "limit": 1}, headers=viewer).json()
    assert best[0]["id"] == trial_id  # the only one with a fitness

    path = api.get(f"/api/trials/{trial_id}/path", headers=viewer)
    assert path.status_code == 200, path.text
    body = path.json()
    assert body["e_m"] == pytest.approx(outcome.metrics.e_m)
    assert len(body["com_xy_m"]) == outcome.recording.n_frames
    assert len(body["intended_path_xy_m"]) >= 2
    assert api.get(f"/api/trials/{page.json()[0]['id']}/path", headers=viewer).status_code == 404


def test_large_answers_are_compressed(api: TestClient) -> None:
    answer = api.get("/api/openapi.json", headers={"Accept-Encoding": "gzip"})
    assert answer.status_code == 200 and answer.headers["content-encoding"] == "gzip"
    assert api.get("/api/health").headers.get("content-encoding") is None  # small: as is


def test_the_lab_checks_its_port_first() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(PortTaken, match=rf"port {port} .* in use.*--port.*STRIDELAB_PORT"):
            check_port("127.0.0.1", port)
        done = subprocess.run(
            [str(STRIDELAB), "lab", "--port", str(port), "--workers", "0"],
            capture_output=True,
            text=True,
            timeout=60,
            env={**os.environ, "STRIDELAB_VAR_DIR": "/nonexistent/never-made"},
        )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip().count("\n") == 0 and "STRIDELAB_PORT" in done.stderr


def test_cli_errors_are_one_line_that_says_what_to_do(tmp_path: Path) -> None:
    with socket.socket() as closed:
        closed.bind(("127.0.0.1", 0))
        url = f"http://127.0.0.1:{closed.getsockname()[1]}"  # nothing listens there
    env = {**os.environ, "STRIDELAB_SERVER": url, "STRIDELAB_TOKEN": "sl_whatever"}
    down = subprocess.run(
        [str(STRIDELAB), "campaign", "watch", "1"], env=env, capture_output=True, text=True
    )
    assert down.returncode == 2 and down.stderr.strip().count("\n") == 0
    assert f"cannot reach the lab at {url}" in down.stderr
    env.pop("STRIDELAB_TOKEN")
    missing = subprocess.run(
        [str(STRIDELAB), "campaign", "export", "1"], env=env, capture_output=True, text=True
    )
    assert missing.returncode == 2 and "no token: set STRIDELAB_TOKEN" in missing.stderr
