"""Schemathesis over the whole OpenAPI schema, on SQLite and PostgreSQL: no answer is a 5xx and
every answer matches the schema (its status is documented, its body and content type too). One
app and database per database kind serve all the operations' tests, and each generated request
is sent to both apps (generating it is half the work).

Each operation is fuzzed with data that fits the schema and with data that does not, and once
more with the ids of rows that exist. Bounded for `make test` (STRIDELAB_FUZZ_EXAMPLES examples
per operation and mode, 15 by default); `make fuzz` runs it deeper."""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, given
from hypothesis import settings as hypothesis_settings
from schemathesis import GenerationMode
from schemathesis import checks as st_checks
from schemathesis.python import asgi

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.models import Robot, Trial
from backend.db.session import session_scope
from backend.main import create_app
from backend.queue import leases as queue
from backend.services import auth, campaigns
from server.support import small_spec
from sim_worker.worker.contract import MAX_CLAIM_WAIT_S

EXAMPLES = int(os.environ.get("STRIDELAB_FUZZ_EXAMPLES", "15"))
# `make test` sees the same examples every run; a deeper run (`make fuzz`) explores anew each time.
DERANDOMIZE = "STRIDELAB_FUZZ_EXAMPLES" not in os.environ
# Every check schemathesis has (`--checks all`): no 5xx, answers on the schema (statuses,
# content types, headers, bodies), data off the schema refused and data on it taken, a missing
# header, a wrong method (405 with Allow), a request without its token refused.
st_checks.load_all_checks()
# Operations whose rules span fields, which JSON Schema cannot say: a body that fits the schema
# may break one, and is a 422 located at its field (docs/server.md, Errors).
CROSS_FIELD_RULES = {
    "POST /api/campaigns": "a task's fields by its kind, lower < upper, bounds in the gait box",
    "POST /api/campaigns/estimate": "the same as POST /api/campaigns (it sizes such a spec)",
    "PATCH /api/campaigns/{campaign_id}": "study_id names a study that exists",
    "POST /api/auth/password": "current_password is the caller's password (the stored hash)",
    "POST /api/robots/{robot_id}/handoff": "the learned and split names of the source's run",
    "POST /api/robots/{robot_id}/handoff/preview": "the same as the hand-off",
    "GET /api/playback/compare.viser": "the trial ids distinct",
    "POST /api/playback/links": "the trial ids distinct",
}


def positive_data_acceptance(ctx: Any, response: Any, case: Any) -> bool | None:
    """schemathesis' check, but a 422 of an operation with rules across fields."""
    if response.status_code == 422 and f"{case.method} {case.path}" in CROSS_FIELD_RULES:
        return None
    result: bool | None = st_checks.positive_data_acceptance(ctx, response, case)
    return result


def unsendable_query(case: Any) -> bool:
    """A query parameter no URL can carry (an empty name, or an empty list of values): the
    request sent leaves it out, so it is not the one schemathesis judges."""
    return any(name == "" or value == [] for name, value in (case.query or {}).items())


def negative_data_rejection(ctx: Any, response: Any, case: Any) -> bool | None:
    """schemathesis' check, but not for a violation that never reaches the server."""
    if unsendable_query(case):
        return None
    result: bool | None = st_checks.negative_data_rejection(ctx, response, case)
    return result


OURS = {
    st_checks.positive_data_acceptance: positive_data_acceptance,
    st_checks.negative_data_rejection: negative_data_rejection,
}
CHECKS = [OURS.get(check, check) for check in st_checks.CHECKS.get_all()]
# The longest an honest answer takes: a claim may wait MAX_CLAIM_WAIT_S for a trial (schemathesis'
# own 10 s would call that a failure), and more for a busy machine.
ANSWER_TIMEOUT_S = MAX_CLAIM_WAIT_S + 60.0
# Server-sent event streams never end: their parameters are fuzzed by the role and event tests.
STREAMS = ("/api/events", "/api/campaigns/{campaign_id}/events")
OPERATIONS = sorted(
    (method.upper(), path)
    for path, operations in create_app(Settings(migrate_on_start=False)).openapi()["paths"].items()
    for method in operations
    if path not in STREAMS
)


@dataclass(frozen=True)
class App:
    """One database kind's app in process, and one client of it for all the module's requests."""

    kind: str
    database_url: str
    app: Any
    client: asgi.ASGIClient


@dataclass(frozen=True)
class Lab:
    """An app and, for one test, its admin's headers and the ids of rows that exist."""

    served: App
    headers: dict[str, str]
    known_ids: dict[str, int]

    def known_path_parameters(self, path: str) -> dict[str, int]:
        return {name: id for name, id in self.known_ids.items() if "{" + name + "}" in path}


@pytest.fixture(scope="module")
def apps(module_settings_by_kind: dict[str, Settings]) -> Iterator[list[App]]:
    """Each database kind's app and client. The clients take no proxy from the environment:
    none lies between a test and an app in process. schemathesis ends an app's lifespan at each
    test's teardown and starts it again at the next request, so the apps skip the start-up's
    migration and recovery (``prepare_on_start``): the fixture migrated the database, no crash
    interrupts this module's requests, and a recovery per test would go over every campaign the
    earlier tests created."""
    with ExitStack() as stack:
        served = []
        for kind, settings in module_settings_by_kind.items():
            app: Any = create_app(settings.model_copy(update={"prepare_on_start": False}))
            client = stack.enter_context(asgi.get_client(app))
            client.trust_env = False
            served.append(App(kind, settings.database_url, app, client))
        yield served


@pytest.fixture(scope="module")
def schema(apps: list[App]) -> Any:
    """A schemathesis schema, read once from the first app (they all serve the same one)."""
    return schemathesis.openapi.from_asgi("/api/openapi.json", apps[0].app)


def _lab(served: App) -> Lab:
    with session_scope(served.database_url) as session:
        name = f"fuzz-admin-{secrets.token_hex(8)}"
        admin = auth.create_user(session, name, Role.admin, "fuzz-password")
        token = auth.issue_token(session, admin, "fuzz", TokenKind.api).token
        spare = auth.issue_token(session, admin, "spare", TokenKind.api).row.id
        campaign = campaigns.create_from_spec(session, small_spec(), admin.id)
        campaigns.start(session, campaign)
        robot = Robot(name=f"nao-{secrets.token_hex(8)}", notes="")
        session.add(robot)
        session.flush()
        queue.register_worker(session, admin.id, "fuzz-worker", "here")
        trial_id = session.query(Trial.id).filter_by(campaign_id=campaign.id).first()
        assert trial_id is not None
        known = {
            "campaign_id": campaign.id,
            "trial_id": trial_id[0],
            "robot_id": robot.id,
            "token_id": spare,
        }
    return Lab(served, {"Authorization": f"Bearer {token}"}, known)


@pytest.fixture
def labs(apps: list[App]) -> list[Lab]:
    """For each test, in each database: a new admin and token, a running campaign, a robot, a
    worker and a spare token (what an earlier test did to its own rows, such as revoking its
    token, does not reach this one)."""
    return [_lab(served) for served in apps]


def send_and_check(case: Any, lab: Lab, known: bool) -> None:
    """Send the case to the lab's app and run every check on the answer."""
    if known:  # the ids of this database's rows (the same names on each)
        case.path_parameters.update(lab.known_path_parameters(case.path))
    app, client = lab.served.app, lab.served.client
    response = case.call(session=client, headers=lab.headers, app=app, timeout=ANSWER_TIMEOUT_S)
    try:
        case.validate_response(
            response, checks=CHECKS, headers=lab.headers, transport_kwargs={"app": app}
        )
    except Exception as failure:
        failure.add_note(f"(on {lab.served.kind})")
        raise


def fuzz(operation: Any, labs: list[Lab], mode: GenerationMode, known: bool) -> None:
    path_parameters = labs[0].known_path_parameters(operation.path) if known else None
    strategy = operation.as_strategy(generation_mode=mode, path_parameters=path_parameters)

    @hypothesis_settings(
        max_examples=EXAMPLES,
        deadline=None,
        database=None,
        derandomize=DERANDOMIZE,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(case=strategy)
    def check(case: Any) -> None:
        for lab in labs:
            send_and_check(case, lab, known)

    check()


@pytest.mark.parametrize(("method", "path"), OPERATIONS, ids=[f"{m} {p}" for m, p in OPERATIONS])
def test_no_operation_answers_a_5xx_or_off_its_schema(
    schema: Any, labs: list[Lab], method: str, path: str
) -> None:
    operation = schema[path][method]
    takes_input = bool(
        operation.path_parameters or operation.query or operation.body or operation.headers
    )
    fuzz(operation, labs, GenerationMode.POSITIVE, known=False)
    if takes_input:
        fuzz(operation, labs, GenerationMode.NEGATIVE, known=False)
    if "{" in path:
        fuzz(operation, labs, GenerationMode.POSITIVE, known=True)
