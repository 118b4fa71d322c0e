"""Users, passwords, tokens and roles over the API."""

from __future__ import annotations

import secrets
from collections.abc import Callable
from datetime import timedelta
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.models import ApiToken, User
from backend.db.session import session_scope
from backend.db.types import utcnow
from backend.services import auth
from server.support import SHORT_TASK, bearer

SPEC = {"name": "c", "algorithm": "pg", "n_iter": 1, "task": SHORT_TASK}


def test_login_gives_a_token_and_passwords_are_hashed(
    api: TestClient, settings: Settings, make_token: Callable[[Role], str]
) -> None:
    make_token(Role.viewer)
    with session_scope(settings.database_url) as session:
        user = session.scalars(select(User)).one()
        assert user.password_hash is not None and user.password_hash.startswith("$argon2")
        assert "password-1" not in user.password_hash
        username = user.username
        assert all(len(t.token_sha256) == 64 for t in session.scalars(select(ApiToken)))
    wrong = api.post("/api/auth/login", json={"username": username, "password": "nope"})
    assert wrong.status_code == 401
    login = api.post("/api/auth/login", json={"username": username, "password": "password-1"})
    assert login.status_code == 200
    me = api.get("/api/auth/me", headers=bearer(login.json()["access_token"]))
    assert me.json()["username"] == username and me.json()["role"] == "viewer"


@pytest.mark.parametrize(
    ("role", "create", "read", "control_users"),
    [
        (Role.admin, 201, 200, 200),
        (Role.scientist, 201, 200, 403),
        (Role.operator, 403, 200, 403),
        (Role.viewer, 403, 200, 403),
        (Role.worker, 403, 403, 403),
    ],
)
def test_every_write_needs_the_right_role(
    api: TestClient,
    make_token: Callable[[Role], str],
    role: Role,
    create: int,
    read: int,
    control_users: int,
) -> None:
    headers = bearer(make_token(role))
    assert api.post("/api/campaigns", json=SPEC, headers=headers).status_code == create
    assert api.get("/api/campaigns", headers=headers).status_code == read
    assert api.get("/api/users", headers=headers).status_code == control_users
    robot = api.post("/api/robots", json={"name": f"Nao-{role}"}, headers=headers)
    assert robot.status_code == (201 if role in (Role.admin, Role.scientist) else 403)


def test_no_token_bad_token_and_revoked_token_are_refused(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    assert api.get("/api/campaigns").status_code == 401
    assert api.get("/api/campaigns", headers=bearer("sl_not-a-token")).status_code == 401
    token = make_token(Role.scientist)
    made = api.post("/api/tokens", json={"name": "script"}, headers=bearer(token))
    assert made.status_code == 201
    script = made.json()["token"]
    assert api.get("/api/campaigns", headers=bearer(script)).status_code == 200
    revoked = api.delete(f"/api/tokens/{made.json()['info']['id']}", headers=bearer(token))
    assert revoked.status_code == 200
    assert api.get("/api/campaigns", headers=bearer(script)).status_code == 401


def test_an_admin_makes_worker_tokens_that_only_reach_the_queue(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    admin = bearer(make_token(Role.admin))
    body = {"name": "w", "for_new_user": "worker-7", "role": "worker"}
    made = api.post("/api/tokens", json=body, headers=admin)
    assert made.status_code == 201
    worker = bearer(made.json()["token"])
    assert api.post("/api/workers", json={"name": "w7"}, headers=worker).status_code == 201
    assert api.post("/api/campaigns", json=SPEC, headers=worker).status_code == 403
    scientist = bearer(make_token(Role.scientist))
    assert api.post("/api/tokens", json=body, headers=scientist).status_code == 403
    assert api.post("/api/workers", json={"name": "x"}, headers=scientist).status_code == 403


def _login(api: TestClient, username: str, password: str) -> Any:
    return api.post("/api/auth/login", json={"username": username, "password": password})


def _new_user(settings: Settings, role: Role = Role.scientist) -> str:
    with session_scope(settings.database_url) as session:
        return auth.create_user(session, f"u-{secrets.token_hex(3)}", role, "password-1").username


def test_a_logged_out_token_gets_401(api: TestClient, settings: Settings) -> None:
    username = _new_user(settings)
    token = _login(api, username, "password-1").json()["access_token"]
    other = _login(api, username, "password-1").json()["access_token"]
    assert api.get("/api/campaigns", headers=bearer(token)).status_code == 200
    out = api.post("/api/auth/logout", headers=bearer(token))
    assert out.status_code == 200 and out.json()["revoked_at"] is not None
    assert api.get("/api/campaigns", headers=bearer(token)).status_code == 401
    assert api.get("/api/auth/me", headers=bearer(token)).status_code == 401
    assert api.post("/api/auth/logout", headers=bearer(token)).status_code == 401
    assert api.get("/api/auth/me", headers=bearer(other)).status_code == 200  # only that one


def test_log_out_refuses_an_api_token(api: TestClient, make_token: Callable[[Role], str]) -> None:
    token = make_token(Role.scientist)
    refused = api.post("/api/auth/logout", headers=bearer(token))
    assert refused.status_code == 409 and "/api/tokens" in refused.json()["detail"]
    assert api.get("/api/campaigns", headers=bearer(token)).status_code == 200


def test_log_ins_do_not_pile_up_session_rows(api: TestClient, settings: Settings) -> None:
    username = _new_user(settings)
    for _ in range(5):
        token = _login(api, username, "password-1").json()["access_token"]
        assert api.post("/api/auth/logout", headers=bearer(token)).status_code == 200
    with session_scope(settings.database_url) as session:
        expired = session.scalars(select(ApiToken).where(ApiToken.kind == TokenKind.session))
        next(iter(expired)).expires_at = utcnow() - timedelta(seconds=1)
    _login(api, username, "password-1")
    with session_scope(settings.database_url) as session:
        rows = session.scalars(select(ApiToken).where(ApiToken.kind == TokenKind.session)).all()
    assert len(rows) == 1 and rows[0].revoked_at is None  # the ended ones were deleted


def test_you_change_your_own_password_with_the_current_one(
    api: TestClient, settings: Settings
) -> None:
    username = _new_user(settings)
    mine = bearer(_login(api, username, "password-1").json()["access_token"])
    elsewhere = bearer(_login(api, username, "password-1").json()["access_token"])
    change = {"current_password": "wrong-one", "new_password": "a-new-password"}
    wrong = api.post("/api/auth/password", json=change, headers=mine)
    assert wrong.status_code == 422 and wrong.json()["detail"][0]["loc"] == [
        "body",
        "current_password",
    ]
    short = api.post(
        "/api/auth/password",
        json={"current_password": "password-1", "new_password": "short"},
        headers=mine,
    )
    assert short.status_code == 422 and short.json()["detail"][0]["loc"][-1] == "new_password"
    change["current_password"] = "password-1"
    done = api.post("/api/auth/password", json=change, headers=mine)
    assert done.status_code == 200 and done.json() == {"sessions_ended": 1}
    assert _login(api, username, "password-1").status_code == 401
    assert _login(api, username, "a-new-password").status_code == 200
    assert api.get("/api/auth/me", headers=mine).status_code == 200  # this session goes on
    assert api.get("/api/auth/me", headers=elsewhere).status_code == 401  # the others end
    with session_scope(settings.database_url) as session:
        stored = session.scalar(select(User.password_hash).where(User.username == username))
        assert stored is not None and stored.startswith("$argon2")


def test_wrong_current_passwords_are_throttled_as_log_ins(
    api: TestClient, settings: Settings
) -> None:
    username = _new_user(settings)
    mine = bearer(_login(api, username, "password-1").json()["access_token"])
    change = {"current_password": "wrong-one", "new_password": "a-new-password"}
    answers = [
        api.post("/api/auth/password", json=change, headers=mine).status_code
        for _ in range(settings.login_failures_per_user + 1)
    ]
    assert answers[:-1] == [422] * settings.login_failures_per_user and answers[-1] == 429


def test_a_token_only_account_has_no_password_to_change(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    admin = bearer(make_token(Role.admin))
    body = {"name": "w", "for_new_user": "script-1", "role": "operator"}
    script = bearer(api.post("/api/tokens", json=body, headers=admin).json()["token"])
    change = {"current_password": "anything", "new_password": "a-new-password"}
    assert api.post("/api/auth/password", json=change, headers=script).status_code == 409


def test_an_admin_resets_a_password(
    api: TestClient, settings: Settings, make_token: Callable[[Role], str]
) -> None:
    username = _new_user(settings, Role.operator)
    theirs = bearer(_login(api, username, "password-1").json()["access_token"])
    users = api.get("/api/users", headers=bearer(make_token(Role.admin))).json()
    user_id = next(u["id"] for u in users if u["username"] == username)
    path = f"/api/users/{user_id}/password"
    assert api.post(path, json={}, headers=theirs).status_code == 403
    admin = bearer(make_token(Role.admin))
    reset = api.post(path, json={}, headers=admin)
    assert reset.status_code == 200, reset.text
    password = reset.json()["password"]
    assert len(password) >= 12 and reset.json()["sessions_ended"] == 1
    assert api.get("/api/auth/me", headers=theirs).status_code == 401
    assert _login(api, username, "password-1").status_code == 401
    assert _login(api, username, password).status_code == 200
    chosen = api.post(path, json={"new_password": "chosen-by-admin"}, headers=admin)
    assert chosen.status_code == 200 and chosen.json()["password"] is None
    assert _login(api, username, "chosen-by-admin").status_code == 200
    short = api.post(path, json={"new_password": "short"}, headers=admin)
    assert short.status_code == 422 and short.json()["detail"][0]["loc"][-1] == "new_password"
    assert api.post("/api/users/999999/password", json={}, headers=admin).status_code == 404
