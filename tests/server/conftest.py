"""Fixtures of the server tests: small campaigns made straight through the services."""

from __future__ import annotations

import secrets
from collections.abc import Callable
from typing import Any

import pytest

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.session import session_scope
from backend.queue import leases as queue
from backend.services import auth, campaigns
from server.support import small_spec


@pytest.fixture
def policy(settings: Settings) -> queue.QueuePolicy:
    return queue.QueuePolicy(settings.lease_s, settings.max_attempts, settings.max_proposals)


@pytest.fixture
def started_campaign(settings: Settings) -> Callable[..., int]:
    """``started_campaign(**spec overrides)``: the id of a running campaign."""

    def make(**overrides: Any) -> int:
        with session_scope(settings.database_url) as session:
            name = f"scientist-{secrets.token_hex(3)}"
            user = auth.create_user(session, name, Role.scientist, None)
            campaign = campaigns.create_from_spec(session, small_spec(**overrides), user.id)
            campaigns.start(session, campaign)
            return campaign.id

    return make


@pytest.fixture
def worker_id(settings: Settings) -> int:
    with session_scope(settings.database_url) as session:
        user = auth.create_user(session, "worker-user", Role.worker, None)
        return queue.register_worker(session, user.id, "w", "host").id
