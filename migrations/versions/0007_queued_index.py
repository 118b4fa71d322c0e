"""queued index: a partial index of the queued trials' ids, the claim's pick

Without it PostgreSQL's planner may walk the primary key and filter on the status, past every
trial already claimed: a claim's cost grew with the claims before it.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-17
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0007"
down_revision: str | None = "0006"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

QUEUED = sa.text("status = 'queued'")


def upgrade() -> None:
    op.create_index(
        "ix_trials_queued_id", "trials", ["id"], postgresql_where=QUEUED, sqlite_where=QUEUED
    )


def downgrade() -> None:
    op.drop_index("ix_trials_queued_id", table_name="trials")
