"""Trial throughput through a real server and N workers, as a ratio of the trial runner alone.

Runs a shortened paper PG campaign through `stridelab serve` (SQLite) and `stridelab worker`
processes, then re-runs the very same trials (values, seeds) with `run_trial` in one process.

    .venv/bin/python bench/throughput.py --iterations 2 --workers 1 --json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
import time
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml
from bench_common import admin_client, tokens

from backend.db.migrate import upgrade
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PORT = 8765


def through_server(folder: Path, spec: dict[str, Any], n_workers: int) -> dict[str, Any]:
    url = f"sqlite:///{folder / 'bench.db'}"
    upgrade(url)
    admin_token, worker_token = tokens(url)
    env = {**os.environ, "STRIDELAB_DATABASE_URL": url, "STRIDELAB_WORKER_TOKEN": worker_token}
    env["STRIDELAB_STATIC_DIR"] = str(folder / "none")
    server = subprocess.Popen(
        [str(STRIDELAB), "serve", "--port", str(PORT)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{PORT}"
    try:
        api = admin_client(base, admin_token)
        campaign_id = api.post("/api/campaigns", params={"start": "true"}, json=spec).json()["id"]
        workers = [
            subprocess.Popen(
                [str(STRIDELAB), "worker", "--server", base, "--exit-when-idle"],
                env=env,
                stderr=subprocess.DEVNULL,
            )
            for _ in range(n_workers)
        ]
        for worker in workers:
            worker.wait()
        exported = api.get(f"/api/campaigns/{campaign_id}/export.json").json()
        attempts = [api.get(f"/api/trials/{t['id']}/attempts").json() for t in exported["trials"]]
    finally:
        server.terminate()
        server.wait()
    leases = sorted(
        (_time(a["started_at"]), _time(a["ended_at"])) for trial in attempts for a in trial
    )
    span_s = (leases[-1][1] - leases[0][0]).total_seconds()
    held_s = sum((end - begin).total_seconds() for begin, end in leases)
    assert exported["campaign"]["status"] == "finished"
    return {"trials": exported["trials"], "span_s": span_s, "mean_lease_s": held_s / len(leases)}


def _time(stamp: str) -> datetime:
    return datetime.fromisoformat(stamp.replace("Z", "+00:00"))


def runner_alone(trials: list[dict[str, Any]], spec: dict[str, Any]) -> float:
    task, weights = Task.model_validate(spec["task"]), FitnessWeights(**spec["weights"])
    began = time.perf_counter()
    for trial in trials:
        outcome = run_trial(trial["values"], task, seed=trial["seed"], weights=weights)
        assert outcome.metrics.fitness == trial["fitness"], "the same trial must give the same walk"
    return time.perf_counter() - began


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=2)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--spec", type=Path, default=ROOT / "examples" / "paper-pg.yaml")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    spec = yaml.safe_load(args.spec.read_text())
    spec.pop("N_iter", None)
    spec["n_iter"] = args.iterations
    with tempfile.TemporaryDirectory() as folder:
        served = through_server(Path(folder), spec, args.workers)
    alone_s = runner_alone(served["trials"], spec)
    n = len(served["trials"])
    result = {
        "trials": n,
        "walk_s": spec["task"]["duration_s"],
        "workers": args.workers,
        "server_trials_per_s": round(n / served["span_s"], 3),
        "runner_trials_per_s": round(n / alone_s, 3),
        "ratio_per_worker": round(alone_s / served["span_s"] / args.workers, 3),
        "runner_s_per_trial": round(alone_s / n, 4),
        "mean_lease_s": round(served["mean_lease_s"], 4),  # claim to result, per trial
    }
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))


if __name__ == "__main__":
    main()
