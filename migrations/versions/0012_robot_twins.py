"""robot twins: a robot may carry a twin profile (sim_worker/simulation/twin.py), the seeded
simulated unit its campaigns are walked on by an emulated operator (docs/real-robot.md, "Twins")

Revision ID: 0012
Revises: 0011
Create Date: 2026-12-22
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0012"
down_revision: str | None = "0011"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("robots") as batch:
        batch.add_column(sa.Column("twin", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("robots") as batch:
        batch.drop_column("twin")
