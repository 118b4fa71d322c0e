"""A query parameter an operation does not take is refused at its name, not ignored."""

from __future__ import annotations

from fastapi.testclient import TestClient


def test_an_unknown_query_parameter_is_a_422_that_names_it(api: TestClient) -> None:
    typo = api.get("/api/campaigns", params={"archivd": "true"})
    assert typo.status_code == 422
    (error,) = typo.json()["detail"]
    assert error["loc"] == ["query", "archivd"] and "archived" in error["msg"]
    # the same request spelled right is read as usual (a log-in is asked for, not a fix)
    assert api.get("/api/campaigns", params={"archived": "true"}).status_code == 401


def test_an_operation_without_query_parameters_says_it_takes_none(api: TestClient) -> None:
    answer = api.get("/api/auth/me", params={"x": "1"})
    assert answer.status_code == 422
    assert answer.json()["detail"][0]["loc"] == ["query", "x"]
    assert "takes none" in answer.json()["detail"][0]["msg"]
