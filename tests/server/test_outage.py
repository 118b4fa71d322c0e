"""A database outage on a real `stridelab serve`: every request that needs the database answers
503 with Retry-After and logs one line (no traceback), liveness keeps answering, readiness says
503, and all works again once the database is back. PostgreSQL: a throwaway database that
refuses connections and whose connections are terminated. SQLite: the server process may write
no byte more to any file (RLIMIT_FSIZE, as on a full disk)."""

from __future__ import annotations

import os
import resource
import subprocess
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import psycopg
from browser.lab import free_port, stop_processes, wait_healthy
from sqlalchemy.engine import make_url

from backend.db.migrate import upgrade
from backend.db.session import is_sqlite
from server.support import DEADLINE_S, SHORT_TASK, bearer, lab_tokens, wait_for

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
SPEC = {"name": "outage", "algorithm": "pg", "parameters": [{"name": "X_tot"}], "n_iter": 1}


@contextmanager
def outage(database_url: str, server_pid: int) -> Iterator[None]:
    if is_sqlite(database_url):
        # Any write at an offset past the first byte fails (EFBIG; Python ignores SIGXFSZ).
        resource.prlimit(server_pid, resource.RLIMIT_FSIZE, (1, resource.RLIM_INFINITY))
        try:
            yield
        finally:
            infinite = (resource.RLIM_INFINITY, resource.RLIM_INFINITY)
            resource.prlimit(server_pid, resource.RLIMIT_FSIZE, infinite)
        return
    name = make_url(database_url).database
    admin = make_url(database_url).set(drivername="postgresql", database="postgres")
    with psycopg.connect(admin.render_as_string(hide_password=False), autocommit=True) as db:
        db.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS false')
        db.execute(
            "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = %s", [name]
        )
        try:
            yield
        finally:
            db.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS true')


def test_an_outage_answers_503_with_retry_after_and_one_log_line(
    blank_database_url: str, tmp_path: Path
) -> None:
    url = blank_database_url
    upgrade(url)
    admin, _ = lab_tokens(url, "admin-password")
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": url,
        "STRIDELAB_VAR_DIR": str(tmp_path / "var"),
        "STRIDELAB_STATIC_DIR": str(tmp_path / "no-static"),
    }
    args = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(port)]
    # The log goes to a pipe, not a file: under RLIMIT_FSIZE the server could not write one.
    server = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    lines: list[str] = []
    assert server.stdout is not None
    stdout = server.stdout
    reader = threading.Thread(target=lambda: lines.extend(line.decode() for line in stdout))
    reader.start()
    try:
        wait_healthy(base, server, tmp_path / "unused.log")
        with httpx.Client(base_url=base, headers=bearer(admin), timeout=60) as api:
            assert api.get("/api/health/ready").status_code == 200
            assert api.get("/api/campaigns").status_code == 200
            before = len(lines)
            with outage(url, server.pid):
                answers = [
                    api.post("/api/campaigns", json={**SPEC, "task": SHORT_TASK}),
                    api.get("/api/health/ready"),
                ]
                if not is_sqlite(url):  # unreachable: reads fail too (SQLite still reads)
                    answers += [api.get("/api/campaigns"), api.get("/api/campaigns")]
                for answer in answers:
                    assert answer.status_code == 503, (answer.request.url, answer.text)
                    assert int(answer.headers["Retry-After"]) >= 1
                    assert "try again" in answer.json()["detail"]
                assert api.get("/api/health").status_code == 200  # alive all the same
            wait_for(lambda: api.get("/api/health/ready").status_code == 200, "readiness")
            made = api.post("/api/campaigns", json={**SPEC, "task": SHORT_TASK})
            assert made.status_code == 201, made.text
    finally:
        stop_processes([server])
        reader.join(timeout=DEADLINE_S)
    log = "".join(lines[before:])
    assert "Traceback" not in log, log[-3000:]
    unavailable = [line for line in log.splitlines() if "database unavailable" in line]
    assert len(unavailable) >= len(answers), log[-3000:]
