"""How long `stridelab lab` takes to stop on Ctrl-C with both workers mid-walk: from the SIGINT
to the lab's exit, which comes after its workers' (each ends its simulation process first).

    .venv/bin/python bench/lab_stop.py --repeats 5 --json

Issue 23 bounds this at 10 s; tests/server/test_lab_stop.py checks the mechanism (each worker
hands its trial back, none is killed) and the configured bounds, and the time is measured here.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import tempfile
import time
from contextlib import closing
from pathlib import Path
from typing import Any

from bench_common import admin_client, machine, report, tokens

from backend.db.migrate import upgrade
from backend.lab import WORKER_KILLED

ROOT = Path(__file__).resolve().parents[1]
STRIDELAB = ROOT / ".venv" / "bin" / "stridelab"
PORT = 8767
BOUND_S = 10.0  # issue 23
# The paper's parameters and 20 s walks: each takes seconds of simulation, so both workers are
# mid-walk at the signal.
SPEC = {
    "name": "stop",
    "algorithm": "pg",
    "rewalks": 0,
    "task": {"kind": "line", "duration_s": 20.0, "speed_m_per_s": 0.1},
}


def wait(condition: Any, what: str, timeout_s: float = 300.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"no {what} within {timeout_s} s")
        time.sleep(0.1)


def one_stop(folder: Path) -> tuple[float, int]:
    """Start a lab with two workers, start a campaign, SIGINT the group once both walk; seconds
    from the signal to the lab's exit, and how many workers the lab had to kill."""
    url = f"sqlite:///{folder / 'lab.db'}"
    upgrade(url)
    admin_token, _ = tokens(url)
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": url,
        "STRIDELAB_VAR_DIR": str(folder / "var"),
        "STRIDELAB_STATIC_DIR": str(folder / "none"),
    }
    args = [str(STRIDELAB), "lab", "--port", str(PORT), "--workers", "2"]
    with (folder / "lab.log").open("wb") as log:
        lab = subprocess.Popen(
            args, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
    try:
        with closing(admin_client(f"http://127.0.0.1:{PORT}", admin_token, 300.0)) as api:
            made = api.post("/api/campaigns", params={"start": "true"}, json=SPEC).json()
            trials = f"/api/campaigns/{made['id']}/trials"
            wait(lambda: len(api.get(trials, params={"status": "leased"}).json()) == 2, "walks")
        started = time.perf_counter()
        os.killpg(lab.pid, signal.SIGINT)
        lab.wait(timeout=120)
        stop_s = time.perf_counter() - started
        return stop_s, (folder / "lab.log").read_text().count(WORKER_KILLED)
    finally:
        if lab.poll() is None:
            os.killpg(lab.pid, signal.SIGKILL)
        lab.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    options = parser.parse_args()
    stops_s, killed = [], 0
    for _ in range(options.repeats):
        with tempfile.TemporaryDirectory() as folder:
            stop_s, killed_here = one_stop(Path(folder))
        stops_s.append(stop_s)
        killed += killed_here
    result: dict[str, Any] = {
        **machine(),
        "load_average_1min": os.getloadavg()[0],
        "stops_s": [round(s, 2) for s in stops_s],
        "median_stop_s": round(statistics.median(stops_s), 2),
        "max_stop_s": round(max(stops_s), 2),
        "bound_s": BOUND_S,
        "within_bound": sum(s <= BOUND_S for s in stops_s),
        "workers_killed": killed,
    }
    report(result, options.json)


if __name__ == "__main__":
    main()
