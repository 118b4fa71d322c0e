"""enum columns: every status, kind, role, outcome and purpose column holds its enum's values only

VARCHAR columns of the same lengths, each with a CHECK constraint
(``backend.db.types.checked_enum``), on SQLite and PostgreSQL alike. The values are written out
here, as they were at this revision.

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-17
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0006"
down_revision: str | None = "0005"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

# table -> (column, VARCHAR length, constraint name, values)
COLUMNS: dict[str, list[tuple[str, int, str, tuple[str, ...]]]] = {
    "users": [("role", 16, "role", ("admin", "scientist", "operator", "viewer", "worker"))],
    "api_tokens": [("kind", 16, "token_kind", ("session", "api", "playback"))],
    "campaigns": [
        (
            "status",
            16,
            "campaign_status",
            ("draft", "running", "paused", "finished", "cancelled"),
        ),
        ("robot_kind", 16, "robot_kind", ("simulated", "real")),
    ],
    "iterations": [("status", 16, "iteration_status", ("open", "closed"))],
    "trials": [
        ("purpose", 8, "trial_purpose", ("policy", "rewalk")),
        (
            "status",
            24,
            "trial_status",
            (
                "queued",
                "leased",
                "awaiting_operator",
                "scored",
                "succeeded",
                "failed",
                "invalidated",
                "cancelled",
            ),
        ),
    ],
    "trial_attempts": [
        (
            "outcome",
            16,
            "attempt_outcome",
            ("running", "succeeded", "expired", "failed", "released"),
        )
    ],
    "recordings": [("kind", 16, "recording_kind", ("simulated", "commanded"))],
}


def _enum(length: int, name: str, values: tuple[str, ...]) -> sa.Enum:
    return sa.Enum(*values, name=name, native_enum=False, create_constraint=True, length=length)


def upgrade() -> None:
    for table, columns in COLUMNS.items():
        with op.batch_alter_table(table) as batch:
            for column, length, name, values in columns:
                batch.alter_column(
                    column,
                    existing_type=sa.String(length=length),
                    type_=_enum(length, name, values),
                    existing_nullable=False,
                )


def downgrade() -> None:
    for table, columns in COLUMNS.items():
        with op.batch_alter_table(table) as batch:
            for column, length, name, values in columns:
                batch.alter_column(
                    column,
                    existing_type=_enum(length, name, values),
                    type_=sa.String(length=length),
                    existing_nullable=False,
                )
