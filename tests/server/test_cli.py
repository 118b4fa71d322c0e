"""`stridelab campaign create | watch | export` and the account commands against a live server
(one per database kind, shared by the module's tests), `stridelab openapi`, and the dashboard's
SPA fallback."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import yaml
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.main import create_app
from server.support import SHORT_TASK

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
SPEC = {
    "name": "cli",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],
    "N_iter": 2,
    "task": SHORT_TASK,
}


def stridelab(*args: str, env: dict[str, str]) -> str:
    done = subprocess.run(
        [str(STRIDELAB), *args], env=env, capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_create_watch_and_export_a_campaign(shared_lab: Any, tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    env = {
        **os.environ,
        "STRIDELAB_SERVER": shared_lab.url,
        "STRIDELAB_TOKEN": shared_lab.admin_token,
    }
    campaign_id = stridelab("campaign", "create", str(spec), env=env).strip()
    shared_lab.start_worker("--exit-when-idle")
    watched = stridelab("campaign", "watch", campaign_id, env=env).splitlines()
    lines = [line for line in watched if line.startswith("run 0 iteration")]
    assert len(lines) == 2 and "experiments 4" in lines[-1], watched
    assert watched[-1] == f"campaign {campaign_id} finished" or "iteration   2" in watched[-1]
    if watched[-1] == f"campaign {campaign_id} finished":  # it watched the campaign running
        etas = [line for line in watched if line.startswith("ETA ")]
        assert etas and all("trials left" in line for line in etas), watched
    exported = json.loads(stridelab("campaign", "export", campaign_id, env=env))
    assert exported["campaign"]["status"] == "finished"
    # 2 policies a iteration, and 4 re-walks each of X^0, X^1 and X^2 (the default)
    purposes = [t["purpose"] for t in exported["trials"]]
    assert purposes.count("policy") == 4 and purposes.count("rewalk") == 12
    assert all(i["x_fitness"] is not None for i in exported["iterations"])
    csv = stridelab("campaign", "export", campaign_id, "--format", "csv", env=env).splitlines()
    assert len(csv) == 17
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**SPEC, "eta": -1}))
    refused = subprocess.run(
        [str(STRIDELAB), "campaign", "create", str(bad)], env=env, capture_output=True, text=True
    )
    assert refused.returncode == 2 and "eta" in refused.stderr


def test_openapi_is_printed_without_a_database(tmp_path: Path) -> None:
    env = {**os.environ, "STRIDELAB_DATABASE_URL": f"sqlite:///{tmp_path / 'never.db'}"}
    schema = json.loads(stridelab("openapi", env=env))
    assert "/api/campaigns" in schema["paths"] and "/api/queue/claim" in schema["paths"]
    assert {"CampaignSpec-Input", "CampaignSpec-Output"} <= set(schema["components"]["schemas"])
    assert not (tmp_path / "never.db").exists()


def test_the_dashboard_is_served_with_an_spa_fallback(
    sqlite_database_url: str, tmp_path: Path
) -> None:
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<html>dashboard</html>")
    settings = Settings(database_url=sqlite_database_url, static_dir=static, var_dir=tmp_path)
    with TestClient(create_app(settings)) as client:
        assert client.get("/").text == "<html>dashboard</html>"
        assert client.get("/campaigns/3/iterations").text == "<html>dashboard</html>"
        missing = client.get("/api/nothing-here")
        assert missing.status_code == 404 and "dashboard" not in missing.text
        assert client.get("/viser/").status_code == 200


def test_account_commands_log_in_change_the_password_log_out_and_reset(shared_lab: Any) -> None:
    env = {**shared_lab.env(), "STRIDELAB_SERVER": shared_lab.url}

    def run(
        *args: str, stdin: str = "", token: str | None = None
    ) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [str(STRIDELAB), *args],
            env={**env, "STRIDELAB_TOKEN": token or ""},
            input=stdin,
            capture_output=True,
            text=True,
            timeout=120,
            start_new_session=True,  # no terminal: the password prompts read stdin
        )

    assert (
        run("user", "create", "bob", "--role", "viewer", "--password", "first-pass").returncode == 0
    )
    login = run("account", "login", "--user", "bob", stdin="first-pass\n")
    assert login.returncode == 0, login.stderr
    token = login.stdout.strip()
    assert token.startswith("sl_") and "\n" not in token  # the token alone: $(...) takes it
    changed = run(
        "account", "password", stdin="first-pass\nsecond-pass\nsecond-pass\n", token=token
    )
    assert changed.returncode == 0 and "password changed" in changed.stdout, changed.stderr
    wrong = run("account", "login", "--user", "bob", stdin="first-pass\n")
    assert wrong.returncode == 2 and "wrong username or password" in wrong.stderr
    assert run("account", "logout", token=token).returncode == 0
    again = run("account", "logout", token=token)
    assert again.returncode == 2 and "refused the token" in again.stderr
    reset = run("user", "password", "bob", "--generate")
    assert reset.returncode == 0, reset.stderr
    password = reset.stdout.split("new password: ")[1].strip()
    assert run("account", "login", "--user", "bob", stdin=f"{password}\n").returncode == 0
    short = run("user", "password", "bob", "--password", "short")
    assert short.returncode == 2 and "at least 8 characters" in short.stderr
