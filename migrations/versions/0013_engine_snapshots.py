"""engine snapshots: the trials are the one record of every fitness

Before, each campaign's engine state was rewritten with every result and kept every closed
iteration's fitnesses (each run's ``closed``) beside the trials table. Now the state is a
snapshot saved when an iteration closes (and at creation), and the server rebuilds the open
iterations' tells from the counted trials (``campaigns.load_engine``). Upgrading drops each
run's ``closed`` (the stored ``told`` is kept: telling it again is a no-op); going back rebuilds
both from the trials, so an older lab, which rewrote the whole state per result, resumes
exactly where this one stopped. No column changes.

Revision ID: 0013
Revises: 0012
Create Date: 2026-12-22
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "0013"
down_revision: str | None = "0012"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

CAMPAIGNS = sa.table(
    "campaigns", sa.column("id", sa.Integer()), sa.column("engine_state", sa.JSON())
)
TRIALS = sa.table(
    "trials",
    sa.column("campaign_id", sa.Integer()),
    sa.column("run_key", sa.Integer()),
    sa.column("iteration", sa.Integer()),
    sa.column("purpose", sa.String()),
    sa.column("policy_index", sa.Integer()),
    sa.column("fitness", sa.Float()),
    sa.column("counted", sa.Boolean()),
)

Json = dict[str, Any]


def _states() -> list[tuple[int, Json]]:
    """Every stored state of the PG/PGPR engine (the only one with runs of its own)."""
    rows = op.get_bind().execute(sa.select(CAMPAIGNS.c.id, CAMPAIGNS.c.engine_state))
    states = []
    for campaign_id, value in rows:
        state = json.loads(value) if isinstance(value, str) else value
        if state is not None and state.get("optimizer", "pg-pgpr") == "pg-pgpr":
            states.append((campaign_id, state))
    return states


def _store(campaign_id: int, state: Json) -> None:
    op.get_bind().execute(
        CAMPAIGNS.update().where(CAMPAIGNS.c.id == campaign_id).values(engine_state=state)
    )


def upgrade() -> None:
    for campaign_id, state in _states():
        if any("closed" in run for run in state["runs"]):
            runs = [{k: v for k, v in run.items() if k != "closed"} for run in state["runs"]]
            _store(campaign_id, {**state, "runs": runs})


def _fitnesses(campaign_id: int) -> dict[tuple[int, int], dict[int, float]]:
    """(run, iteration) -> policy index -> fitness, of the campaign's counted policy trials."""
    rows = op.get_bind().execute(
        sa.select(TRIALS.c.run_key, TRIALS.c.iteration, TRIALS.c.policy_index, TRIALS.c.fitness)
        .where(
            TRIALS.c.campaign_id == campaign_id,
            TRIALS.c.purpose == "policy",
            TRIALS.c.counted.is_(True),
        )
        .order_by(TRIALS.c.run_key, TRIALS.c.iteration, TRIALS.c.policy_index)
    )
    told: dict[tuple[int, int], dict[int, float]] = defaultdict(dict)
    for run_key, iteration, index, fitness in rows:
        told[(run_key, iteration)][index] = float(fitness)
    return told


def _old_run(run: Json, told: dict[tuple[int, int], dict[int, float]]) -> Json:
    """A run as the older lab stored it: ``closed`` its own closed iterations (a split child's
    begin after its fork), ``told`` the open one's counted fitnesses."""
    key, first = run["run_id"], (run["forked_at_iteration"] or 0) + 1
    closed = [
        [i, [f for _, f in sorted(told.get((key, i), {}).items())]]
        for i in range(first, run["iteration"] + 1)
    ]
    current = {} if run["finished"] else told.get((key, run["iteration"] + 1), {})
    return {**run, "told": [[m, f] for m, f in sorted(current.items())], "closed": closed}


def downgrade() -> None:
    for campaign_id, state in _states():
        told = _fitnesses(campaign_id)
        _store(campaign_id, {**state, "runs": [_old_run(run, told) for run in state["runs"]]})
