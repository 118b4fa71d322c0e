"""Users, passwords (argon2) and bearer tokens (random, stored as SHA-256)."""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass
from datetime import timedelta

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.enums import Role, TokenKind
from backend.db.models import ApiToken, User
from backend.db.types import utcnow

TOKEN_PREFIX = "sl_"
MIN_TOKEN_CHARS = 32
_hasher = PasswordHasher()

# Which roles satisfy a requirement: admin can do everything a scientist can, and so on down.
# Workers sit apart: they may only use the queue.
ROLE_GRANTS: dict[Role, frozenset[Role]] = {
    Role.admin: frozenset({Role.admin}),
    Role.scientist: frozenset({Role.admin, Role.scientist}),
    Role.operator: frozenset({Role.admin, Role.scientist, Role.operator}),
    Role.viewer: frozenset({Role.admin, Role.scientist, Role.operator, Role.viewer}),
    Role.worker: frozenset({Role.admin, Role.worker}),
}


class AuthError(Exception):
    """Bad credentials or an unusable token (the message never holds a secret)."""


@dataclass(frozen=True)
class IssuedToken:
    token: str  # shown once, never stored
    row: ApiToken


def hash_password(password: str) -> str:
    return _hasher.hash(password)


def verify_password(password_hash: str, password: str) -> bool:
    try:
        return _hasher.verify(password_hash, password)
    except (VerificationError, InvalidHashError):
        return False


def token_digest(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def new_password() -> str:
    return secrets.token_urlsafe(12)


def create_user(session: Session, username: str, role: Role, password: str | None) -> User:
    """A new user; ``password`` None makes a token-only account (workers, scripts)."""
    if session.scalar(select(User.id).where(User.username == username)) is not None:
        raise AuthError(f"user {username!r} already exists")
    user = User(
        username=username,
        role=role,
        password_hash=hash_password(password) if password is not None else None,
    )
    session.add(user)
    session.flush()
    return user


def issue_token(
    session: Session, user: User, name: str, kind: TokenKind, lifetime: timedelta | None = None
) -> IssuedToken:
    token = TOKEN_PREFIX + secrets.token_urlsafe(32)
    return IssuedToken(token, store_token(session, user, name, kind, token, lifetime))


def store_token(
    session: Session,
    user: User,
    name: str,
    kind: TokenKind,
    token: str,
    lifetime: timedelta | None,
) -> ApiToken:
    """Keep a token's digest (``issue_token`` makes a random one)."""
    row = ApiToken(
        user_id=user.id,
        name=name,
        kind=kind,
        token_sha256=token_digest(token),
        prefix=token[:10],
        expires_at=utcnow() + lifetime if lifetime is not None else None,
    )
    session.add(row)
    session.flush()
    return row


def login(session: Session, username: str, password: str, lifetime: timedelta) -> IssuedToken:
    user = session.scalar(select(User).where(User.username == username))
    if user is None or not user.active or user.password_hash is None:
        raise AuthError("wrong username or password")
    if not verify_password(user.password_hash, password):
        raise AuthError("wrong username or password")
    return issue_token(session, user, "login", TokenKind.session, lifetime)


def authenticate(session: Session, token: str) -> tuple[User, ApiToken]:
    """The user and token row behind a bearer token, or AuthError."""
    row = session.scalar(select(ApiToken).where(ApiToken.token_sha256 == token_digest(token)))
    now = utcnow()
    if row is None or row.revoked_at is not None:
        raise AuthError("unknown or revoked token")
    if row.expires_at is not None and row.expires_at <= now:
        raise AuthError("token expired")
    user = session.get(User, row.user_id)
    if user is None or not user.active:
        raise AuthError("user disabled")
    return user, row


def has_role(user: User, required: Role) -> bool:
    return Role(user.role) in ROLE_GRANTS[required]
