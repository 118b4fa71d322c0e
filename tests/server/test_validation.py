"""Malformed input of any kind gets a 4xx that names the field, never a 500."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given
from hypothesis import settings as hypothesis_settings
from hypothesis import strategies as st

from backend.db.enums import Role
from server.support import SHORT_TASK, bearer

VALID = {"name": "v", "algorithm": "pg", "n_iter": 1, "task": SHORT_TASK}


def post_spec(api: TestClient, token: str, body: Any) -> Any:
    return api.post(
        "/api/campaigns",
        content=json.dumps(body),
        headers={**bearer(token), "Content-Type": "application/json"},
    )


@pytest.mark.parametrize(
    ("change", "loc"),
    [
        ({"algorithm": "sgd"}, ["body", "algorithm"]),
        ({"eta": -1}, ["body", "eta"]),
        ({"eta": "fast"}, ["body", "eta"]),
        ({"Lambda": 0}, ["body", "Lambda"]),
        ({"N_iter": 2.5}, ["body", "N_iter"]),
        ({"lambda": 1.5}, ["body", "lambda"]),
        ({"seed": -3}, ["body", "seed"]),
        ({"relevance": "sometimes"}, ["body", "relevance"]),
        ({"null_quantile": 1.0}, ["body", "null_quantile"]),
        ({"null_draws": 0}, ["body", "null_draws"]),
        ({"min_policies": -1}, ["body", "min_policies"]),
        ({"parameters": [{"name": "X_tot", "eps": 1.0}]}, ["body", "parameters", 0, "eps"]),
        ({"parameters": [{"name": "X_tot", "initial": 0.5}]}, ["body", "parameters", 0, "initial"]),
        ({"parameters": [{"name": "nope"}]}, ["body", "parameters", 0, "name"]),
        ({"parameters": [{"name": "X_tot", "learned": False}]}, ["body", "parameters"]),
        ({"task": {"kind": "circle", "duration_s": -1}}, ["body", "task", "duration_s"]),
        ({"weights": {"lambda_L": -1}}, ["body", "weights", "lambda_L"]),
        ({"robot_kind": "real", "robot_name": "ghost"}, ["body", "robot_name"]),
        ({"colour": "red"}, ["body", "colour"]),
        ({"name": "x\u0000y"}, ["body", "name"]),
    ],
)
def test_a_bad_spec_field_is_named(
    api: TestClient,
    make_token: Callable[[Role], str],
    change: dict[str, Any],
    loc: list[Any],
) -> None:
    answer = post_spec(api, make_token(Role.scientist), {**VALID, **change})
    assert answer.status_code == 422, answer.text
    errors = answer.json()["detail"]
    assert any(e["loc"] == loc and e["msg"] for e in errors), errors


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=12,
)
FUZZ_TOKENS: dict[int, str] = {}  # one admin token per app (hypothesis reuses the fixtures)
SPEC_KEYS = [*VALID, "parameters", "eta", "Lambda", "seed", "weights", "robot_kind", "split"]


@hypothesis_settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    body=st.one_of(
        json_values,
        st.dictionaries(st.sampled_from(SPEC_KEYS), json_values, max_size=6).map(
            lambda extra: {**VALID, **extra}
        ),
    )
)
def test_fuzzed_bodies_never_make_a_500(
    api: TestClient, make_token: Callable[[Role], str], body: Any
) -> None:
    token = FUZZ_TOKENS.get(id(api)) or FUZZ_TOKENS.setdefault(id(api), make_token(Role.admin))
    for path in ("/api/campaigns", "/api/queue/claim", "/api/auth/login", "/api/robots"):
        answer = api.post(
            path,
            content=json.dumps(body, allow_nan=True),
            headers={**bearer(token), "Content-Type": "application/json"},
        )
        assert answer.status_code < 500, (path, body, answer.text)
        if answer.status_code == 422:
            assert all(e["loc"] and e["msg"] for e in answer.json()["detail"])


@pytest.mark.parametrize(
    "raw",
    [b"{", b"[1,2", b"\xff\xfe", b"null", b"1e999"],
)
def test_broken_json_is_a_422(
    api: TestClient, make_token: Callable[[Role], str], raw: bytes
) -> None:
    answer = api.post(
        "/api/campaigns",
        content=raw,
        headers={**bearer(make_token(Role.scientist)), "Content-Type": "application/json"},
    )
    assert answer.status_code == 422, answer.text
    assert answer.json()["detail"][0]["loc"][0] == "body"


def test_out_of_range_ids_are_4xx(api: TestClient, make_token: Callable[[Role], str]) -> None:
    headers = bearer(make_token(Role.admin))
    for path in ("/api/campaigns/99999999999999999999", "/api/trials/-1", "/api/campaigns/7"):
        assert 400 <= api.get(path, headers=headers).status_code < 500, path
