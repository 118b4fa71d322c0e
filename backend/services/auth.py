"""Users, passwords (argon2) and bearer tokens (random, stored as SHA-256)."""

from __future__ import annotations

import hashlib
import secrets
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from functools import lru_cache
from itertools import chain

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError
from sqlalchemy import delete, event, select
from sqlalchemy.orm import Session, UOWTransaction

from backend.core.config import Settings, get_settings
from backend.core.errors import BodyError, Conflict
from backend.db.enums import Role, TokenKind
from backend.db.models import ApiToken, User
from backend.db.session import session_scope
from backend.db.types import utcnow

TOKEN_PREFIX = "sl_"
PLAYBACK_TOKEN_PREFIX = "slp_"
MIN_TOKEN_CHARS = 32


def password_hasher(settings: Settings) -> PasswordHasher:
    """argon2id with the settings' cost (the production defaults; the tests set cheap ones)."""
    return PasswordHasher(
        time_cost=settings.argon2_time_cost,
        memory_cost=settings.argon2_memory_kib,
        parallelism=settings.argon2_parallelism,
    )


@lru_cache(maxsize=1)
def _argon2() -> tuple[PasswordHasher, str]:
    """The process's hasher (its settings read once), and a dummy hash verified for an unknown
    user (or one without a password), so that it answers in the time a known user with a wrong
    password takes: user names cannot be told apart by timing."""
    hasher = password_hasher(get_settings())
    return hasher, hasher.hash(secrets.token_urlsafe(16))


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


class Throttled(AuthError):
    """Too many failed log-ins for a user name or from a client address (maps to 429)."""

    def __init__(self, retry_after_s: float) -> None:
        super().__init__("too many failed log-ins; try again later")
        self.retry_after_s = retry_after_s


@dataclass
class LoginThrottle:
    """Failed log-ins in a sliding window, per user name and per client address, in process.

    After ``max_per_user`` failures for one user name (whoever sends them), or ``max_per_client``
    from one address (whatever names it tries) within ``window_s``, log-ins for that name or from
    that address answer 429 until the oldest failure leaves the window, even with the right
    password. A success clears the user name's failures (not the address's)."""

    max_per_user: int = 10
    max_per_client: int = 30
    window_s: float = 300.0
    clock: Callable[[], float] = time.monotonic
    _failures: dict[str, deque[float]] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def _keys(self, username: str, client: str) -> tuple[tuple[str, int], tuple[str, int]]:
        return (f"user:{username.casefold()}", self.max_per_user), (
            f"client:{client}",
            self.max_per_client,
        )

    def _recent(self, key: str, now: float) -> deque[float]:
        failures = self._failures.setdefault(key, deque())
        while failures and failures[0] <= now - self.window_s:
            failures.popleft()
        return failures

    def check(self, username: str, client: str) -> None:
        """Raise Throttled if the name or the address has failed too often lately."""
        with self._lock:
            now = self.clock()
            for key, limit in self._keys(username, client):
                failures = self._recent(key, now)
                if len(failures) >= limit:
                    raise Throttled(max(1.0, failures[0] + self.window_s - now))

    def failed(self, username: str, client: str) -> None:
        with self._lock:
            now = self.clock()
            for key, _ in self._keys(username, client):
                self._recent(key, now).append(now)
            if len(self._failures) > 100_000:  # bounded memory: drop the emptied keys
                for key in [k for k, v in self._failures.items() if not self._recent(k, now)]:
                    del self._failures[key]

    def succeeded(self, username: str) -> None:
        with self._lock:
            self._failures.pop(self._keys(username, "")[0][0], None)


@dataclass(frozen=True)
class IssuedToken:
    token: str  # shown once, never stored
    row: ApiToken


def hash_password(password: str) -> str:
    return _argon2()[0].hash(password)


def verify_password(password_hash: str, password: str) -> bool:
    try:
        return _argon2()[0].verify(password_hash, password)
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


def login(
    session: Session,
    username: str,
    password: str,
    lifetime: timedelta,
    throttle: LoginThrottle | None = None,
    client: str = "",
) -> IssuedToken:
    """A session token; AuthError for wrong credentials, Throttled after too many failures.

    An unknown user verifies a dummy hash, so every failure takes the same argon2 time."""
    if throttle is not None:
        throttle.check(username, client)
    user = session.scalar(select(User).where(User.username == username))
    usable = user is not None and user.active and user.password_hash is not None
    stored = user.password_hash if user is not None and user.password_hash else _argon2()[1]
    verified = verify_password(stored, password)
    if user is None or not usable or not verified:
        if throttle is not None:
            throttle.failed(username, client)
        raise AuthError("wrong username or password")
    if throttle is not None:
        throttle.succeeded(username)
    purge_sessions(session)
    return issue_token(session, user, "login", TokenKind.session, lifetime)


def purge_sessions(session: Session) -> None:
    """Delete the log-in sessions that ended (expired, logged out, revoked): no token of theirs
    opens anything, so a log-in never piles up rows; the open ones are those of the last
    ``session_hours``."""
    ended = (ApiToken.revoked_at.is_not(None)) | (ApiToken.expires_at <= utcnow())
    session.execute(delete(ApiToken).where(ApiToken.kind == TokenKind.session, ended))


def end_sessions(session: Session, user: User, keep_token_id: int | None = None) -> int:
    """Revoke the user's open log-in sessions (all but ``keep_token_id``); how many ended."""
    rows = session.scalars(
        select(ApiToken).where(
            ApiToken.user_id == user.id,
            ApiToken.kind == TokenKind.session,
            ApiToken.revoked_at.is_(None),
        )
    ).all()
    ended = [row for row in rows if row.id != keep_token_id]
    for row in ended:
        row.revoked_at = utcnow()
    return len(ended)


def set_password(
    session: Session, user: User, password: str, keep_token_id: int | None = None
) -> int:
    """A new password (hashed); every other log-in session of the user ends. API tokens keep
    working: revoke them apart."""
    user.password_hash = hash_password(password)
    session.add(user)
    return end_sessions(session, user, keep_token_id)


def change_password(
    session: Session,
    user: User,
    token: ApiToken,
    current: str,
    new: str,
    throttle: LoginThrottle | None = None,
    client: str = "",
) -> int:
    """The caller changes their own password, proving the current one (counted as a failed
    log-in when wrong, so it cannot be guessed here either); the sessions ended."""
    if throttle is not None:
        throttle.check(user.username, client)
    if user.password_hash is None:
        raise Conflict(f"{user.username} is a token-only account: it has no password to change")
    if not verify_password(user.password_hash, current):
        if throttle is not None:
            throttle.failed(user.username, client)
        raise BodyError(("current_password",), "is not your current password")
    if new == current:
        raise BodyError(("new_password",), "is your current password; choose another")
    keep = token.id if token.kind == TokenKind.session else None
    return set_password(session, user, new, keep)


def logout(session: Session, token: str) -> ApiToken:
    """End the log-in session of ``token`` (revoked at once); an API token is refused."""
    row = _token_row(session, token)
    if row is None or row.kind != TokenKind.session:
        raise Conflict("this is not a log-in session; an API token is revoked under /api/tokens")
    row.revoked_at = row.revoked_at or utcnow()
    return row


@dataclass(frozen=True)
class PlaybackLink:
    token: str
    expires_at: datetime


def issue_playback_token(
    session: Session, user: User, scope: str, lifetime: timedelta
) -> PlaybackLink:
    """A short-lived token that opens the one playback file ``scope`` (and nothing else).

    Expired playback tokens are deleted on the way, so they do not pile up."""
    now = utcnow()
    session.execute(
        delete(ApiToken).where(ApiToken.kind == TokenKind.playback, ApiToken.expires_at < now)
    )
    token = PLAYBACK_TOKEN_PREFIX + secrets.token_urlsafe(24)
    row = store_token(session, user, "playback link", TokenKind.playback, token, lifetime)
    row.scope = scope
    assert row.expires_at is not None
    return PlaybackLink(token, row.expires_at)


def authenticate(session: Session, token: str, scope: str | None = None) -> tuple[User, ApiToken]:
    """The user and token row behind a bearer token, or AuthError.

    A playback link's token is accepted only for its own ``scope`` (one playback file)."""
    row = _token_row(session, token)
    if row is None or row.revoked_at is not None:
        raise AuthError("unknown or revoked token")
    if row.kind == TokenKind.playback and (scope is None or row.scope != scope):
        raise AuthError("a playback link's token opens its own playback file only")
    _check_unexpired(row)
    user = session.get(User, row.user_id)
    if user is None or not user.active:
        raise AuthError("user disabled")
    return user, row


def _token_row(session: Session, token: str) -> ApiToken | None:
    return session.scalar(select(ApiToken).where(ApiToken.token_sha256 == token_digest(token)))


def _check_unexpired(row: ApiToken) -> None:
    if row.expires_at is not None and row.expires_at <= utcnow():
        raise AuthError("token expired")


@dataclass
class TokenCache:
    """Bearer tokens authenticated in the last ``ttl_s``, so that a request (a worker's claim,
    say) skips the token and user lookups. A token revoked, or a user changed, through this
    process clears it at once (at commit); a change made by another process is seen within
    ``ttl_s``. Keyed on the database and the token's digest; playback links are not cached."""

    ttl_s: float = 2.0
    max_entries: int = 10_000
    clock: Callable[[], float] = time.monotonic
    _entries: dict[tuple[str, str], tuple[float, User, ApiToken]] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def cached(self, database_url: str, token: str) -> User | None:
        """The user behind ``token`` if it was authenticated in the last ``ttl_s`` (AuthError if
        it has expired since), else None; no I/O."""
        with self._lock:
            cached = self._entries.get((database_url, token_digest(token)))
        if cached is None or self.clock() - cached[0] >= self.ttl_s:
            return None
        _check_unexpired(cached[2])
        return cached[1]

    def user(self, database_url: str, token: str) -> User:
        """The user behind ``token`` (not a playback link's), or AuthError."""
        user = self.cached(database_url, token)
        if user is not None:
            return user
        with session_scope(database_url) as session:
            user, row = authenticate(session, token)
        with self._lock:
            if len(self._entries) >= self.max_entries:
                self._entries.clear()
            self._entries[(database_url, token_digest(token))] = (self.clock(), user, row)
        return user

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()


TOKENS = TokenCache()
_CLEARS_TOKENS = "clears_tokens"


@event.listens_for(Session, "after_flush")
def _note_credentials(session: Session, _flush: UOWTransaction) -> None:
    if any(isinstance(row, User | ApiToken) for row in chain(session.dirty, session.deleted)):
        session.info[_CLEARS_TOKENS] = True


@event.listens_for(Session, "after_commit")
def _clear_tokens(session: Session) -> None:
    if session.info.pop(_CLEARS_TOKENS, False):
        TOKENS.clear()


def has_role(user: User, required: Role) -> bool:
    return Role(user.role) in ROLE_GRANTS[required]
