"""docker-compose.yml (no Docker engine here): the file parses, its services hang together, and
each image entry point is a `stridelab` command that works, run the way compose runs it."""

from __future__ import annotations

import os
import re
import secrets
import subprocess
from pathlib import Path
from typing import Any

import yaml
from sqlalchemy import select

from backend.db.enums import Role
from backend.db.models import User
from backend.db.session import session_scope
from backend.services import auth

ROOT = Path(__file__).resolve().parents[2]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"


def compose() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    return data


def test_the_compose_file_hangs_together() -> None:
    data = compose()
    services = data["services"]
    assert set(services) == {"db", "init", "server", "worker"}
    for name, service in services.items():
        assert ("image" in service) or ("build" in service), name
        for dependency in service.get("depends_on", {}):
            assert dependency in services, (name, dependency)
        for volume in service.get("volumes", []):
            assert volume.split(":")[0] in data["volumes"], (name, volume)
    assert services["worker"]["command"][:2] == ["stridelab", "worker"]
    assert "STRIDELAB_DATABASE_URL" not in services["worker"].get("environment", {})
    assert "ports" not in services["worker"], "workers must scale without port clashes"
    url = services["server"]["environment"]["STRIDELAB_DATABASE_URL"]
    assert url.startswith("postgresql+psycopg://") and "@db:5432/" in url
    dockerfile = (ROOT / "Dockerfile").read_text()
    for copied in re.findall(r"^COPY (\S+)", dockerfile, flags=re.MULTILINE):
        assert (ROOT / copied).exists(), copied


def test_the_entry_points_run_as_compose_runs_them(
    sqlite_database_url: str, tmp_path: Path
) -> None:
    services = compose()["services"]
    token = "sl_" + secrets.token_hex(24)
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": sqlite_database_url,
        "STRIDELAB_VAR_DIR": str(tmp_path / "var"),
        "STRIDELAB_WORKER_TOKEN": token,
    }
    for name in ("server", "worker"):
        command = [str(STRIDELAB), *services[name]["command"][1:], "--help"]
        assert subprocess.run(command, env=env, capture_output=True, check=False).returncode == 0
    init = [str(STRIDELAB), *services["init"]["command"][1:]]
    for _ in range(2):  # idempotent: compose may run init again
        done = subprocess.run(init, env=env, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr
    assert (tmp_path / "var" / "initial-admin.txt").stat().st_mode & 0o777 == 0o600
    with session_scope(sqlite_database_url) as session:
        user, _ = auth.authenticate(session, token)
        assert user.role == Role.worker
        admins = session.scalars(select(User).where(User.role == Role.admin)).all()
        assert len(admins) == 1
