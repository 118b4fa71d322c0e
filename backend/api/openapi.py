"""Every status a route answers, with the error body's schema, in the OpenAPI document.

The statuses are read off each route: a body that cannot be parsed answers 400, a bearer-token
dependency 401, a role check 403, an id in the path or body 404, a write 409 (a state that does
not allow it, a duplicate name), a body over its bound 413, and any parameter or body 422.
Log-in adds 429 (throttled); every route 503 (the database is unavailable).
Every error body is ``ErrorOut``."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from fastapi import APIRouter
from fastapi.datastructures import DefaultPlaceholder
from fastapi.dependencies.models import Dependant
from fastapi.routing import APIRoute
from fastapi.utils import create_model_field
from pydantic import BaseModel, Field


class ValidationItem(BaseModel):
    loc: list[str | int] = Field(description="where: body / path / query, then the field's path")
    msg: str
    type: str


class ErrorOut(BaseModel):
    """Every error answer: a message, or (422) one item per invalid field."""

    detail: str | list[ValidationItem]


ERROR_JSON = {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorOut"}}}
DESCRIPTIONS = {
    400: "a body that cannot be parsed (not UTF-8, not the declared content type)",
    401: "missing, unknown, expired or revoked token; wrong username or password",
    403: "the caller's role does not allow this",
    404: "no such resource (or not the caller's)",
    409: "the resource's state does not allow this, or it already exists",
    422: "invalid parameters or body; ``loc`` names the field",
    413: "the body is larger than this route takes (backend.api.limits)",
    429: "too many failed log-ins (or password checks); retry after the Retry-After header's "
    "seconds",
    503: "the database is unavailable (lost, unreachable, read-only or full); retry after the "
    "Retry-After header's seconds",
}
UNAVAILABLE_DOC: dict[int | str, dict[str, Any]] = {
    503: {"model": ErrorOut, "description": DESCRIPTIONS[503]}
}

# Dependencies that answer an error status: filled in by backend.api.deps and the routes.
DEPENDENCY_ERRORS: dict[Callable[..., Any], tuple[int, ...]] = {}
ROUTE_ERRORS: dict[str, tuple[int, ...]] = {
    "/api/auth/login": (401, 429),
    "/api/auth/password": (429,),  # a wrong current password counts as a failed log-in
    "/api/tokens": (403,),  # a worker cannot make tokens, only an admin makes users
    "/api/playback/compare.viser": (404,),
    "/api/campaigns/{campaign_id}/outcome": (409,),  # none yet (a split's branches not begun)
    "/api/campaigns/{campaign_id}/outcome.json": (409,),
}
NO_LOOKUP = frozenset({"/api/auth/login"})


def answers(*statuses: int) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Mark a dependency as one that answers ``statuses``."""

    def mark(dependency: Callable[..., Any]) -> Callable[..., Any]:
        DEPENDENCY_ERRORS[dependency] = statuses
        return dependency

    return mark


def _dependencies(dependant: Dependant) -> Iterator[Dependant]:
    for sub in dependant.dependencies:
        yield sub
        yield from _dependencies(sub)


def declared_query(route: APIRoute) -> frozenset[str]:
    """The names of the query parameters ``route`` takes, its dependencies' included."""
    dependants = [route.dependant, *_dependencies(route.dependant)]
    return frozenset(param.alias for d in dependants for param in d.query_params)


def error_statuses(route: APIRoute) -> set[int]:
    """The error statuses ``route`` can answer."""
    found: set[int] = set(ROUTE_ERRORS.get(route.path, ()))
    dependants = [route.dependant, *_dependencies(route.dependant)]
    for dependant in dependants:
        found.update(DEPENDENCY_ERRORS.get(dependant.call, ()) if dependant.call else ())
    looks_up = any(d.path_params for d in dependants) or route.dependant.body_params
    if looks_up and route.path not in NO_LOOKUP:
        found.add(404)
    if (route.methods or set()) & {
        "POST",
        "PUT",
        "PATCH",
        "DELETE",
    } and route.path not in NO_LOOKUP:
        found.add(409)
    found.add(422)  # every /api route refuses a query parameter it does not take (deps.py)
    if route.dependant.body_params:
        found.update((400, 413))
    found.add(503)  # every route of a router reads the database (its caller's token at least)
    return found


def document_errors(router: APIRouter) -> None:
    """Add every error status of every /api route of ``router`` to its OpenAPI responses
    (before the router is included in the app)."""
    for route in router.routes:
        if not isinstance(route, APIRoute) or not route.path.startswith("/api/"):
            continue
        response_class = route.response_class
        if isinstance(response_class, DefaultPlaceholder):
            response_class = response_class.value
        json_route = getattr(response_class, "media_type", None) == "application/json"
        for code in sorted(error_statuses(route)):
            if code in route.responses:
                continue
            if not json_route:  # a file or a stream: its errors are JSON all the same
                route.responses[code] = {"description": DESCRIPTIONS[code], "content": ERROR_JSON}
                continue
            route.responses[code] = {"model": ErrorOut, "description": DESCRIPTIONS[code]}
            route.response_fields[code] = create_model_field(
                name=f"Response_{code}_{route.unique_id}", type_=ErrorOut, mode="serialization"
            )
