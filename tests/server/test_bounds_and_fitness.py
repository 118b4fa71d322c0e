"""The spec names the fitness that scores its walks, and a learned parameter that ends on an edge
of its box is marked (docs/gait.md, docs/fitness.md)."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from backend.schemas.spec import CampaignSpec
from sim_worker.simulation.gait import DEFAULT_PARAMETERS, PARAMETERS_BY_NAME

BASE = {"name": "bounds", "algorithm": "pg"}


def test_learned_parameters_on_an_edge_of_their_box_are_marked() -> None:
    spec = CampaignSpec.model_validate(BASE)  # the paper's set-up: ss_ratio, K_S, Y_ft fixed
    x_tot, z_st = PARAMETERS_BY_NAME["X_tot"], PARAMETERS_BY_NAME["Z_st"]
    values = dict(DEFAULT_PARAMETERS, X_tot=x_tot.upper, Z_st=z_st.lower + 1e-6, K_S=0.0)
    assert spec.on_bound(values) == {"X_tot": "upper", "Z_st": "lower"}  # K_S is not learned
    inside = dict(values, X_tot=x_tot.upper - 0.01 * x_tot.box_size, Z_st=0.18)
    assert spec.on_bound(inside) == {}
    narrowed = CampaignSpec.model_validate(
        BASE | {"parameters": [{"name": "X_tot", "lower": 0.02, "upper": 0.05}]}
    )
    assert narrowed.on_bound(dict(DEFAULT_PARAMETERS, X_tot=0.05)) == {"X_tot": "upper"}


def test_the_spec_names_its_fitness_and_refuses_an_unknown_one() -> None:
    assert CampaignSpec.model_validate(BASE).weights.fitness == "paper"
    safe = CampaignSpec.model_validate(BASE | {"weights": {"fitness": "robot-safe"}})
    assert safe.weights.fitness == "robot-safe" and safe.weights.lambda_L == 0.1
    with pytest.raises(ValidationError) as refused:
        CampaignSpec.model_validate(BASE | {"weights": {"fitness": "fastest"}})
    assert refused.value.errors()[0]["loc"] == ("weights", "fitness")
