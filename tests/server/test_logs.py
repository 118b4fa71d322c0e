"""No token reaches a log line: the real `stridelab serve` (what docker-compose runs) and
`stridelab lab` (what `make run` runs), their output grepped for every token they issued."""

from __future__ import annotations

from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, quote, urlsplit

import httpx
from browser.lab import free_port, stop_processes, wait_healthy

from backend.core.config import Settings
from server.support import SHORT_TASK, lab_admin, start_lab, wait_for

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
SPEC = {
    "name": "logged",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],
    "n_iter": 1,
    "task": SHORT_TASK,
}


def exercise(url: str, username: str, password: str) -> tuple[list[str], str]:
    """Log in, make an API token, play a trial back through its link (and try the session token
    where a link's token goes); (every token issued, the trial's playback path)."""
    issued: list[str] = []
    with httpx.Client(base_url=url, timeout=60) as client:
        login = client.post("/api/auth/login", json={"username": username, "password": password})
        assert login.status_code == 200, login.text
        session_token = login.json()["access_token"]
        issued.append(session_token)
        headers = {"Authorization": f"Bearer {session_token}"}
        made = client.post("/api/tokens", json={"name": "script"}, headers=headers)
        issued.append(made.json()["token"])
        api_headers = {"Authorization": f"Bearer {issued[-1]}"}
        campaign = client.post(
            "/api/campaigns", params={"start": "true"}, json=SPEC, headers=api_headers
        ).json()
        trials = client.get(f"/api/campaigns/{campaign['id']}/trials", headers=api_headers).json()
        trial_id = trials[0]["id"]
        for ids in ([trial_id], [trials[0]["id"], trials[1]["id"]]):
            link = client.post("/api/playback/links", json={"trial_ids": ids}, headers=headers)
            assert link.status_code == 201, link.text
            file_url = link.json()["file_url"]
            issued.append(parse_qs(urlsplit(file_url).query)["token"][0])
            assert client.get(file_url).status_code in (200, 404)  # 404: no recording yet
        # A session token where a link's token goes is refused, and logged redacted all the same.
        path = f"/api/trials/{trial_id}/playback.viser"
        assert client.get(path, params={"token": session_token}).status_code == 401
        assert (
            client.get(
                "/api/auth/me", headers={"Authorization": "Bearer sl_" + "x" * 40}
            ).status_code
            == 401
        )
        # Every token in every place a URL can carry it, whatever its encoding.
        for token in issued:
            for place in (
                f"/viser/?playbackPath={quote(f'{path}?camera=follow&token={token}', safe='')}",
                f"{path}?%74oken={token}",  # the key url-encoded
                f"{path}?token={''.join(f'%{b:02X}' for b in token.encode())}",  # the value
                f"/api/campaigns?q={quote(quote(f'token={token}', safe=''), safe='')}",  # twice
                f"/api/{token}",  # in the path
            ):
                assert client.get(place).status_code < 500
    return issued, path


def assert_no_token(log: str, issued: list[str]) -> None:
    for token in issued:
        tail = token[-16:]
        assert token not in log, f"a token ({token[:6]}...) is in the log"
        assert token[4:] not in log and tail not in log, f"part of {token[:6]}... logged"
        encoded = "".join(f"%{b:02X}" for b in tail.encode())
        assert encoded not in log.upper(), f"part of {token[:6]}... logged percent-encoded"


def test_stridelab_serve_logs_no_token(live_lab: Any) -> None:
    with live_lab.client() as api:
        campaign_id = api.post("/api/campaigns", params={"start": "true"}, json=SPEC).json()["id"]
    live_lab.start_worker("--exit-when-idle")
    with live_lab.client() as api:
        wait_for(
            lambda: api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished",
            f"the campaign to finish\n{live_lab.logs()}",
        )
    from backend.db.enums import Role
    from backend.db.session import session_scope
    from backend.services import auth

    with session_scope(live_lab.settings.database_url) as session:
        auth.create_user(session, "logged-in", Role.scientist, "logged-password")
    issued, path = exercise(live_lab.url, "logged-in", "logged-password")
    # The finished campaign's trials have recordings: their playback is served, logged too.
    with live_lab.client() as api:
        done = api.get(f"/api/campaigns/{campaign_id}/trials").json()[0]["id"]
        link = api.post("/api/playback/links", json={"trial_ids": [done]}).json()
        issued.append(parse_qs(urlsplit(link["file_url"]).query)["token"][0])
        assert httpx.get(live_lab.url + link["file_url"], timeout=60).status_code == 200
    issued += [live_lab.admin_token, live_lab.worker_token]
    live_lab.stop()
    logs = "\n".join(p.read_text() for p in sorted(live_lab.log_dir.iterdir()))
    assert "playback.viser?camera=follow&token=<redacted>" in logs, logs[-3000:]
    assert f"{path}?token=<redacted>" in logs, logs[-3000:]
    assert_no_token(logs, issued)


def test_stridelab_lab_logs_no_token(settings: Settings, tmp_path: Path) -> None:
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    var, log = tmp_path / "lab-var", tmp_path / "lab.log"
    lab = start_lab(settings, var, log, port, workers=0)
    try:
        wait_healthy(url, lab, log)
        credentials = lab_admin(var)
        issued, _ = exercise(url, credentials["username"], credentials["password"])
    finally:
        stop_processes([lab])  # it has exited: all it wrote is in the log
    assert_no_token(log.read_text(), issued)
