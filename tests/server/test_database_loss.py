"""PostgreSQL connections that die in the pool (a database restart): the request that meets one
is a 503 that says to try again, never a 500, and the next request works on a renewed pool."""

from __future__ import annotations

from pathlib import Path

import psycopg
from fastapi.testclient import TestClient
from sqlalchemy.engine import make_url

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.session import engine_for, session_scope
from backend.main import create_app
from backend.services import auth
from server.support import bearer


def kill_other_backends(url: str) -> int:
    """Terminate every other connection to the database at ``url``; how many there were."""
    plain = make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)
    with psycopg.connect(plain, autocommit=True) as connection:
        query = (
            "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity"
            " WHERE datname = current_database() AND pid <> pg_backend_pid()"
        )
        row = connection.execute(query).fetchone()
    assert row is not None
    return int(row[0])


def test_a_dead_pooled_connection_is_one_503_then_the_pool_is_renewed(
    pg_database: str, tmp_path: Path
) -> None:
    settings = Settings(database_url=pg_database, var_dir=tmp_path, static_dir=tmp_path / "none")
    with session_scope(pg_database) as session:
        user = auth.create_user(session, "loss-viewer", Role.viewer, None)
        token = auth.issue_token(session, user, "test", TokenKind.api).token
    try:
        with TestClient(create_app(settings)) as api:
            assert api.get("/api/campaigns", headers=bearer(token)).status_code == 200
            assert kill_other_backends(pg_database) >= 1  # the pooled ones, the listener's
            lost = api.get("/api/campaigns", headers=bearer(token))
            assert lost.status_code == 503, lost.text
            assert lost.headers["Retry-After"] == "1"
            assert "try again" in lost.json()["detail"]
            assert api.get("/api/campaigns", headers=bearer(token)).status_code == 200
    finally:
        engine_for(pg_database).dispose()  # no dead connection is left to the next test
