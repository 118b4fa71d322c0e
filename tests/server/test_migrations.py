"""The Alembic migrations build exactly the schema the models describe, constraints included."""

from __future__ import annotations

import re
from typing import get_args

import pytest
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Enum, inspect, text
from sqlalchemy.exc import IntegrityError

from backend.db.enums import Role, TrialStatus
from backend.db.migrate import alembic_config
from backend.db.models import Base, Campaign
from backend.db.session import engine_for, session_scope
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns
from server.support import small_spec, walked
from sim_worker.simulation.recording import RecordingKind as SimRecordingKind


def test_migrations_match_the_models(database_url: str) -> None:
    with engine_for(database_url).connect() as connection:
        context = MigrationContext.configure(connection, opts={"compare_type": True})
        assert compare_metadata(context, Base.metadata) == []
        tables = set(inspect(connection).get_table_names())
    assert set(Base.metadata.tables) <= tables
    assert "alembic_version" in tables


def test_every_enum_column_refuses_a_value_outside_its_enum(database_url: str) -> None:
    """The CHECK constraints are in the migrated database itself: raw SQL cannot store a status,
    kind, role, outcome or purpose the enum does not have (nor could another client)."""
    enum_tables = set()
    allowed: dict[str, set[str]] = {}  # constraint name -> the values the model's enum has
    for table in Base.metadata.sorted_tables:
        for column in table.columns:
            if isinstance(column.type, Enum):
                enum_tables.add(table.name)
                allowed[f"ck_{table.name}_{column.type.name}"] = set(column.type.enums)
    assert len(allowed) == 9 and allowed["ck_trials_trial_status"] == set(TrialStatus)
    assert allowed["ck_recordings_recording_kind"] == set(get_args(SimRecordingKind))
    with engine_for(database_url).connect() as connection:
        stored = {
            check["name"]: set(re.findall(r"'([^']*)'", check["sqltext"]))
            for table in enum_tables
            for check in inspect(connection).get_check_constraints(table)
        }
    assert stored == allowed
    with session_scope(database_url) as session:
        user = auth.create_user(session, "owner", Role.scientist, None)
        campaign = campaigns.create_from_spec(session, small_spec(), user.id)
        campaigns.start(session, campaign)
        campaign_id = campaign.id
    refused = [
        "UPDATE users SET role = 'root'",
        f"UPDATE campaigns SET status = 'archived' WHERE id = {campaign_id}",
        "UPDATE trials SET status = 'lost'",
        "UPDATE trials SET purpose = 'warmup'",
        "UPDATE iterations SET status = 'ajar'",
    ]
    for statement in refused:
        with pytest.raises(IntegrityError), engine_for(database_url).begin() as connection:
            connection.execute(text(statement))
    with engine_for(database_url).begin() as connection:
        connection.execute(text(f"UPDATE campaigns SET status = 'paused' WHERE id = {campaign_id}"))


def test_the_enum_migration_keeps_the_rows_a_database_holds(blank_database_url: str) -> None:
    """0006 on a database with rows: the rows stay, then the constraints hold; and it goes back."""
    config = alembic_config(blank_database_url)
    command.upgrade(config, "0005")
    engine = engine_for(blank_database_url)
    with engine.begin() as connection:
        connection.execute(
            text(
                "INSERT INTO users (username, role, active, created_at) "
                "VALUES ('old', 'operator', true, CURRENT_TIMESTAMP)"
            )
        )
    command.upgrade(config, "head")
    with engine.connect() as connection:
        assert connection.execute(text("SELECT role FROM users")).scalar_one() == "operator"
    with pytest.raises(IntegrityError), engine.begin() as connection:
        connection.execute(text("UPDATE users SET role = 'root'"))
    command.downgrade(config, "0005")
    with engine.begin() as connection:
        connection.execute(text("UPDATE users SET role = 'root'"))
    engine.dispose()


def test_the_relevance_migration_marks_older_specs_fixed(blank_database_url: str) -> None:
    """0011: a spec stored before the rules reads back as the `fixed` rule it ran; going back
    removes what an older lab would refuse."""
    config = alembic_config(blank_database_url)
    command.upgrade(config, "head")
    with session_scope(blank_database_url) as session:
        user = auth.create_user(session, "owner", Role.scientist, None)
        campaign = campaigns.create_from_spec(session, small_spec(), user.id)
        campaigns.start(session, campaign)
        campaign_id = campaign.id
    # just below 0011 (the columns of the migrations before it stay, as the ORM expects)
    below = ScriptDirectory.from_config(config).get_revision("0011").down_revision
    assert isinstance(below, str)
    command.downgrade(config, below)
    with session_scope(blank_database_url) as session:
        old = session.get_one(Campaign, campaign_id)
        assert old.spec["T_r"] == small_spec().T_r and "relevance" not in old.spec
        assert old.engine_state is not None and "relevance" not in old.engine_state["spec"]
        assert all("null_sum" not in run for run in old.engine_state["runs"])
    command.upgrade(config, "head")
    with session_scope(blank_database_url) as session:
        now = session.get_one(Campaign, campaign_id)
        assert CampaignSpec.model_validate(now.spec).relevance == "fixed"
        assert campaigns.load_engine(session, now).spec.relevance == "fixed"
    engine_for(blank_database_url).dispose()


def test_the_snapshot_migration_keeps_a_campaign_resumable_both_ways(
    blank_database_url: str,
) -> None:
    """0013 on a campaign stopped mid-iteration: going back rebuilds the older lab's whole state
    (every closed iteration's fitnesses and the open one's) from the trials; coming forward
    drops the closed ones again, and the engine resumes exactly where it stood."""
    url = blank_database_url
    config = alembic_config(url)
    command.upgrade(config, "head")
    policy = queue.QueuePolicy(60.0, 3, 3)
    with session_scope(url) as session:
        user = auth.create_user(session, "owner", Role.scientist, None)
        worker = auth.create_user(session, "worker", Role.worker, None)
        worker_id = queue.register_worker(session, worker.id, "w", "host").id
        campaign = campaigns.create_from_spec(session, small_spec(n_iter=3), user.id)
        campaigns.start(session, campaign)
        campaign_id = campaign.id
    for n in range(6):  # iteration 1 (p = 4) closed, two results of iteration 2 in
        with session_scope(url) as session:
            (lease,) = queue.claim(session, policy, worker_id, 1, campaign_ids=[campaign_id])
            metrics = walked(1.0 + 0.25 * n)
            queue.submit_result(session, lease.trial_id, lease.lease_id, metrics, None, None)
    with session_scope(url) as session:
        now = campaigns.load_engine(session, session.get_one(Campaign, campaign_id))
        state, asked = now.state(), now.ask()
        stored = session.get_one(Campaign, campaign_id).engine_state
        assert stored is not None and stored["runs"][0]["told"] == []  # the snapshot of close 1
        assert [m for m, _ in state["runs"][0]["told"]] == [0, 1]
    below = ScriptDirectory.from_config(config).get_revision("0013").down_revision
    assert isinstance(below, str)
    command.downgrade(config, below)
    with session_scope(url) as session:
        old = session.get_one(Campaign, campaign_id).engine_state
        assert old is not None
        closed = [[1, [1.0, 1.25, 1.5, 1.75]]]
        assert old == {**state, "runs": [{**state["runs"][0], "closed": closed}]}
    command.upgrade(config, "head")
    with session_scope(url) as session:
        again = session.get_one(Campaign, campaign_id)
        assert again.engine_state is not None and "closed" not in again.engine_state["runs"][0]
        resumed = campaigns.load_engine(session, again)
        assert resumed.state() == state and resumed.ask() == asked
    engine_for(url).dispose()
