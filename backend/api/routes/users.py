"""Users (admin only) and API tokens."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, status
from sqlalchemy import select

from backend.api.deps import Admin, CurrentUser, SessionDep, TokenId
from backend.db.enums import Role, TokenKind
from backend.db.models import ApiToken, User
from backend.db.types import utcnow
from backend.schemas.auth import TokenCreate, TokenCreated, TokenOut, UserCreate, UserOut
from backend.services import auth

router = APIRouter(prefix="/api", tags=["users"])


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


@router.get("/tokens")
def list_tokens(session: SessionDep, user: CurrentUser) -> list[TokenOut]:
    query = select(ApiToken).where(ApiToken.kind == TokenKind.api).order_by(ApiToken.id)
    if user.role != Role.admin:
        query = query.where(ApiToken.user_id == user.id)
    return [TokenOut.model_validate(t) for t in session.scalars(query)]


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
    return TokenCreated(token=issued.token, info=TokenOut.model_validate(issued.row))


@router.delete("/tokens/{token_id}")
def revoke_token(token_id: TokenId, session: SessionDep, user: CurrentUser) -> TokenOut:
    token = session.get(ApiToken, token_id)
    if token is None or (user.role != Role.admin and token.user_id != user.id):
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"token {token_id} not found")
    token.revoked_at = token.revoked_at or utcnow()
    return TokenOut.model_validate(token)
