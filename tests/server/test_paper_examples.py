"""examples/paper-pg.yaml and paper-pgpr.yaml: the paper's section 6.1 set-up, one learning
set-up for both (only the algorithm and the name differ)."""

from __future__ import annotations

from typing import Any

import yaml

from backend.engine import Engine
from backend.schemas.spec import CampaignSpec
from server.support import EXAMPLES

LEARNED = {"Z_st", "Y_ds", "Y_ss", "Z_sw", "X_tot", "X_sw0", "X_ds", "K_R"}
FIXED = {"ss_ratio", "K_S", "Y_ft"}


def load(name: str) -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load((EXAMPLES / name).read_text())
    return data


def test_the_examples_differ_only_in_algorithm_and_name() -> None:
    pg, pgpr = load("paper-pg.yaml"), load("paper-pgpr.yaml")
    assert (pg.pop("algorithm"), pgpr.pop("algorithm")) == ("pg", "pgpr")
    assert pg.pop("name") != pgpr.pop("name")
    assert pg == pgpr


def test_the_examples_are_section_6_1() -> None:
    for name in ("paper-pg.yaml", "paper-pgpr.yaml"):
        spec = CampaignSpec.model_validate(load(name))
        learned = {p.name for p in spec.complete_parameters() if p.learned}
        fixed = {p.name for p in spec.complete_parameters() if not p.learned}
        assert (learned, fixed) == (LEARNED, FIXED)
        assert (spec.Lambda, spec.n_iter, spec.task.kind) == (2, 20, "circle")
        assert spec.PR_start <= spec.n_iter
        # p = Lambda k = 16 policies in the first iteration
        assert len(Engine.create(spec.engine_spec(), spec.seed).ask()) == 16
