"""Users (admin only) and API tokens."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, status
from sqlalchemy import or_, select

from backend.api.deps import Admin, CurrentUser, SessionDep, TokenId, UserId
from backend.db.enums import Role, TokenKind
from backend.db.models import ApiToken, User
from backend.db.types import utcnow
from backend.schemas.auth import (
    PasswordReset,
    PasswordResetOut,
    TokenCreate,
    TokenCreated,
    TokenOut,
    UserCreate,
    UserOut,
    UserPatch,
)
from backend.services import auth

router = APIRouter(prefix="/api", tags=["users"])


def _token_out(token: ApiToken, username: str | None) -> TokenOut:
    return TokenOut.model_validate(token).model_copy(update={"username": username})


@router.get("/users")
def list_users(session: SessionDep, _: Admin) -> list[UserOut]:
    return [UserOut.model_validate(u) for u in session.scalars(select(User).order_by(User.id))]


@router.post("/users", status_code=status.HTTP_201_CREATED)
def create_user(body: UserCreate, session: SessionDep, _: Admin) -> UserOut:
    try:
        user = auth.create_user(session, body.username, Role(body.role), body.password)
    except auth.AuthError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from error
    return UserOut.model_validate(user)


@router.patch("/users/{user_id}")
def update_user(user_id: UserId, body: UserPatch, session: SessionDep, admin: Admin) -> UserOut:
    """Change a user's role, or disable the account (its tokens stop working at once)."""
    user = session.get(User, user_id)
    if user is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"user {user_id} not found")
    if user.id == admin.id and (body.active is False or body.role not in (None, Role.admin)):
        raise HTTPException(
            status.HTTP_409_CONFLICT, "you cannot disable or demote yourself; ask another admin"
        )
    if body.role is not None:
        user.role = Role(body.role)
    if body.active is not None:
        user.active = body.active
    session.flush()
    return UserOut.model_validate(user)


@router.post("/users/{user_id}/password")
def reset_password(
    user_id: UserId, body: PasswordReset, session: SessionDep, _: Admin
) -> PasswordResetOut:
    """Set a user's password (a random one unless given, shown once); their log-in sessions
    end. It also gives a token-only account a password."""
    user = session.get(User, user_id)
    if user is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"user {user_id} not found")
    password = body.new_password or auth.new_password()
    ended = auth.set_password(session, user, password)
    return PasswordResetOut(
        user=UserOut.model_validate(user),
        password=None if body.new_password else password,
        sessions_ended=ended,
    )


@router.get("/tokens")
def list_tokens(session: SessionDep, user: CurrentUser) -> list[TokenOut]:
    """API tokens (revoked ones too) and the log-in sessions still open; an admin sees all."""
    now = utcnow()
    open_session = (
        (ApiToken.kind == TokenKind.session)
        & ApiToken.revoked_at.is_(None)
        & (ApiToken.expires_at.is_(None) | (ApiToken.expires_at > now))
    )
    query = (
        select(ApiToken, User.username)
        .join(User, User.id == ApiToken.user_id)
        .where(or_(ApiToken.kind == TokenKind.api, open_session))
        .order_by(ApiToken.id)
    )
    if user.role != Role.admin:
        query = query.where(ApiToken.user_id == user.id)
    return [_token_out(token, username) for token, username in session.execute(query)]


@router.post("/tokens", status_code=status.HTTP_201_CREATED)
def create_token(body: TokenCreate, session: SessionDep, user: CurrentUser) -> TokenCreated:
    """An API token for yourself; an admin may make one for a new token-only user (a worker)."""
    owner = user
    if body.for_new_user is not None:
        if user.role != Role.admin:
            raise HTTPException(status.HTTP_403_FORBIDDEN, "only an admin can create users")
        try:
            owner = auth.create_user(
                session, body.for_new_user, Role(body.role or Role.worker), None
            )
        except auth.AuthError as error:
            raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from error
    elif user.role == Role.worker:
        raise HTTPException(status.HTTP_403_FORBIDDEN, "a worker cannot make tokens")
    issued = auth.issue_token(session, owner, body.name, TokenKind.api)
    return TokenCreated(token=issued.token, info=_token_out(issued.row, owner.username))


@router.delete("/tokens/{token_id}")
def revoke_token(token_id: TokenId, session: SessionDep, user: CurrentUser) -> TokenOut:
    """Revoke an API token or end a log-in session."""
    token = session.get(ApiToken, token_id)
    if token is None or (user.role != Role.admin and token.user_id != user.id):
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"token {token_id} not found")
    token.revoked_at = token.revoked_at or utcnow()
    return _token_out(token, session.get_one(User, token.user_id).username)
