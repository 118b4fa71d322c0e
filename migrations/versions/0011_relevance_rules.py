"""relevance rules: a campaign stored before the spec named its rule ran the `fixed` one

The spec's default rule is now `null-quantile` (docs/engine.md); every stored spec without a
`relevance` key gets `"relevance": "fixed"`, what it ran, so that reading it back does not show
the new default. (The engine's stored state needs nothing: EngineSpec.from_json reads a state
without the key as `fixed`.)

Revision ID: 0011
Revises: 0007
Create Date: 2026-12-21
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "0011"
down_revision: str | None = "0007"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

CAMPAIGNS = sa.table("campaigns", sa.column("id", sa.Integer()), sa.column("spec", sa.JSON()))


# the spec fields of this revision; an older lab's spec forbids unknown keys
NEW_KEYS = ("relevance", "null_quantile", "null_draws", "one_freeze_per_iteration", "min_policies")


def _rewrite(change: Callable[[dict[str, Any]], dict[str, Any]]) -> None:
    connection = op.get_bind()
    for campaign_id, spec in connection.execute(sa.select(CAMPAIGNS.c.id, CAMPAIGNS.c.spec)):
        stored = json.loads(spec) if isinstance(spec, str) else spec
        changed = change(stored)
        if changed != stored:
            connection.execute(
                CAMPAIGNS.update().where(CAMPAIGNS.c.id == campaign_id).values(spec=changed)
            )


def upgrade() -> None:
    _rewrite(lambda spec: {"relevance": "fixed", **spec})


def downgrade() -> None:
    _rewrite(lambda spec: {k: v for k, v in spec.items() if k not in NEW_KEYS})
