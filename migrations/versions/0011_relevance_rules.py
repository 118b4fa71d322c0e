"""relevance rules: a campaign stored before the spec named its rule ran the `fixed` one

The spec's default rule is now `null-quantile` (docs/engine.md); every stored spec without a
`relevance` key gets `"relevance": "fixed"`, what it ran, so that reading it back does not show
the new default. (The engine's stored state needs nothing: EngineSpec.from_json reads a state
without the key as `fixed`.)

Revision ID: 0011
Revises: 0009
Create Date: 2026-12-21
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "0011"
down_revision: str | None = "0009"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

CAMPAIGNS = sa.table(
    "campaigns",
    sa.column("id", sa.Integer()),
    sa.column("spec", sa.JSON()),
    sa.column("engine_state", sa.JSON()),
)
ITERATIONS = sa.table("iterations", sa.column("id", sa.Integer()), sa.column("report", sa.JSON()))
# what this revision added; an older lab refuses unknown keys (its spec forbids them, its engine
# state and reports are read with **fields)
NEW_SPEC_KEYS = (
    "relevance",
    "null_quantile",
    "null_draws",
    "one_freeze_per_iteration",
    "min_policies",
)
NEW_RUN_KEYS = ("null_sum",)
NEW_REPORT_KEYS = ("threshold", "estimated")

Json = dict[str, Any]


def _rewrite(table: sa.TableClause, column: str, change: Callable[[Json], Json]) -> None:
    connection = op.get_bind()
    for row_id, value in connection.execute(sa.select(table.c.id, table.c[column])):
        stored = json.loads(value) if isinstance(value, str) else value
        if stored is None:
            continue
        changed = change(stored)
        if changed != stored:
            connection.execute(table.update().where(table.c.id == row_id).values({column: changed}))


def _without(data: Json, keys: Sequence[str]) -> Json:
    return {k: v for k, v in data.items() if k not in keys}


def _old_state(state: Json) -> Json:
    return {
        **state,
        "spec": _without(state["spec"], NEW_SPEC_KEYS),
        "runs": [_without(run, NEW_RUN_KEYS) for run in state["runs"]],
    }


def upgrade() -> None:
    _rewrite(CAMPAIGNS, "spec", lambda spec: {"relevance": "fixed", **spec})


def downgrade() -> None:
    _rewrite(CAMPAIGNS, "spec", lambda spec: _without(spec, NEW_SPEC_KEYS))
    _rewrite(CAMPAIGNS, "engine_state", _old_state)
    _rewrite(ITERATIONS, "report", lambda report: _without(report, NEW_REPORT_KEYS))
