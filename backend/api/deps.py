"""Dependencies of the routes: settings, a database session per request, the caller, roles."""

from __future__ import annotations

from collections.abc import AsyncIterator, Callable
from typing import Annotated

from fastapi import Depends, HTTPException, Path, Query, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session

from backend.api.openapi import answers, declared_query
from backend.api.url_values import URL_INTEGER
from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.models import User
from backend.db.session import session_factory
from backend.queue.leases import QueuePolicy
from backend.schemas.common import ID_BOUND
from backend.services import auth

_bearer = HTTPBearer(auto_error=False, description="a login token or an API token")


def known_query_only(request: Request) -> None:
    """Refuse a query parameter the operation does not take (422 at ``query.<name>``): a typo
    such as ``?archivd=true`` is an error, not a filter silently left out."""
    route = request.scope.get("route")
    if not isinstance(route, APIRoute):
        return
    takes = declared_query(route)
    unknown = sorted(set(request.query_params) - takes)
    if unknown:
        rule = f"is not a query parameter of this operation (it takes: {', '.join(sorted(takes))})"
        if not takes:
            rule = "is not a query parameter of this operation (it takes none)"
        raise RequestValidationError(
            [{"type": "extra_forbidden", "loc": ("query", name), "msg": rule} for name in unknown]
        )


def _settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def get_settings(request: Request) -> Settings:
    return _settings(request)


async def get_session(request: Request) -> AsyncIterator[Session]:
    """One transaction per request: committed when the route returns, rolled back if it raises.

    At most ``SESSION_SLOTS`` requests hold a session at once (app.state.session_slots); the
    others wait here, on the event loop, holding neither a thread nor a connection. Without the
    bound, more requests than the pool has connections fill every worker thread with waits for a
    connection while the sessions that hold the connections wait for a thread to commit: a
    deadlock that the pool's 30 s timeout breaks with 500s (bench/server_capacity.py, W = 128).
    """
    async with request.app.state.session_slots:
        session = session_factory(_settings(request).database_url)()
        try:
            yield session
            await run_in_threadpool(session.commit)
        except BaseException:
            await run_in_threadpool(session.rollback)
            raise
        finally:
            await run_in_threadpool(session.close)


SettingsDep = Annotated[Settings, Depends(get_settings)]
SessionDep = Annotated[Session, Depends(get_session, scope="function")]


async def queue_policy(settings: SettingsDep) -> QueuePolicy:
    return QueuePolicy(settings.lease_s, settings.max_attempts, settings.max_proposals)


QueuePolicyDep = Annotated[QueuePolicy, Depends(queue_policy)]


@answers(401)
async def current_user(
    settings: SettingsDep,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> User:
    """The caller (briefly cached: see auth.TokenCache); it holds no session of the request's,
    so a route that waits (the claim's long poll) holds no database connection. A cached token
    is checked on the event loop; only a lookup goes to a thread. (The dependencies here are
    ``async`` because FastAPI runs a plain ``def`` dependency in the thread pool: a hop per
    dependency per request.)"""
    if credentials is None:
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            "missing bearer token (Authorization: Bearer <token>)",
            headers={"WWW-Authenticate": "Bearer"},
        )
    try:
        user = auth.TOKENS.cached(settings.database_url, credentials.credentials)
        if user is None:
            user = await run_in_threadpool(
                auth.TOKENS.user, settings.database_url, credentials.credentials
            )
    except auth.AuthError as error:
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED, str(error), headers={"WWW-Authenticate": "Bearer"}
        ) from error
    return user


CurrentUser = Annotated[User, Depends(current_user, scope="function")]


async def bearer_token(
    _: CurrentUser, credentials: Annotated[HTTPAuthorizationCredentials, Depends(_bearer)]
) -> str:
    """The caller's bearer token itself (authenticated), for the routes about that token."""
    return credentials.credentials


BearerToken = Annotated[str, Depends(bearer_token, scope="function")]


def require_role(role: Role) -> Callable[[User], User]:
    """A dependency that lets through users whose role grants ``role`` (admin grants all)."""

    @answers(403)
    async def check(user: CurrentUser) -> User:
        if not auth.has_role(user, role):
            raise HTTPException(
                status.HTTP_403_FORBIDDEN, f"this needs the {role} role; you are {user.role}"
            )
        return user

    return check


Viewer = Annotated[User, Depends(require_role(Role.viewer), scope="function")]
Operator = Annotated[User, Depends(require_role(Role.operator), scope="function")]
Scientist = Annotated[User, Depends(require_role(Role.scientist), scope="function")]
Admin = Annotated[User, Depends(require_role(Role.admin), scope="function")]
WorkerUser = Annotated[User, Depends(require_role(Role.worker), scope="function")]

# A row's id in the path, written in digits (backend/api/url_values.py).
PathId = Annotated[int, Path(ge=1, lt=ID_BOUND), URL_INTEGER]
CampaignId = PathId
TrialId = PathId
TokenId = PathId
StudyId = PathId
UserId = PathId
RobotId = PathId
QueryIndex = Annotated[int | None, Query(ge=0, lt=ID_BOUND), URL_INTEGER]
QueryOffset = Annotated[int, Query(ge=0, lt=ID_BOUND), URL_INTEGER]

__all__ = ["ID_BOUND"]
