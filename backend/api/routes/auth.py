"""Log-in, log-out, your own password and the caller's identity."""

from __future__ import annotations

import math
from datetime import timedelta

from fastapi import APIRouter, HTTPException, Request, status

from backend.api.deps import BearerToken, CurrentUser, SessionDep, SettingsDep
from backend.db.models import User
from backend.schemas.auth import (
    LoginRequest,
    LoginResponse,
    PasswordChange,
    PasswordChanged,
    TokenOut,
    UserOut,
)
from backend.services import auth

router = APIRouter(prefix="/api/auth", tags=["auth"])


def login_throttle(request: Request) -> auth.LoginThrottle:
    """The app's log-in throttle (one per server process, see docs/server.md)."""
    throttle: auth.LoginThrottle = request.app.state.login_throttle
    return throttle


def client_of(request: Request) -> str:
    return request.client.host if request.client is not None else ""


def too_many(error: auth.Throttled) -> HTTPException:
    return HTTPException(
        status.HTTP_429_TOO_MANY_REQUESTS,
        str(error),
        headers={"Retry-After": str(math.ceil(error.retry_after_s))},
    )


@router.post("/login")
def login(
    body: LoginRequest, request: Request, session: SessionDep, settings: SettingsDep
) -> LoginResponse:
    """A session token; 401 for a wrong name or password, 429 after too many failures."""
    try:
        issued = auth.login(
            session,
            body.username,
            body.password,
            timedelta(hours=settings.session_hours),
            login_throttle(request),
            client_of(request),
        )
    except auth.Throttled as error:
        raise too_many(error) from error
    except auth.AuthError as error:
        raise HTTPException(status.HTTP_401_UNAUTHORIZED, str(error)) from error
    user = session.get_one(User, issued.row.user_id)
    return LoginResponse(
        access_token=issued.token,
        expires_at=issued.row.expires_at,
        user=UserOut.model_validate(user),
    )


@router.get("/me")
def me(user: CurrentUser) -> UserOut:
    return UserOut.model_validate(user)


@router.post("/logout")
def logout(token: BearerToken, session: SessionDep) -> TokenOut:
    """End the caller's log-in session on the server: its token is refused from now on (401).
    An API token is not a session (409): revoke it with DELETE /api/tokens/{token_id}."""
    row = auth.logout(session, token)
    return TokenOut.model_validate(row).model_copy(
        update={"username": session.get_one(User, row.user_id).username}
    )


@router.post("/password")
def change_password(
    body: PasswordChange, token: BearerToken, request: Request, session: SessionDep
) -> PasswordChanged:
    """Change your own password (422 at current_password when it is wrong; throttled as log-ins
    are, 429); your other log-in sessions end, this one and your API tokens go on."""
    user, row = auth.authenticate(session, token)
    try:
        ended = auth.change_password(
            session,
            user,
            row,
            body.current_password,
            body.new_password,
            login_throttle(request),
            client_of(request),
        )
    except auth.Throttled as error:
        raise too_many(error) from error
    return PasswordChanged(sessions_ended=ended)
