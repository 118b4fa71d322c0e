"""Alembic environment: migrates the URL given by backend.db.migrate or the settings."""

from __future__ import annotations

from alembic import context

from backend.core.config import get_settings
from backend.db.models import Base
from backend.db.session import engine_for

config = context.config
url = config.attributes.get("database_url") or get_settings().database_url


def run_migrations() -> None:
    with engine_for(url).connect() as connection:
        context.configure(
            connection=connection,
            target_metadata=Base.metadata,
            render_as_batch=connection.dialect.name == "sqlite",
            compare_type=True,
        )
        with context.begin_transaction():
            context.run_migrations()
        connection.commit()


if context.is_offline_mode():
    raise SystemExit("offline migrations are not supported: give a database URL")
run_migrations()
