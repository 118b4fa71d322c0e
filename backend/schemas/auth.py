"""Log-in, users and API tokens."""

from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool

from backend.db.enums import Role, TokenKind
from backend.schemas.common import Line, OrmModel

MIN_PASSWORD_CHARS = 8  # the one rule, for the API and the CLI
MAX_PASSWORD_CHARS = 256


class LoginRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    username: Line = Field(min_length=1, max_length=64)
    password: Line = Field(min_length=1, max_length=256)


class UserOut(OrmModel):
    id: int
    username: str
    role: Role
    active: bool
    created_at: datetime


class LoginResponse(BaseModel):
    access_token: str
    token_type: Literal["bearer"] = "bearer"
    expires_at: datetime | None
    user: UserOut


class UserCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")
    username: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.@-]+$")
    password: Line | None = Field(
        default=None, min_length=MIN_PASSWORD_CHARS, max_length=MAX_PASSWORD_CHARS
    )
    role: Role


class UserPatch(BaseModel):
    """An admin changes a user's role or disables (re-enables) the account."""

    model_config = ConfigDict(extra="forbid")
    role: Role | None = None
    active: StrictBool | None = None


class TokenCreate(BaseModel):
    """A token for yourself, or (admin) for a new token-only user with ``role`` (e.g. worker)."""

    model_config = ConfigDict(extra="forbid")
    name: Line = Field(min_length=1, max_length=64)
    for_new_user: str | None = Field(
        default=None, min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.@-]+$"
    )
    role: Role | None = Field(default=None, description="role of for_new_user")


class TokenOut(OrmModel):
    """An API token or a log-in session (``kind``); never the secret itself."""

    id: int
    user_id: int
    username: str | None = Field(default=None, description="the owner's user name")
    name: str
    kind: TokenKind
    prefix: str
    created_at: datetime
    expires_at: datetime | None
    revoked_at: datetime | None


class TokenCreated(BaseModel):
    token: str = Field(description="shown once; keep it secret")
    info: TokenOut


class PasswordChange(BaseModel):
    """Your own new password; the current one proves it is you."""

    model_config = ConfigDict(extra="forbid")
    current_password: Line = Field(min_length=1, max_length=MAX_PASSWORD_CHARS)
    new_password: Line = Field(min_length=MIN_PASSWORD_CHARS, max_length=MAX_PASSWORD_CHARS)


class PasswordChanged(BaseModel):
    sessions_ended: int = Field(description="your other log-in sessions, ended")


class PasswordReset(BaseModel):
    """An admin sets a user's password: the one given, or a random one."""

    model_config = ConfigDict(extra="forbid")
    new_password: Line | None = Field(
        default=None,
        min_length=MIN_PASSWORD_CHARS,
        max_length=MAX_PASSWORD_CHARS,
        description="omit for a random one, shown once in the answer",
    )


class PasswordResetOut(BaseModel):
    user: UserOut
    password: str | None = Field(description="the random password, shown once; null if given")
    sessions_ended: int = Field(description="the user's log-in sessions, ended")
