"""`stridelab reproduce` (shortened: 2 sessions, 2 iterations, 1.5 s walks): the paper's section
6.1 through the lab's database as one study, and a report with the paper's tables and figures."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from sqlalchemy import select

from backend.db.models import Campaign, Study
from backend.db.session import session_scope
from backend.reproduction.report import CampaignData, RunData, bound_findings
from backend.reproduction.run import RULES, example
from backend.reproduction.walks import Session
from backend.schemas.spec import CampaignSpec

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
    headings += ["**What PG learned.**", "## PG scored by robot-safe", "**What robot-safe's PG"]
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
        # 2 PG sessions under each fitness and 2 PGPR sessions per rule (6.1.1), 4 split trees
        # per rule (6.1.2)
        assert len(members) == 16 and {c.status for c in members} == {"finished"}
        assert sorted(c.algorithm for c in members) == ["pg"] * 4 + ["pgpr"] * 12
        fitness = sorted(c.spec["weights"].get("fitness", "paper") for c in members)
        assert fitness == ["paper"] * 14 + ["robot-safe"] * 2
        rules = [c.spec["relevance"] for c in members if c.algorithm == "pgpr"]
        assert sorted(rules) == sorted(list(RULES) * 6)
        assert all(c.best_x_fitness is not None for c in members)
    rows = [line.split(" | ") for line in text.splitlines() if line.startswith("| 2009 |")]
    # Table 1 and each rule's Table 2; per fitness the single-parameter and `real` noise tables;
    # the robot-safe comparison
    assert len(rows) == 1 + len(RULES) + 2 * 2 + 1
    table1, single = rows[0], rows[1]  # Table 1, then PG's single-parameter table
    assert single[4] == table1[-1].rstrip(" |")  # F(X^N) is Table 1's F(X) of the session
    share = single[5].rstrip(" |")
    assert share == "n/a (no rise)" or share.endswith(" %")
    assert "fell in" in text and f"of {2 * 8} walks" in text  # 8 `real` walks per session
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
    assert again.read_text() == text.replace("](reproduction/", "](again/")  # figure links


def test_a_run_that_stopped_early_keeps_its_last_x() -> None:
    """A PGPR run with every parameter frozen stops before N_iter: its X^i stays X^stop."""
    run = RunData(0, "PGPR", None, None, curve={0: (1.0, 0.0), 1: (1.2, 0.0), 2: (1.5, 0.1)})
    assert [run.at(i) for i in range(5)] == [1.0, 1.2, 1.5, 1.5, 1.5]
    assert run.final == 1.5 and run.best == (1.5, 2)
    run.no_estimate = {1: ["X_tot"], 2: ["X_tot", "K_R"]}
    assert run.missing == "2 (3)"


def _session(label: str, values: dict[str, float]) -> CampaignData:
    spec = CampaignSpec.model_validate({**example("paper-pg.yaml"), "seed": int(label)})
    run = RunData(0, "PG", None, None, curve={0: (2.0, 0.0), 20: (3.0, 0.0)})
    run.final_values = values
    return CampaignData(1, label, 320, {0: run}, spec)


def test_the_on_bound_finding_names_each_parameter_its_edge_and_what_sets_it() -> None:
    x0 = {p.name: p.initial for p in _session("2009", {}).spec.engine_spec().parameters}
    sessions = [
        _session("2009", {**x0, "X_tot": 0.08, "X_sw0": -0.09}),
        _session("2010", {**x0, "X_tot": 0.07995, "X_sw0": -0.1}),  # within 0.1 % of the box
        _session("2011", {**x0, "X_tot": 0.0790}),
    ]
    lines = bound_findings(sessions)
    assert lines == [
        "- X_tot ended on its upper bound (0.08; what sets it: NAOqi walk limit, a sourced limit) "
        "in 2 of 3 sessions (2009, 2010).",
        "- X_sw0 ended on its lower bound (-0.1; what sets it: ours, our box, not the robot, "
        "stopped it) in 1 of 3 sessions (2010).",
    ]
    assert bound_findings(sessions[2:])[0].startswith("- No learned parameter ended on a bound")


def test_the_most_moved_parameter_is_measured_in_shares_of_its_box() -> None:
    c = _session("2009", {})
    x0 = {p.name: p.initial for p in c.spec.engine_spec().parameters}
    # X_tot moves 0.01 m of its 0.08 m box (12.5 %); K_R 0.03 rad of its 0.15 rad box (20 %)
    learned = {**x0, "X_tot": x0["X_tot"] + 0.01, "K_R": x0["K_R"] - 0.03}
    session = Session("2009", c.spec, 2009, 20, learned, 2.0, 3.0)
    name, share = session.most_moved()
    assert name == "K_R" and abs(share - 0.2) < 1e-9
