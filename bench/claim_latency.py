"""Claim latency of the trial queue: p50 / p99 of one claim (``queue.claim_now``, as the server
runs it) with N queued trials and C concurrent claimer processes, on a throwaway PostgreSQL
database (or --database-url).

    .venv/bin/python bench/claim_latency.py --trials 10000 --claimers 8 --json
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import secrets
import statistics
import time
from typing import Any

from bench_common import throwaway_pg_database
from sqlalchemy import insert, text
from sqlalchemy.engine import make_url

from backend.db.enums import Role, TrialStatus
from backend.db.migrate import upgrade
from backend.db.models import Trial
from backend.db.session import engine_for, lease_scope, session_scope
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns

POLICY = queue.QueuePolicy(lease_s=3600.0, max_attempts=3, max_proposals=2)


def fill(url: str, n_trials: int, n_claimers: int) -> list[int]:
    """A running campaign with ``n_trials`` queued trials; the claimers' worker ids."""
    upgrade(url)
    with session_scope(url) as session:
        user = auth.create_user(session, f"bench-{secrets.token_hex(3)}", Role.worker, None)
        spec = CampaignSpec.model_validate(
            {"name": "bench", "algorithm": "pg", "n_iter": 1, "rewalks": 0}
        )
        campaign = campaigns.create_from_spec(session, spec, user.id)
        campaigns.start(session, campaign)
        template = session.query(Trial).filter_by(campaign_id=campaign.id).first()
        assert template is not None
        rows = [
            {
                "campaign_id": campaign.id,
                "run_key": 0,
                "iteration": 1,
                "policy_index": template.policy_index,
                "proposal": 1000 + index,  # distinct rows of the same policy
                "status": TrialStatus.queued,
                "values": template.values,
                "perturbation": template.perturbation,
                "seed": template.seed,
                "attempts": 0,
                "failures": 0,
                "counted": False,
            }
            for index in range(n_trials - 16)
        ]
        session.execute(insert(Trial), rows)
        ids = [queue.register_worker(session, user.id, f"c{i}", "b").id for i in range(n_claimers)]
    if make_url(url).get_backend_name() == "postgresql":  # what autovacuum does after a bulk insert
        with engine_for(url).connect() as connection:
            connection.execute(text("ANALYZE trials"))
            connection.commit()
    return ids


def claimer(url: str, worker_id: int, start_at: float) -> list[float]:
    """Claim one trial per transaction until the queue is empty; each claim's seconds."""
    with lease_scope(url):  # the claim's pool connects before the start line
        pass
    time.sleep(max(0.0, start_at - time.time()))
    latencies = []
    while True:
        began = time.perf_counter()
        got = queue.claim_now(url, POLICY, worker_id, 1)
        latencies.append(time.perf_counter() - began)
        if not got:
            return latencies[:-1]


def percentile(sorted_values: list[float], q: float) -> float:
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]


def measure(url: str, n_trials: int, n_claimers: int) -> dict[str, Any]:
    worker_ids = fill(url, n_trials, n_claimers)
    start_at = time.time() + 3.0
    context = multiprocessing.get_context("spawn")
    with context.Pool(n_claimers) as pool:
        began = time.perf_counter()
        per_claimer = pool.starmap(claimer, [(url, w, start_at) for w in worker_ids])
        wall_s = time.perf_counter() - began - 3.0
    latencies = sorted(x for claims in per_claimer for x in claims)
    assert len(latencies) == n_trials, (len(latencies), n_trials)
    return {
        "database": make_url(url).get_backend_name(),
        "queued_trials": n_trials,
        "claimers": n_claimers,
        "claims": len(latencies),
        "p50_ms": round(1e3 * statistics.median(latencies), 2),
        "p99_ms": round(1e3 * percentile(latencies, 0.99), 2),
        "max_ms": round(1e3 * latencies[-1], 2),
        "claims_per_s": round(len(latencies) / wall_s, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10_000)
    parser.add_argument("--claimers", type=int, default=8)
    parser.add_argument("--database-url", help="default: a throwaway PostgreSQL database")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with throwaway_pg_database(args.database_url) as url:
        try:
            result = measure(url, args.trials, args.claimers)
        finally:
            engine_for(url).dispose()
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))


if __name__ == "__main__":
    main()
