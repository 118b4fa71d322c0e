"""`stridelab serve --processes N`: several real uvicorn processes on one PostgreSQL database,
migrated once before they start, run a campaign to its end with every trial counted once; on
SQLite the option is refused with a message that says why."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Any

import httpx
import pytest
from browser.lab import free_port, start_process, stop_processes, wait_healthy

from server.support import bearer, lab_tokens, small_spec, wait_for

ROOT = Path(__file__).resolve().parents[2]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PG_ADMIN_URL = os.environ.get("STRIDELAB_TEST_PG_URL", "postgresql://postgres@127.0.0.1:5432/test")


@pytest.mark.parametrize("blank_database_url", ["postgresql"], indirect=True)
def test_two_server_processes_on_a_fresh_database_run_a_campaign(
    blank_database_url: str, tmp_path: Path
) -> None:
    unmigrated_pg_url = blank_database_url  # no tables: the server must migrate it
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": unmigrated_pg_url,
        "STRIDELAB_VAR_DIR": str(tmp_path / "var"),
        "STRIDELAB_STATIC_DIR": str(tmp_path / "no-static"),
        "STRIDELAB_EXPIRY_SWEEP_S": "0.5",
    }
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    log = tmp_path / "serve.log"
    serve = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(port)]
    server = start_process([*serve, "--processes", "2"], env, log)
    processes = [server]
    try:
        wait_healthy(url, server, log)
        # Both processes started on the database their parent migrated (two concurrent
        # migrations of an empty database would fail in one of them).
        wait_for(lambda: log.read_text().count("Application startup complete") == 2, "2")
        admin_token, worker_token = lab_tokens(unmigrated_pg_url)
        api = httpx.Client(base_url=url, headers=bearer(admin_token), timeout=30)
        spec = small_spec().model_dump(mode="json")
        campaign_ids = [
            api.post("/api/campaigns", params={"start": "true"}, json=spec).json()["id"]
            for _ in range(2)
        ]
        worker_env = {**env, "STRIDELAB_WORKER_TOKEN": worker_token}
        for name in ("w0", "w1"):
            work = [str(STRIDELAB), "worker", "--server", url, "--name", name]
            processes.append(start_process(work, worker_env, tmp_path / f"{name}.log"))

        def finished() -> list[dict[str, Any]] | None:
            found = [api.get(f"/api/campaigns/{c}").json() for c in campaign_ids]
            return found if all(c["status"] == "finished" for c in found) else None

        campaigns = wait_for(finished, f"the campaigns to finish\n{log.read_text()[-3000:]}")
        for campaign in campaigns:
            trials = api.get(f"/api/campaigns/{campaign['id']}/trials").json()
            assert {t["status"] for t in trials} == {"succeeded"}
            assert campaign["experiments"] == len(trials) == 2 * 4  # n_iter * p, no re-walks
            for trial in trials:
                attempts = api.get(f"/api/trials/{trial['id']}/attempts").json()
                assert [a["outcome"] for a in attempts].count("succeeded") == 1, attempts
        done = {w["name"]: w["trials_done"] for w in api.get("/api/workers").json()}
        assert sum(done.values()) == 2 * 8 and all(done.values()), done
        assert "Traceback" not in log.read_text()
    finally:
        stop_processes(processes)
    assert server.returncode == 0, log.read_text()[-3000:]


def test_several_processes_on_sqlite_are_refused(sqlite_database_url: str) -> None:
    env = {**os.environ, "STRIDELAB_DATABASE_URL": sqlite_database_url}
    done = subprocess.run(
        [str(STRIDELAB), "serve", "--processes", "2"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 2
    assert "--processes > 1 needs PostgreSQL" in done.stderr and "SQLite" in done.stderr
