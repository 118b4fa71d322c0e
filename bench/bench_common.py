"""What the bench scripts share: best-of timing, the machine, and how a result is printed."""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable
from typing import Any


def timing_arguments(doc: str | None, duration_s: float, repeats: int) -> argparse.Namespace:
    """--duration (s of walk), --repeats (best of) and --json, with these defaults."""
    parser = argparse.ArgumentParser(description=doc)
    parser.add_argument("--duration", type=float, default=duration_s)
    parser.add_argument("--repeats", type=int, default=repeats)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    return parser.parse_args()


def best_wall_s(runs: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """The least wall time of each run over ``repeats`` rounds, interleaved against load drift."""
    best = dict.fromkeys(runs, float("inf"))
    for _ in range(repeats):
        for name, run in runs.items():
            started = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - started)
    return best


def machine() -> dict[str, Any]:
    return {
        "cpu": platform.processor() or platform.machine(),
        "cpus_available": len(os.sched_getaffinity(0)),
    }


def report(result: dict[str, Any], as_json: bool) -> None:
    """One JSON object, or one aligned ``key: value`` line per figure."""
    if as_json:
        print(json.dumps(result))
        return
    for key, value in result.items():
        print(f"{key:>40}: {value}")
