"""A number in a request body is a JSON number and a boolean a JSON boolean: anything else in
their place is a 422 at that field, and an id's bound is one a client reading numbers as
doubles agrees with."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from typing import Any
from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient
from httpx import Response
from pydantic import BaseModel, ValidationError

from backend.api.routes.playback import PlaybackLinkIn
from backend.core.config import Settings
from backend.db.enums import Role
from backend.main import create_app
from backend.schemas.campaigns import CampaignPatch
from backend.schemas.robots import HandoffIn, TwinIn
from server.support import bearer, small_spec
from sim_worker.worker.contract import ID_BOUND, ClaimRequest

Path = tuple[str | int, ...]


def leaves(value: Any, kind: Any, path: Path = ()) -> Iterator[Path]:
    """The path of every leaf of ``kind`` in a JSON document (a boolean is no number here)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from leaves(item, kind, (*path, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from leaves(item, kind, (*path, index))
    elif isinstance(value, kind) and (kind is bool or not isinstance(value, bool)):
        yield path


def replaced(document: Any, path: Path, new: Any) -> Any:
    if not path:
        return new
    head, *rest = path
    copy = list(document) if isinstance(document, list) else dict(document)
    copy[head] = replaced(document[head], tuple(rest), new)  # type: ignore[index]
    return copy


def spec_with_every_number() -> dict[str, Any]:
    """A valid spec whose optional numbers and its booleans are all set (each a leaf to replace)."""
    spec = small_spec(algorithm="pgpr", rewalks=1).model_dump(mode="json", by_alias=True)
    spec["real"]["stability_step"] = 0.5
    spec["split"] = spec["one_freeze_per_iteration"] = True
    return spec


EXAMPLES: list[tuple[type[BaseModel], dict[str, Any]]] = [
    (type(small_spec()), spec_with_every_number()),
    (ClaimRequest, {"worker_id": 3, "limit": 2, "wait_s": 1.5}),
    (PlaybackLinkIn, {"trial_ids": [1, 2], "offset_m": 0.5}),
    (CampaignPatch, {"study_id": 4, "archived": True}),
    (TwinIn, {"seed": 40, "asymmetric": False}),
    (
        HandoffIn,
        {
            "source_campaign_id": 1,
            "run_key": 0,
            "eta": 0.05,
            "Lambda": 2,
            "n_iter": 6,
            "seed": 1,
            "start": False,
        },
    ),
]


@pytest.mark.parametrize(("model", "example"), EXAMPLES, ids=lambda x: getattr(x, "__name__", ""))
def test_a_boolean_or_a_string_in_a_numbers_place_is_refused_there(
    model: type[BaseModel], example: dict[str, Any]
) -> None:
    model.model_validate(example)  # the example itself is valid
    numbers = list(leaves(example, int | float))
    assert len(numbers) >= len(example) // 2, "the example has its numbers"
    for path in numbers:
        for odd in (True, False, "1"):
            with pytest.raises(ValidationError) as refused:
                model.model_validate(replaced(example, path, odd))
            assert [e["loc"] for e in refused.value.errors()] == [path], (path, odd)
    for path in leaves(example, bool):  # and a boolean is a JSON boolean: no 0, 1 or "true"
        for not_bool in (0, 1, "true"):
            with pytest.raises(ValidationError) as refused:
                model.model_validate(replaced(example, path, not_bool))
            assert [e["loc"] for e in refused.value.errors()] == [path], (path, not_bool)


def test_the_refusal_reaches_the_client_at_its_field(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    body = {"name": "x", "algorithm": "pgpr", "real": {"fall_penalty": False}}
    headers = bearer(make_token(Role.viewer))
    answer = api.post("/api/campaigns/estimate", json=body, headers=headers)
    assert answer.status_code == 422
    assert [e["loc"] for e in answer.json()["detail"]] == [["body", "real", "fall_penalty"]]


def test_an_id_is_one_a_double_holds_exactly() -> None:
    assert ID_BOUND == 2**53 and float(ID_BOUND - 1) == ID_BOUND - 1
    assert ClaimRequest.model_validate({"worker_id": ID_BOUND - 1}).worker_id == 2**53 - 1
    with pytest.raises(ValidationError, match="less than"):
        ClaimRequest.model_validate({"worker_id": ID_BOUND})
    # JSON Schema counts 804.0 an integer, and so does the API
    assert ClaimRequest.model_validate({"worker_id": 804.0, "limit": 38.0}).limit == 38
    openapi = create_app(Settings(migrate_on_start=False)).openapi()
    bound = openapi["components"]["schemas"]["ClaimRequest"]["properties"]["worker_id"]
    assert bound["exclusiveMaximum"] == ID_BOUND and "maximum" not in bound


def test_every_bound_of_a_request_is_in_the_openapi_schema() -> None:
    """A bound pydantic cannot place in the JSON schema (one after a validator) shows up there
    as a bare ``ge``/``lt``, which no client reads: there is none."""
    schema = create_app(Settings(migrate_on_start=False)).openapi()

    def bare_bounds(value: Any, path: str) -> Iterator[str]:
        if isinstance(value, dict):
            for key, item in value.items():
                if key in ("ge", "gt", "le", "lt"):
                    yield f"{path}/{key}"
                yield from bare_bounds(item, f"{path}/{key}")
        elif isinstance(value, list):
            for index, item in enumerate(value):
                yield from bare_bounds(item, f"{path}/{index}")

    assert list(bare_bounds(schema, "")) == []
    claim = schema["components"]["schemas"]["ClaimRequest"]["properties"]
    assert claim["limit"]["minimum"] == 1 and claim["limit"]["maximum"] == 64


# What pydantic's lax parsing would read from a URL string, by the parameter's JSON type.
ODD_IN_URL = {
    "integer": ("7 ", " 7", "+7", "7_0", "0x7", "\u0667", "07", "7.5", "1e999999999"),
    "number": (" 0.5", "0.5 ", "+0.5", "1_0", ".5", "0x1"),
    "boolean": ("1", "0", "yes", "on", "True", " true"),
}
# ... and the JSON spellings it takes (an integer as JSON Schema counts them: 1.0 is one).
WRITTEN_IN_URL = {"integer": ("1", "1.0", "1e0"), "number": ("0.5", "5e-1"), "boolean": ("false",)}


def url_parameters(openapi: dict[str, Any]) -> Iterator[tuple[str, str, dict[str, Any], str]]:
    """Every (method, path, parameter, JSON type) of a path or query number or boolean."""
    for path, operations in openapi["paths"].items():
        for method, operation in operations.items():
            for parameter in operation.get("parameters", []):
                schema = parameter["schema"]
                types = [s.get("type") for s in schema.get("anyOf", [schema])]
                kind = next((t for t in types if t in ODD_IN_URL), None)
                if kind is not None and parameter["in"] in ("path", "query"):
                    yield method, path, parameter, kind


def url_with(path: str, parameter: dict[str, Any], value: str) -> str:
    """``path`` with ``value`` in the parameter's place and 1 in every other path parameter."""
    quoted = quote(value, safe="")
    if parameter["in"] == "query":
        return re.sub(r"{[a-z_]+}", "1", path) + f"?{parameter['name']}={quoted}"
    return re.sub(r"{[a-z_]+}", "1", path.replace("{" + parameter["name"] + "}", quoted))


def answer_to_a_role(
    api: TestClient, method: str, url: str, tokens: list[dict[str, str]]
) -> Response:
    """The answer to the first of ``tokens`` whose role the operation takes."""
    for headers in tokens:
        answer: Response = api.request(method, url, headers=headers)
        if answer.status_code != 403:
            break
    return answer


def in_turn(spellings: tuple[str, ...], first: bool, index: int) -> tuple[str, ...]:
    """Every spelling at the first parameter of a kind, then one at each, in turn."""
    return spellings if first else (spellings[index % len(spellings)],)


def refused_at(answer: Response) -> list[list[str | int]]:
    return [e["loc"] for e in answer.json()["detail"]] if answer.status_code == 422 else []


# The parsing of a URL touches no SQL: one database kind (the roles' SQL is tested on both).
@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_a_url_number_or_boolean_is_written_as_json_writes_it(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    """``/api/operator/robots/7%20/next`` named robot 7 (the third ``make fuzz``): every path and
    query number and boolean now takes its JSON spelling only, and refuses any other at itself."""
    openapi = api.app.openapi()  # type: ignore[attr-defined]
    found = list(url_parameters(openapi))
    assert {kind for *_, kind in found} == set(ODD_IN_URL)
    assert ("get", "/api/operator/robots/{robot_id}/next") in {(m, p) for m, p, *_ in found}
    tokens = [bearer(make_token(role)) for role in (Role.admin, Role.worker)]
    tried: set[str] = set()
    for index, (method, path, parameter, kind) in enumerate(found):
        where = [parameter["in"], parameter["name"]]
        empty = ("",) if parameter["in"] == "query" else ()  # an empty path segment is no route
        first = kind not in tried
        for odd in in_turn(ODD_IN_URL[kind] + empty, first, index):
            answer = answer_to_a_role(api, method, url_with(path, parameter, odd), tokens)
            assert where in refused_at(answer), (method, path, odd, answer.text)
        streams = "text/event-stream" in str(openapi["paths"][path][method]["responses"])
        if method == "get" and not streams:  # the JSON spelling itself passes (nothing is changed)
            for written in in_turn(WRITTEN_IN_URL[kind], first, index):
                answer = answer_to_a_role(api, method, url_with(path, parameter, written), tokens)
                assert answer.status_code != 403 and where not in refused_at(answer), answer.text
        tried.add(kind)
