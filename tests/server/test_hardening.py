"""What an outside test found (issue 13), one test per defect, on SQLite and PostgreSQL."""

from __future__ import annotations

import asyncio
import json
import logging
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlsplit

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import update

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.models import Campaign
from backend.db.session import session_scope
from backend.logs import RedactTokens, log_config, redact
from backend.main import SECURITY_HEADERS, _sweep_forever, create_app, security_headers
from backend.services import auth
from server.support import SHORT_TASK, bearer, metrics, small_spec

ROOT = Path(__file__).resolve().parents[2]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
TOO_BIG = 2**64  # 18446744073709551616: no 64-bit column holds it


def json_post(api: TestClient, path: str, raw: str, headers: dict[str, str]) -> Any:
    """POST raw JSON text (it may hold NaN, which json= refuses to write)."""
    return api.post(path, content=raw, headers={**headers, "Content-Type": "application/json"})


def located(answer: Any, loc: list[Any]) -> bool:
    return answer.status_code == 422 and any(e["loc"] == loc for e in answer.json()["detail"])


def claimed_trial(
    api: TestClient, make_token: Callable[[Role], str]
) -> tuple[dict[str, str], dict[str, str], dict[str, Any]]:
    """(scientist headers, worker headers, one claimed trial) of a fresh running campaign."""
    scientist, worker = bearer(make_token(Role.scientist)), bearer(make_token(Role.worker))
    spec = small_spec().model_dump(mode="json")
    made = api.post("/api/campaigns", params={"start": "true"}, json=spec, headers=scientist)
    assert made.status_code == 201, made.text
    worker_id = api.post("/api/workers", json={"name": "w"}, headers=worker).json()["id"]
    claimed = api.post("/api/queue/claim", json={"worker_id": worker_id}, headers=worker).json()
    return scientist, worker, claimed[0]


# -- 1. tokens in URLs ---------------------------------------------------------------------------


def test_a_playback_link_carries_a_one_file_token_never_the_session_token(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist, _, trial = claimed_trial(api, make_token)
    session_token = scientist["Authorization"].removeprefix("Bearer ")
    other = trial["trial_id"] + 1
    link = api.post(
        "/api/playback/links", json={"trial_ids": [trial["trial_id"]]}, headers=scientist
    )
    assert link.status_code == 201, link.text
    file_url = link.json()["file_url"]
    assert session_token not in file_url and session_token not in link.json()["viewer_url"]
    token = parse_qs(urlsplit(file_url).query)["token"][0]
    assert token.startswith(auth.PLAYBACK_TOKEN_PREFIX)
    # The link opens its file (no recording yet: a 404, past the token check) ...
    assert api.get(file_url).status_code == 404
    # ... and nothing else: not another trial's file, not a comparison, not the API.
    assert (
        api.get(f"/api/trials/{other}/playback.viser", params={"token": token}).status_code == 401
    )
    compare = {"trial_ids": f"{trial['trial_id']},{other}", "token": token}
    assert api.get("/api/playback/compare.viser", params=compare).status_code == 401
    assert api.get("/api/auth/me", headers=bearer(token)).status_code == 401
    assert api.get("/api/campaigns", headers=bearer(token)).status_code == 401
    # A session or API token is never taken from the URL.
    path = f"/api/trials/{trial['trial_id']}/playback.viser"
    assert api.get(path, params={"token": session_token}).status_code == 401
    # A comparison's link opens that comparison only.
    both = api.post(
        "/api/playback/links",
        json={"trial_ids": [trial["trial_id"], other], "offset_m": 0.5},
        headers=scientist,
    ).json()
    assert both["kind"] == "compare" and api.get(both["file_url"]).status_code == 404
    pair_token = parse_qs(urlsplit(both["file_url"]).query)["token"][0]
    assert api.get(path, params={"token": pair_token}).status_code == 401


def test_a_playback_link_expires(
    api: TestClient, make_token: Callable[[Role], str], settings: Settings
) -> None:
    scientist, _, trial = claimed_trial(api, make_token)
    file_url = api.post(
        "/api/playback/links", json={"trial_ids": [trial["trial_id"]]}, headers=scientist
    ).json()["file_url"]
    token = parse_qs(urlsplit(file_url).query)["token"][0]
    with session_scope(settings.database_url) as session:
        from backend.db.models import ApiToken

        row = session.query(ApiToken).filter_by(token_sha256=auth.token_digest(token)).one()
        row.expires_at = row.created_at
    assert api.get(file_url).status_code == 401


def test_no_token_reaches_a_log_line_of_uvicorn() -> None:
    token = "sl_" + "A" * 43
    link = "slp_" + "b" * 32
    for text in (
        f"GET /api/trials/1/playback.viser?camera=follow&token={link} HTTP/1.1",
        f"Authorization: Bearer {token}",
        f"/api/playback/compare.viser?token={link}&trial_ids=1,2",
    ):
        assert token not in redact(text) and link not in redact(text)
    # uvicorn's access formatter, as `stridelab serve` and `stridelab lab` configure it.
    config = log_config()
    assert all(h["filters"] == ["redact_tokens"] for h in config["handlers"].values())
    from uvicorn.logging import AccessFormatter

    record = logging.LogRecord(
        "uvicorn.access",
        logging.INFO,
        __file__,
        1,
        '%s - "%s %s HTTP/%s" %d',
        ("127.0.0.1:5", "GET", f"/api/trials/1/playback.viser?token={link}", "1.1", 200),
        None,
    )
    assert RedactTokens().filter(record)
    line = AccessFormatter(fmt=config["formatters"]["access"]["fmt"], use_colors=False).format(
        record
    )
    assert link not in line and "token=<redacted>" in line, line


# -- 2. log-in throttling ------------------------------------------------------------------------


def test_log_in_is_throttled_per_user_and_per_client(settings: Settings) -> None:
    settings = settings.model_copy(
        update={"login_failures_per_user": 5, "login_failures_per_client": 8}
    )
    with session_scope(settings.database_url) as session:
        auth.create_user(session, "alice", Role.viewer, "right-password")
        auth.create_user(session, "bob", Role.viewer, "bobs-password")
    with TestClient(create_app(settings)) as api:

        def login(username: str, password: str) -> Any:
            return api.post("/api/auth/login", json={"username": username, "password": password})

        assert [login("alice", "wrong").status_code for _ in range(5)] == [401] * 5
        throttled = login("alice", "right-password")  # the right password no longer helps
        assert throttled.status_code == 429 and int(throttled.headers["Retry-After"]) >= 1
        assert login("bob", "bobs-password").status_code == 200  # another name still can
        # From one address, whatever names it tries: 8 failures in all, then 429 for everyone.
        assert [login(f"ghost{i}", "x").status_code for i in range(3)] == [401] * 3
        assert login("bob", "bobs-password").status_code == 429


def test_the_throttle_window_slides() -> None:
    now = [0.0]
    throttle = auth.LoginThrottle(
        max_per_user=2, max_per_client=100, window_s=60, clock=lambda: now[0]
    )
    throttle.failed("alice", "1.2.3.4")
    now[0] = 30
    throttle.failed("alice", "1.2.3.4")
    with pytest.raises(auth.Throttled) as raised:
        throttle.check("alice", "5.6.7.8")
    assert raised.value.retry_after_s == pytest.approx(30)
    now[0] = 61  # the first failure left the window
    throttle.check("alice", "5.6.7.8")


def test_an_unknown_user_costs_one_password_verification(
    settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No timing oracle: unknown names, token-only users and wrong passwords all verify one
    argon2 hash (a dummy one when the user has none)."""
    verified: list[str] = []
    real = auth.verify_password

    def counted(password_hash: str, password: str) -> bool:
        verified.append(password_hash)
        return real(password_hash, password)

    monkeypatch.setattr(auth, "verify_password", counted)
    with session_scope(settings.database_url) as session:
        auth.create_user(session, "carol", Role.viewer, "carols-password")
        auth.create_user(session, "robot", Role.worker, None)
    with TestClient(create_app(settings)) as api:
        for name in ("carol", "nobody", "robot"):
            answer = api.post("/api/auth/login", json={"username": name, "password": "wrong-one"})
            assert (
                answer.status_code == 401
                and answer.json()["detail"] == "wrong username or password"
            )
    assert len(verified) == 3 and all(h.startswith("$argon2") for h in verified)


# -- 3. numbers that overflow, ids beyond 64 bits -----------------------------------------------


def test_fitness_weights_are_bounded_so_fitness_stays_finite(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    headers = bearer(make_token(Role.scientist))
    for field, value in (
        ("distance_weight_per_m", 1e308),
        ("stability_weight", 1e7),
        ("fall_penalty", 1e300),
        ("stability_max", 1e308),
    ):
        spec = {
            "name": "w",
            "algorithm": "pg",
            "robot_kind": "real",
            "robot_name": "nao",
            "real": {field: value},
        }
        answer = api.post("/api/campaigns", json=spec, headers=headers)
        assert located(answer, ["body", "real", field]), answer.text
    sim = {"name": "w", "algorithm": "pg", "weights": {"lambda_P": 1e308}}
    assert located(
        api.post("/api/campaigns", json=sim, headers=headers), ["body", "weights", "lambda_P"]
    )


def test_a_stored_campaign_with_huge_weights_answers_409_not_500(
    settings: Settings, make_token: Callable[[Role], str]
) -> None:
    """A real campaign stored before the bounds: scoring its trial is refused, not a 500."""
    from realrobot.support import real_spec

    from backend.db.models import Robot
    from backend.services import campaigns

    with session_scope(settings.database_url) as session:
        session.add(Robot(name="nao", notes=""))
        owner = auth.create_user(session, "sci", Role.scientist, None)
        campaign = campaigns.create_from_spec(session, real_spec("nao"), owner.id)
        campaigns.start(session, campaign)
        campaign_id, robot_id = campaign.id, campaign.robot_id
        spec = dict(campaign.spec)
        spec["real"] = {**spec["real"], "distance_weight_per_m": 1e308}
        session.execute(update(Campaign).where(Campaign.id == campaign_id).values(spec=spec))
    with TestClient(create_app(settings)) as api:
        operator = bearer(make_token(Role.operator))
        queue = api.get(f"/api/operator/robots/{robot_id}/next", headers=operator).json()
        trial_id = queue["next_trial"]["id"]
        entry = {"idempotency_key": "k" * 16, "distance_m": 5.0, "stability": 5.0}
        answer = api.post(
            f"/api/operator/robots/{robot_id}/trials/{trial_id}/score", json=entry, headers=operator
        )
        assert answer.status_code == 409, answer.text


@pytest.mark.parametrize(
    ("path", "params", "loc"),
    [
        (f"/api/trials/{TOO_BIG}/playback.viser", {}, ["path", "trial_id"]),
        ("/api/playback/compare.viser", {"trial_ids": f"1,{TOO_BIG}"}, ["query", "trial_ids"]),
        ("/api/campaigns/1/trials", {"offset": str(TOO_BIG)}, ["query", "offset"]),
        ("/api/campaigns/1/trials", {"run_key": str(TOO_BIG)}, ["query", "run_key"]),
        (f"/api/campaigns/{TOO_BIG}", {}, ["path", "campaign_id"]),
    ],
)
def test_ids_beyond_64_bits_are_a_422_at_their_parameter(
    api: TestClient,
    make_token: Callable[[Role], str],
    path: str,
    params: dict[str, str],
    loc: list[str],
) -> None:
    answer = api.get(path, params=params, headers=bearer(make_token(Role.admin)))
    assert located(answer, loc), answer.text


def test_ids_beyond_64_bits_in_bodies_and_headers(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    admin = bearer(make_token(Role.admin))
    body = {"source_campaign_id": TOO_BIG}
    answer = api.post("/api/robots/1/handoff", json=body, headers=admin)
    assert located(answer, ["body", "source_campaign_id"]), answer.text
    link = api.post("/api/playback/links", json={"trial_ids": [TOO_BIG]}, headers=admin)
    assert located(link, ["body", "trial_ids", 0]), link.text


def test_a_last_event_id_beyond_64_bits_is_ignored(settings: Settings) -> None:
    """The stream starts from ``after`` (or now) instead of querying with an id no column holds."""
    from backend.api.routes.events import _start_id

    with session_scope(settings.database_url) as session:
        assert _start_id(session, 5, str(TOO_BIG)) == 5
        assert _start_id(session, 5, "²") == 5  # a digit to str.isdigit, not to int()
        assert _start_id(session, 5, "7") == 7


# -- 4. a worker's result: one strict model ------------------------------------------------------


@pytest.mark.parametrize(
    ("raw_metric", "field"),
    [
        ('"fitness": "1.0"', "fitness"),
        ('"fell": "no"', "fell"),
        ('"fell": 0', "fell"),
        ('"L": NaN', "L"),
        ('"P": Infinity', "P"),
        ('"d_re_m": -Infinity', "d_re_m"),
        ('"fall_time_s": "2"', "fall_time_s"),
        ('"unknown_metric": 1.0', "unknown_metric"),
    ],
)
def test_a_worker_result_is_typed_strictly_and_finite(
    api: TestClient, make_token: Callable[[Role], str], raw_metric: str, field: str
) -> None:
    scientist, worker, trial = claimed_trial(api, make_token)
    good = metrics(0.5)
    good.pop(field, None)
    raw_metrics = json.dumps(good)[:-1] + ", " + raw_metric + "}"
    raw = f'{{"lease_id": "{trial["lease_id"]}", "metrics": {raw_metrics}}}'
    path = f"/api/queue/trials/{trial['trial_id']}/result"
    answer = json_post(api, path, raw, worker)
    assert located(answer, ["body", "metrics", field]), answer.text
    # Nothing was counted: the same lease still takes a good result, once.
    stored = api.get(f"/api/trials/{trial['trial_id']}", headers=scientist).json()
    assert stored["status"] == "leased" and stored["metrics"] is None
    body = {"lease_id": trial["lease_id"], "metrics": metrics(0.5)}
    assert api.post(path, json=body, headers=worker).status_code == 200
    stored = api.get(f"/api/trials/{trial['trial_id']}", headers=scientist).json()
    assert stored["metrics"] == metrics(0.5) and stored["fitness"] == 0.5


def test_a_recording_that_is_not_base64_ascii_is_a_422(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    """Found by the schemathesis run: non-ASCII text made base64 raise a ValueError (a 500)."""
    _, worker, trial = claimed_trial(api, make_token)
    body = {"lease_id": trial["lease_id"], "metrics": metrics(), "recording_b64": "\u0081V6Qr"}
    answer = api.post(f"/api/queue/trials/{trial['trial_id']}/result", json=body, headers=worker)
    assert located(answer, ["body", "recording_b64"]), answer.text


def test_the_result_model_follows_the_simulators_metrics() -> None:
    """Derived from sim_worker.simulation.metrics.TrialMetrics, not a copy of its fields."""
    from backend.schemas.queue import WorkerMetrics
    from sim_worker.simulation.metrics import TrialMetrics

    assert issubclass(WorkerMetrics, TrialMetrics)
    assert set(WorkerMetrics.model_fields) == set(TrialMetrics.model_fields) == set(metrics())


# -- 5. bounds wider than the gait's box ---------------------------------------------------------


@pytest.mark.parametrize(
    ("parameter", "loc"),
    [
        ({"name": "X_tot", "upper": 0.5}, ["body", "parameters", 0, "upper"]),
        ({"name": "X_tot", "lower": -1.0}, ["body", "parameters", 0, "lower"]),
        ({"name": "K_R_left", "upper": 100.0}, ["body", "parameters", 0, "upper"]),
    ],
)
def test_bounds_wider_than_the_gait_box_are_refused_at_creation(
    api: TestClient, make_token: Callable[[Role], str], parameter: dict[str, Any], loc: list[Any]
) -> None:
    spec = {"name": "box", "algorithm": "pg", "parameters": [parameter], "task": SHORT_TASK}
    answer = api.post("/api/campaigns", json=spec, headers=bearer(make_token(Role.scientist)))
    assert located(answer, loc), answer.text
    assert "box" in answer.json()["detail"][0]["msg"]


def test_bounds_inside_the_box_are_taken(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    from sim_worker.simulation.gait import PARAMETERS_BY_NAME

    box = PARAMETERS_BY_NAME["X_tot"]
    parameter = {"name": "X_tot", "lower": box.lower, "upper": box.upper}
    spec = {"name": "box", "algorithm": "pg", "parameters": [parameter], "task": SHORT_TASK}
    answer = api.post("/api/campaigns", json=spec, headers=bearer(make_token(Role.scientist)))
    assert answer.status_code == 201, answer.text


# -- 6. smaller ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["nao\u0000", "nao\u0007beep", "two\nlines", "del\u007f"])
def test_names_with_control_characters_are_refused(
    api: TestClient, make_token: Callable[[Role], str], name: str
) -> None:
    answer = api.post(
        "/api/robots", json={"name": name}, headers=bearer(make_token(Role.scientist))
    )
    assert located(answer, ["body", "name"]), answer.text
    notes = {"name": "ok", "notes": "line one\nline two\u0000"}
    answer = api.post("/api/robots", json=notes, headers=bearer(make_token(Role.scientist)))
    assert located(answer, ["body", "notes"]), answer.text


@pytest.mark.parametrize(
    ("change", "loc"),
    [
        ({"robot_kind": "real"}, ["body", "robot_name"]),
        ({"task": {"kind": "circle", "radius_m": 0.01}}, ["body", "task", "radius_m"]),
        ({"task": {"kind": "line", "omega_rad_per_s": 0.1}}, ["body", "task", "omega_rad_per_s"]),
        ({"task": {"kind": "circle", "radius_m": float("nan")}}, ["body", "task", "radius_m"]),
        ({"real": {"stability_min": 5, "stability_max": 1}}, ["body", "real", "stability_max"]),
    ],
)
def test_a_rule_spanning_fields_is_located_at_its_field(
    api: TestClient, make_token: Callable[[Role], str], change: dict[str, Any], loc: list[Any]
) -> None:
    spec = {"name": "loc", "algorithm": "pg", **change}
    answer = json_post(api, "/api/campaigns", json.dumps(spec), bearer(make_token(Role.scientist)))
    assert located(answer, loc), answer.text
    message = next(e["msg"] for e in answer.json()["detail"] if e["loc"] == loc)
    assert not message.removeprefix("Value error, ").startswith(f"{loc[-1]}:"), message


def test_unknown_api_paths_are_a_json_404_never_the_dashboard(
    settings: Settings, tmp_path: Path
) -> None:
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<!doctype html><title>dashboard</title>")
    with TestClient(create_app(settings.model_copy(update={"static_dir": static}))) as api:
        for path in ("/api/tokens/..", "/api/", "/api", "/api/nope/deeper"):
            answer = api.get(path)
            assert answer.status_code == 404, path
            assert answer.headers["content-type"] == "application/json", path
            assert answer.json() == {"detail": "Not Found"}
        # ".." kept encoded is a token id: DELETE's path, as the router says without the mount.
        answer = api.get("/api/tokens/%2e%2e")
        assert answer.status_code == 405 and answer.headers["Allow"] == "DELETE"
        assert answer.json() == {"detail": "Method Not Allowed"}
        assert "dashboard" in api.get("/campaigns/3").text  # client-side routes still work


def test_every_answer_has_the_security_headers(settings: Settings, tmp_path: Path) -> None:
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<!doctype html><title>dashboard</title>")
    with TestClient(create_app(settings.model_copy(update={"static_dir": static}))) as api:
        for path in ("/", "/campaigns/1", "/api/health", "/api/campaigns", "/viser/", "/api/x"):
            answer = api.get(path)
            for name, value in security_headers(path):
                assert answer.headers.get(name.decode()) == value.decode(), (path, name)
    dashboard = dict(SECURITY_HEADERS)[b"content-security-policy"].decode()
    viser = dict(security_headers("/viser/"))[b"content-security-policy"].decode()
    for policy in (dashboard, viser):
        assert "default-src 'self'" in policy and "frame-ancestors 'self'" in policy
    assert "sandbox allow-scripts" in viser.split("; ")  # an opaque origin, even full screen
    assert (
        "unsafe-eval" not in dashboard and "'unsafe-inline'" not in dashboard.split("style-src")[0]
    )


def test_the_openapi_schema_lists_every_error_status() -> None:
    # The schema needs no database: the app is not started (no lifespan), the test runs once.
    api = TestClient(create_app(Settings(migrate_on_start=False)))
    schema = api.get("/api/openapi.json").json()
    error_ref = "#/components/schemas/ErrorOut"
    for path, operations in schema["paths"].items():
        for method, operation in operations.items():
            codes = set(operation["responses"])
            secured = path not in ("/api/health", "/api/health/ready", "/api/auth/login")
            if secured:
                assert "401" in codes, (method, path, codes)
            if "{" in path:
                assert {"404", "422"} <= codes, (method, path, codes)
            for code in codes - {"200", "201", "304"}:
                content = operation["responses"][code]["content"]["application/json"]
                assert content["schema"]["$ref"] == error_ref, (method, path, code)
    login = schema["paths"]["/api/auth/login"]["post"]["responses"]
    assert {"401", "422", "429"} <= set(login)
    assert "409" in schema["paths"]["/api/campaigns/{campaign_id}/{action}"]["post"]["responses"]
    assert "403" in schema["paths"]["/api/users"]["get"]["responses"]


def test_cli_user_create_takes_the_apis_password_rule(sqlite_database_url: str) -> None:
    env = {"STRIDELAB_DATABASE_URL": sqlite_database_url, "PATH": "/usr/bin:/bin"}

    def cli(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [str(STRIDELAB), "user", "create", *args], env=env, capture_output=True, text=True
        )

    short = cli("dave", "--password", "x")
    assert short.returncode != 0 and "at least 8 characters" in short.stderr, short
    assert cli("dave", "--password", "long-enough").returncode == 0
    assert cli("robot", "--no-password", "--role", "worker").returncode == 0
    assert cli("eve", "--password", "long-enough", "--no-password").returncode != 0
    assert cli("bad\u0007name", "--password", "long-enough").returncode != 0
    helptext = cli("--help").stdout
    assert "--no-password" in helptext and "--no-no-password" not in helptext


def test_the_lease_sweeper_logs_its_exceptions(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """No database is opened (the sweep itself fails): the test runs once, not per database."""
    import backend.main

    def broken(_: Settings) -> None:
        raise RuntimeError("the database went away")

    monkeypatch.setattr(backend.main, "_sweep_once", broken)
    quick = Settings(expiry_sweep_s=0.01)

    def failures() -> list[logging.LogRecord]:
        return [r for r in caplog.records if r.name == "stridelab.server"]

    async def run_a_while() -> None:
        task = asyncio.create_task(_sweep_forever(quick))
        while len(failures()) < 2 and not task.done():  # it goes on after a failure
            await asyncio.sleep(0.01)
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task

    with caplog.at_level(logging.ERROR, logger="stridelab.server"):
        asyncio.run(run_a_while())
    assert failures()[0].exc_info is not None
    assert "the database went away" in caplog.text
