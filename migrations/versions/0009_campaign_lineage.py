"""campaign lineage and housekeeping: parent (a branch's or a hand-off's), notes, tags, archived

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-21
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

import backend.db.types

revision: str = "0009"
down_revision: str | None = "0008"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("campaigns") as batch:
        batch.add_column(sa.Column("parent_id", sa.Integer(), nullable=True))
        batch.add_column(sa.Column("notes", sa.Text(), server_default="", nullable=False))
        batch.add_column(sa.Column("tags", sa.JSON(), server_default="[]", nullable=False))
        batch.add_column(
            sa.Column("archived_at", backend.db.types.UTCDateTime(timezone=True), nullable=True)
        )
        batch.create_foreign_key(
            op.f("fk_campaigns_parent_id_campaigns"), "campaigns", ["parent_id"], ["id"]
        )
        batch.create_index(op.f("ix_campaigns_parent_id"), ["parent_id"], unique=False)


def downgrade() -> None:
    with op.batch_alter_table("campaigns") as batch:
        batch.drop_index(op.f("ix_campaigns_parent_id"))
        batch.drop_constraint(op.f("fk_campaigns_parent_id_campaigns"), type_="foreignkey")
        batch.drop_column("archived_at")
        batch.drop_column("tags")
        batch.drop_column("notes")
        batch.drop_column("parent_id")
