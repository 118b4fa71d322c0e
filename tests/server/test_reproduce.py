"""`stridelab reproduce` (shortened: 2 sessions, 2 iterations, 1 s walks): the paper's section
6.1 through the lab's database as one study, and a report with the paper's tables and figures."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from sqlalchemy import select

from backend.db.models import Campaign, Study
from backend.db.session import session_scope
from backend.services.reproduce import RULES
from backend.services.reproduction_report import RunData

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
PNG = b"\x89PNG\r\n\x1a\n"


def test_reproduce_runs_the_study_and_writes_the_report(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'lab.db'}"
    report = tmp_path / "docs" / "reproduction.md"
    report.parent.mkdir()
    command = ["reproduce", "--sessions", "2", "--iterations", "2", "--duration", "1.5"]
    done = subprocess.run(
        [str(STRIDELAB), *command, "--workers", "2", "--out", str(report)],
        env={**os.environ, "STRIDELAB_DATABASE_URL": url},
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    text = report.read_text()
    headings = ["Fig. 8", "**Table 1**", "(Table 3)", "Against the paper", "beside PG"]
    headings += [f"**Table 2, rule `{rule}`**" for rule in RULES]
    headings += [f"### Rule `{rule}`" for rule in RULES]
    for heading in headings:
        assert heading in text
    for figure in ("fig8.png", *(f"split-{rule}.png" for rule in RULES)):
        assert (tmp_path / "docs" / "reproduction" / figure).read_bytes().startswith(PNG)
        assert f"reproduction/{figure}" in text
    with session_scope(url) as session:
        study = session.scalars(select(Study)).one()
        members = session.scalars(select(Campaign).where(Campaign.study_id == study.id)).all()
        # 2 PG sessions and 2 PGPR sessions per rule (6.1.1), 4 split trees per rule (6.1.2)
        assert len(members) == 14 and {c.status for c in members} == {"finished"}
        assert sorted(c.algorithm for c in members) == ["pg"] * 2 + ["pgpr"] * 12
        rules = [c.spec["relevance"] for c in members if c.algorithm == "pgpr"]
        assert sorted(rules) == sorted(list(RULES) * 6)
        assert all(c.best_x_fitness is not None for c in members)
    rows = [line for line in text.splitlines() if line.startswith("| 2009 |")]
    assert len(rows) == 1 + len(RULES)  # Table 1 and each rule's Table 2 have the session's row
    again = tmp_path / "again.md"  # the report of the finished study, written again
    rewritten = subprocess.run(
        [str(STRIDELAB), *command, "--from-study", str(study.id), "--out", str(again)],
        env={**os.environ, "STRIDELAB_DATABASE_URL": url},
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert rewritten.returncode == 0, rewritten.stderr
    assert again.read_text() == text.replace("reproduction/", "again/")


def test_a_run_that_stopped_early_keeps_its_last_x() -> None:
    """A PGPR run with every parameter frozen stops before N_iter: its X^i stays X^stop."""
    run = RunData(0, "PGPR", None, None, curve={0: (1.0, 0.0), 1: (1.2, 0.0), 2: (1.5, 0.1)})
    assert [run.at(i) for i in range(5)] == [1.0, 1.2, 1.5, 1.5, 1.5]
    assert run.final == 1.5 and run.best == (1.5, 2)
    run.no_estimate = {1: ["X_tot"], 2: ["X_tot", "K_R"]}
    assert run.missing == "2 (3)"
