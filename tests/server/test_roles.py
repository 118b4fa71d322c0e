"""Who may do what: every route of the OpenAPI schema, called by every identity, against one
table. A route that is not in the table fails the test, so a new route needs its rule.

Run against the real server (uvicorn in a subprocess), so the event streams answer too."""

from __future__ import annotations

from datetime import timedelta
from typing import Any

import httpx

from backend.db.enums import Role, TokenKind
from backend.db.models import Robot, Trial, User
from backend.db.session import session_scope
from backend.services import auth, campaigns, studies
from backend.services.playback import trial_scope
from server.support import small_spec

# A playback link's token (for one trial) opens that trial's file and nothing else.
LINK = "playback link"
LINK_ONLY = frozenset({LINK})
ANYONE = frozenset({"anonymous", "viewer", "operator", "scientist", "admin", "worker", LINK})
USERS = ANYONE - {"anonymous", LINK}
VIEWERS = frozenset({"viewer", "operator", "scientist", "admin"})
OPERATORS = frozenset({"operator", "scientist", "admin"})
SCIENTISTS = frozenset({"scientist", "admin"})
ADMINS = frozenset({"admin"})
WORKERS = frozenset({"worker", "admin"})

RULES: dict[str, frozenset[str]] = {
    "GET /api/health": ANYONE,
    "GET /api/health/ready": ANYONE,
    "POST /api/auth/login": ANYONE,
    "GET /api/auth/me": USERS,
    "POST /api/auth/logout": USERS,  # a log-in session's (an API token: 409)
    "POST /api/auth/password": USERS,  # your own (a token-only account: 409)
    "POST /api/users/{user_id}/password": ADMINS,
    "GET /api/users": ADMINS,
    "POST /api/users": ADMINS,
    "GET /api/tokens": USERS,
    "POST /api/tokens": VIEWERS,  # a worker cannot make tokens
    "DELETE /api/tokens/{token_id}": USERS,  # your own (an admin: any)
    "GET /api/campaigns/defaults": VIEWERS,
    "POST /api/campaigns": SCIENTISTS,
    "GET /api/campaigns": VIEWERS,
    "GET /api/campaigns/{campaign_id}": VIEWERS,
    "POST /api/campaigns/{campaign_id}/{action}": SCIENTISTS,
    "GET /api/campaigns/{campaign_id}/runs": VIEWERS,
    "GET /api/campaigns/{campaign_id}/iterations": VIEWERS,
    "GET /api/campaigns/{campaign_id}/trials": VIEWERS,
    "GET /api/campaigns/{campaign_id}/trial-points": VIEWERS,
    "GET /api/campaigns/{campaign_id}/export.json": VIEWERS,
    "GET /api/campaigns/{campaign_id}/export.csv": VIEWERS,
    "GET /api/campaigns/{campaign_id}/outcome": VIEWERS,
    "GET /api/campaigns/{campaign_id}/eta": VIEWERS,
    "GET /api/campaigns/{campaign_id}/lineage": VIEWERS,
    "PATCH /api/campaigns/{campaign_id}": SCIENTISTS,  # an empty body changes nothing
    "GET /api/campaigns/eta": VIEWERS,
    "POST /api/campaigns/estimate": VIEWERS,  # stores nothing
    "GET /api/campaigns/{campaign_id}/outcome.json": VIEWERS,
    "GET /api/campaigns/{campaign_id}/events": VIEWERS,
    "GET /api/events": VIEWERS,
    "GET /api/examples": VIEWERS,
    "GET /api/trials/{trial_id}": VIEWERS,
    "GET /api/trials/{trial_id}/attempts": VIEWERS,
    "GET /api/trials/{trial_id}/recording": VIEWERS,
    "GET /api/trials/{trial_id}/playback.viser": VIEWERS | LINK_ONLY,
    "GET /api/playback/compare.viser": VIEWERS,
    "POST /api/playback/links": VIEWERS,
    "POST /api/queue/claim": WORKERS,
    "POST /api/queue/trials/{trial_id}/heartbeat": WORKERS,
    "POST /api/queue/trials/{trial_id}/result": WORKERS,
    "POST /api/queue/trials/{trial_id}/failure": WORKERS,
    "POST /api/queue/trials/{trial_id}/release": WORKERS,
    "GET /api/workers": VIEWERS,
    "POST /api/workers": WORKERS,
    "GET /api/robots": VIEWERS,
    "POST /api/robots": SCIENTISTS,
    "GET /api/robots/{robot_id}": VIEWERS,
    "GET /api/robots/{robot_id}/twin": OPERATORS,  # the profile, for who walks the twin
    "POST /api/robots/{robot_id}/handoff": SCIENTISTS,
    "GET /api/operator/robots": OPERATORS,
    "GET /api/operator/robots/{robot_id}/next": OPERATORS,
    "GET /api/operator/stale": OPERATORS,
    "GET /api/operator/trials/{trial_id}": OPERATORS,
    "GET /api/operator/trials/{trial_id}/parameters.json": OPERATORS,
    "POST /api/operator/robots/{robot_id}/trials/{trial_id}/score": OPERATORS,
    "POST /api/operator/robots/{robot_id}/trials/{trial_id}/invalidate": OPERATORS,
    "POST /api/operator/robots/{robot_id}/trials/{trial_id}/correct": OPERATORS,
    "PATCH /api/users/{user_id}": ADMINS,
    "PATCH /api/robots/{robot_id}": SCIENTISTS,
    "POST /api/robots/{robot_id}/handoff/preview": SCIENTISTS,
    "GET /api/trials/{trial_id}/scores": VIEWERS,
    "GET /api/trials/{trial_id}/path": VIEWERS,
    "POST /api/studies": SCIENTISTS,
    "GET /api/studies": VIEWERS,
    "GET /api/studies/{study_id}": VIEWERS,
}
# Bodies for the routes whose rule is checked after the body is read (the others get {}).
BODIES: dict[str, Any] = {"POST /api/tokens": {"name": "role test"}}


def operations(schema: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {
        f"{method.upper()} {path}": operation
        for path, methods in schema["paths"].items()
        for method, operation in methods.items()
    }


def request_of(
    key: str, operation: dict[str, Any], ids: dict[str, int], pair: str
) -> tuple[str, str, dict[str, str], Any]:
    """(method, url, query, body) with existing ids in the path and the required query."""
    method, path = key.split(" ", 1)
    query: dict[str, str] = {}
    for parameter in operation.get("parameters", []):
        name, where = parameter["name"], parameter["in"]
        if where == "path":
            enum = parameter["schema"].get("enum")
            value = enum[0] if enum else ids[name]
            path = path.replace("{" + name + "}", str(value))
        elif where == "query" and parameter.get("required"):
            assert name == "trial_ids", f"{key}: a required query parameter the test cannot fill"
            query[name] = pair
    body = BODIES.get(key, {}) if "requestBody" in operation else None
    return method, path, query, body


def status_of(
    client: httpx.Client,
    method: str,
    path: str,
    query: dict[str, str],
    body: Any,
    headers: dict[str, str],
) -> int:
    """The answer's status; an event stream is closed once its status line has come."""
    with client.stream(method, path, params=query, json=body, headers=headers) as answer:
        return answer.status_code


def test_every_route_lets_through_exactly_the_identities_of_its_rule(live_lab: Any) -> None:
    with session_scope(live_lab.settings.database_url) as session:
        tokens: dict[str, str | None] = {"anonymous": None}
        for role in (Role.viewer, Role.operator, Role.scientist, Role.admin, Role.worker):
            user = auth.create_user(session, f"role-{role}", role, "role-password")
            tokens[str(role)] = auth.issue_token(session, user, "role", TokenKind.api).token
        owner = session.query(User).filter_by(username="role-scientist").one()
        campaign = campaigns.create_from_spec(session, small_spec(), owner.id)
        campaigns.start(session, campaign)
        trial_ids = [t.id for t in session.query(Trial).filter_by(campaign_id=campaign.id)][:2]
        robot = Robot(name="role-robot", notes="")
        session.add(robot)
        session.flush()
        study = studies.create(session, "role study", "", owner.id)
        viewer = session.query(User).filter_by(username="role-viewer").one()
        ids = {
            "campaign_id": campaign.id,
            "trial_id": trial_ids[0],
            "robot_id": robot.id,
            "study_id": study.id,
            "user_id": viewer.id,  # an empty PATCH changes nothing
            "token_id": 10**12,  # none: a revoked identity would muddle the test
        }
        # the link of the file as the route serves it by default (the follow camera)
        link = auth.issue_playback_token(
            session, owner, trial_scope(trial_ids[0], "follow"), timedelta(seconds=600)
        )
        tokens[LINK] = link.token
    pair = ",".join(map(str, trial_ids))
    with httpx.Client(base_url=live_lab.url, timeout=30) as client:
        schema = client.get("/api/openapi.json").json()
        found = operations(schema)
        assert set(found) == set(RULES), (
            f"routes without a rule: {sorted(set(found) - set(RULES))}; "
            f"rules without a route: {sorted(set(RULES) - set(found))}"
        )
        wrong = []
        for key, operation in sorted(found.items()):
            method, path, query, body = request_of(key, operation, ids, pair)
            for identity, token in tokens.items():
                headers = {"Authorization": f"Bearer {token}"} if token else {}
                status = status_of(client, method, path, query, body, headers)
                allowed = identity in RULES[key]
                refused_as = 401 if identity in ("anonymous", LINK) else 403
                if allowed and status in (401, 403):
                    wrong.append(f"{key} refused {identity} ({status})")
                if not allowed and status != refused_as:
                    wrong.append(f"{key} let {identity} through ({status}, not {refused_as})")
    assert not wrong, "\n".join(wrong)
