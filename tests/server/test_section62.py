"""`stridelab reproduce --section 6.2` on a tiny section 6.1 source: the whole study through the
lab (its server, the hand-off, the emulated operator on two twins), on SQLite and on PostgreSQL
with the same seeds: the same tables; every entry in the audit trail; and a clear failure without
a source."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from backend.core.config import Settings
from backend.db.session import session_scope
from backend.reproduction import run as reproduction
from backend.reproduction import section62
from backend.reproduction.section62_report import render, tables
from backend.schemas.campaigns import RobotIn
from backend.schemas.robots import TwinIn
from backend.schemas.spec import CampaignSpec
from backend.services import robots

TINY_TASK = {"kind": "circle", "duration_s": 2.0, "radius_m": 1.0, "speed_m_per_s": 0.15}
LEARNED = ("X_tot", "Z_sw", "K_R")
STRIDELAB = str(Path(sys.executable).with_name("stridelab"))


def tiny_source(url: str) -> int:
    """A section 6.1-like study: PG and PGPR, 3 parameters learned, 2 iterations of 2 s walks."""
    planned = []
    for group, example in (("6.1.1 PG", "paper-pg.yaml"), ("6.1.1 PGPR", "paper-pgpr.yaml")):
        base = reproduction.example(example)
        parameters = [
            {**p, "learned": p["name"] in LEARNED} for p in base["parameters"] if "name" in p
        ]
        fields = {
            **base,
            "name": f"{group} session 2009",
            "parameters": parameters,
            "n_iter": 2,
            "Lambda": 1,
            "task": TINY_TASK,
            "rewalks": 2,
        }
        fields.pop("N_iter", None)
        planned.append(reproduction.Planned(group, "2009", CampaignSpec.model_validate(fields)))
    return reproduction.run(url, planned, 1, lambda done, total: None).study_id


def study(settings: Settings, source: int | None, out: Path) -> tuple[str, dict[str, object]]:
    done = section62.run(
        settings,
        source=source,
        seed=7,
        iterations=2,
        duration_s=2.0,
        workers=1,
        command="stridelab reproduce --section 6.2 --iterations 2 --duration 2",
    )
    data = done.to_json()
    text = render(data)
    out.write_text(text)
    return text, data


def test_a_tiny_study_on_each_database_gives_the_same_tables(
    sqlite_database_url: str,
    postgresql_database_url: str,
    settings_on: Callable[[str], Settings],
    tmp_path: Path,
) -> None:
    """The same seeds on SQLite, then on PostgreSQL: one study's tables, whatever stores it.
    SQLite: the study finds the latest 6.1 study (ours) and registers the twins; PostgreSQL:
    the source named, the twins registered before (as a second run on one lab finds them)."""
    with session_scope(postgresql_database_url) as session:
        for t in section62.TWINS:
            twin = TwinIn(seed=t.twin_seed, asymmetric=t.asymmetric)
            robots.register(session, RobotIn(name=t.name, twin=twin))
    found = []
    for url, kind in ((sqlite_database_url, "sqlite"), (postgresql_database_url, "postgresql")):
        source = tiny_source(url)
        named = None if kind == "sqlite" else source
        text, data = study(settings_on(url), named, tmp_path / f"{kind}.md")
        assert data["source_study_id"] == source
        found.append((text, data))
    (first, data), (second, _) = found
    assert tables(first) == tables(second)
    assert json.dumps(data["arms"], sort_keys=True) != ""  # the data is JSON

    twins = data["twins"]
    assert isinstance(twins, dict) and set(twins) == {"Nao-34", "Nao-40"}
    for twin in twins.values():
        assert len(twin["gap"]) == 2  # the PG and the PGPR group's best set
    arms = data["arms"]
    assert isinstance(arms, list) and len(arms) == 4  # per twin: the rule's choice and the other
    assert {bool(a["split"]) for a in arms if a["robot"] == "Nao-34"} == {True, False}
    for arm in arms:
        assert [p["iteration"] for p in arm["curve"]] == [0, 1, 2]
        assert all(p["rewalked_f"] is not None for p in arm["curve"])
    audits = data["audits"]
    assert isinstance(audits, list) and len(audits) == 2
    for found in audits:
        assert found["lost"] == 0 and found["extra"] == 0 and found["matched"] == found["sent"]
        assert found["problems"] == []
        assert found["applied_per_trial_ok"] and found["engine_mean_ok"]
    assert "A twin's results are simulated" in first
    for heading in ("transfer gap", "initial set", "per leg", "audit trail", "Operator time"):
        assert heading in first


def test_without_a_finished_61_study_it_says_what_to_do(settings: Settings) -> None:
    with pytest.raises(section62.NoSource, match="run `stridelab reproduce` first"):
        section62.run(
            settings,
            source=None,
            seed=7,
            iterations=1,
            duration_s=2.0,
            workers=1,
            command="test",
        )


def test_the_command_without_a_source_fails_with_the_message(tmp_path: Path) -> None:
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": f"sqlite:///{tmp_path / 'empty.db'}",
        "STRIDELAB_VAR_DIR": str(tmp_path / "var"),
    }
    done = subprocess.run(
        [STRIDELAB, "reproduce", "--section", "6.2", "--out", str(tmp_path / "study.md")],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2, done.stderr
    assert "no finished section 6.1 study" in done.stderr
    assert not (tmp_path / "study.md").exists()
