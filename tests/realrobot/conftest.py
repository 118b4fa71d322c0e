"""Fixtures of the real-robot tests: robots, operators and small started real campaigns."""

from __future__ import annotations

import secrets
from collections.abc import Callable
from typing import Any

import pytest

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.models import Robot, User
from backend.db.session import session_scope
from backend.services import auth, campaigns
from realrobot.support import Person, real_spec


@pytest.fixture
def person(settings: Settings) -> Callable[[Role], Person]:
    """``person(role)``: a new user with that role, and an API token for them."""

    def make(role: Role) -> Person:
        with session_scope(settings.database_url) as session:
            user = auth.create_user(session, f"{role}-{secrets.token_hex(3)}", role, None)
            token = auth.issue_token(session, user, "test", TokenKind.api).token
            return Person(user.id, user.username, token)

    return make


@pytest.fixture
def robot(settings: Settings) -> Callable[[str], int]:
    """``robot(name)``: the id of a newly registered robot."""

    def make(name: str) -> int:
        with session_scope(settings.database_url) as session:
            row = Robot(name=name, notes="")
            session.add(row)
            session.flush()
            return row.id

    return make


@pytest.fixture
def real_campaign(settings: Settings) -> Callable[..., int]:
    """``real_campaign(robot_name, **spec overrides)``: a started real campaign (p = 2)."""

    def make(robot_name: str, **overrides: Any) -> int:
        with session_scope(settings.database_url) as session:
            owner = auth.create_user(session, f"sci-{secrets.token_hex(3)}", Role.scientist, None)
            spec = real_spec(robot_name, **overrides)
            campaign = campaigns.create_from_spec(session, spec, owner.id)
            campaigns.start(session, campaign)
            return campaign.id

    return make


@pytest.fixture
def user_row(settings: Settings) -> Callable[[int], User]:
    def get(user_id: int) -> User:
        with session_scope(settings.database_url) as session:
            return session.get_one(User, user_id)

    return get
