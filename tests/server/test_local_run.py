"""`stridelab campaign run --local SPEC --iterations N --json` for the paper's PG and PGPR
examples (with shorter walks, PGPR's PR_start below N): the best fitness rises and PGPR, which
may freeze from PR_start on, uses fewer experiments."""

from __future__ import annotations

import itertools
import json
import subprocess
from pathlib import Path
from typing import Any

import yaml

from server.support import SHORT_TASK, example_spec

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
ITERATIONS = 6
PR_START = 3  # below ITERATIONS: line 15's test runs at iterations 3 to 6


def run_local(tmp_path: Path, example: str) -> dict[str, Any]:
    spec = tmp_path / example
    spec.write_text(yaml.safe_dump(example_spec(example, task=SHORT_TASK, PR_start=PR_START)))
    command = ["campaign", "run", "--local", str(spec), "--iterations", str(ITERATIONS)]
    done = subprocess.run(
        [str(STRIDELAB), *command, "--json", "--workers", "2"],
        capture_output=True,
        text=True,
        timeout=240,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    summary: dict[str, Any] = json.loads(done.stdout)
    return summary


def test_local_runs_of_the_paper_examples(tmp_path: Path) -> None:
    pg, pgpr = run_local(tmp_path, "paper-pg.yaml"), run_local(tmp_path, "paper-pgpr.yaml")
    for summary in (pg, pgpr):
        lines = summary["iterations"]
        assert summary["status"] == "finished"
        # PGPR ends early when every parameter has become irrelevant (no search direction left)
        assert [line["iteration"] for line in lines] == list(range(1, len(lines) + 1))
        assert {"iteration", "best_walk_fitness", "mean_fitness", "experiments", "relevant"} <= set(
            lines[0]
        )
        best = [line["best_walk_fitness"] for line in lines]
        assert best == sorted(best) and best[-1] > best[0], best
        experiments = [line["experiments"] for line in lines]
        assert experiments == sorted(experiments) and experiments[-1] == summary["experiments"]
        # X^i re-walked on held-out seeds after each iteration, counted apart from the experiments
        assert summary["x0_fitness"] is not None and summary["x0_fitness_sd"] >= 0.0
        assert all(line["x_fitness"] is not None and line["x_fitness_sd"] >= 0.0 for line in lines)
        walked = [summary["x0_fitness"], *(line["x_fitness"] for line in lines)]
        assert summary["best_fitness"] == max(walked) and summary["best_rule"] == "best_rewalked"
        assert summary["best_values"] is not None and summary["best_walk_values"] is not None
        assert summary["best_walk_fitness"] >= max(best)
    assert len(pg["iterations"]) == ITERATIONS and pg["experiments"] == 16 * ITERATIONS
    relevant = [set(line["relevant"]) for line in pgpr["iterations"]]
    assert all(len(j) == 8 for j in relevant[: PR_START - 1])  # every parameter kept before
    assert all(later <= earlier for earlier, later in itertools.pairwise(relevant))
    # the default rule (null-quantile at its median): a parameter is frozen once its relevance is
    # at or below the median of its own null, which 8 parameters over 4 tests do not all escape
    assert len(relevant[-1]) < 8 and pgpr["experiments"] < pg["experiments"]
    # eq. (4): p^0 = Lambda k = 16, then p^i = Lambda |J^i|
    assert pgpr["experiments"] == 16 + sum(2 * len(j) for j in relevant[:-1])
