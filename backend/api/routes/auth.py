"""Log-in and the caller's identity."""

from __future__ import annotations

from datetime import timedelta

from fastapi import APIRouter, HTTPException, status

from backend.api.deps import CurrentUser, SessionDep, SettingsDep
from backend.db.models import User
from backend.schemas.auth import LoginRequest, LoginResponse, UserOut
from backend.services import auth

router = APIRouter(prefix="/api/auth", tags=["auth"])


@router.post("/login")
def login(body: LoginRequest, session: SessionDep, settings: SettingsDep) -> LoginResponse:
    try:
        issued = auth.login(
            session, body.username, body.password, timedelta(hours=settings.session_hours)
        )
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
