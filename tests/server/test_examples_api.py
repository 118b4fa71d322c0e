"""GET /api/examples: the examples/*.yaml specs, validated, for the create-campaign form."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.db.enums import Role
from backend.main import create_app
from server.support import EXAMPLES, bearer


def test_any_signed_in_user_reads_the_examples_as_full_specs(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    assert api.get("/api/examples").status_code == 401
    examples = api.get("/api/examples", headers=bearer(make_token(Role.viewer))).json()
    files = sorted(path.name for path in EXAMPLES.glob("*.yaml"))
    assert [example["file"] for example in examples] == files
    for example in examples:
        written = yaml.safe_load((EXAMPLES / example["file"]).read_text())
        spec = example["spec"]
        assert example["name"] == spec["name"] == written["name"]
        assert (spec["algorithm"], spec["Lambda"]) == (written["algorithm"], written["Lambda"])
        learned = [p["name"] for p in spec["parameters"] if p["learned"]]
        assert learned == [p["name"] for p in written["parameters"] if p.get("learned", True)]
        assert all(p["lower"] < p["initial"] < p["upper"] for p in spec["parameters"])
    scientist = bearer(make_token(Role.scientist))
    created = api.post("/api/campaigns", json=examples[0]["spec"], headers=scientist)
    assert created.status_code == 201, created.text


def test_an_invalid_example_is_left_out_and_logged(
    settings: Settings,
    make_token: Callable[[Role], str],
    tmp_path: Path,
    caplog: pytest.LogCaptureFixture,
) -> None:
    folder = tmp_path / "examples"
    folder.mkdir()
    (folder / "a-good.yaml").write_text("name: good\nalgorithm: pgpr\nLambda: 3\n")
    (folder / "b-bad.yaml").write_text("name: bad\nalgorithm: pg\neta: -1\n")
    (folder / "c-broken.yaml").write_text("name: [unclosed\n")
    with TestClient(create_app(settings.model_copy(update={"examples_dir": folder}))) as api:
        answer = api.get("/api/examples", headers=bearer(make_token(Role.viewer)))
    assert [(e["file"], e["spec"]["Lambda"]) for e in answer.json()] == [("a-good.yaml", 3)]
    assert "b-bad.yaml" in caplog.text and "eta" in caplog.text
    assert "c-broken.yaml" in caplog.text
