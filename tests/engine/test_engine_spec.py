"""EngineSpec and ParameterSpec: every rule, at its boundary, with the field and message it
names; the JSON form and the lab's defaults."""

from __future__ import annotations

import math

import pytest
from engine_drive import box

from backend.engine import EngineSpec, EngineSpecError, ParameterSpec
from backend.engine import spec as defaults


def spec(**overrides: object) -> EngineSpec:
    fields: dict[str, object] = dict(algorithm="pgpr", parameters=box("ab", 0.3), eta=0.04)
    return EngineSpec(**{**fields, **overrides})  # type: ignore[arg-type]


def refused(make: object, **overrides: object) -> str:
    with pytest.raises(EngineSpecError) as caught:
        make(**overrides)  # type: ignore[operator]
    error = caught.value
    assert str(error) == f"{error.field}: {error.message}"
    return str(error)


INTEGER = "must be an integer >= 1"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (dict(algorithm="sgd"), "algorithm: must be 'pg' or 'pgpr'"),
        (dict(eta_mode="relative"), "eta_mode: must be 'absolute' or 'fraction'"),
        (dict(relevance="sometimes"), "relevance: must be 'fixed' or 'null-quantile'"),
        (dict(parameters=()), "parameters: must hold at least one parameter"),
        (dict(parameters=box("aa", 0.3)), "parameters: names must be unique"),
        (
            dict(parameters=(ParameterSpec("a", 0.0, 1.0, 0.5, 0.1, learned=False),)),
            "parameters: at least one must be learned",
        ),
        (dict(eta=math.inf), "eta: must be a finite number"),
        (dict(eta="fast"), "eta: must be a finite number"),
        (dict(T_r=math.nan), "T_r: must be a finite number"),
        (dict(forgetting=math.nan), "forgetting: must be a finite number"),
        (dict(null_quantile=math.nan), "null_quantile: must be a finite number"),
        (dict(eta=0.0), "eta: must be > 0"),
        (dict(T_r=-1e-12), "T_r: must be >= 0"),
        (dict(forgetting=0.0), "forgetting: must satisfy 0 < forgetting < 1"),
        (dict(forgetting=1.0), "forgetting: must satisfy 0 < forgetting < 1"),
        (dict(null_quantile=0.0), "null_quantile: must satisfy 0 < quantile < 1"),
        (dict(null_quantile=1.0), "null_quantile: must satisfy 0 < quantile < 1"),
        (dict(Lambda=0), f"Lambda: {INTEGER}"),
        (dict(Lambda=True), f"Lambda: {INTEGER}"),
        (dict(n_iter=2.0), f"n_iter: {INTEGER}"),
        (dict(PR_start=0), f"PR_start: {INTEGER}"),
        (dict(null_draws=0), f"null_draws: {INTEGER}"),
        (dict(min_policies=-1), "min_policies: must be an integer >= 0"),
        (dict(min_policies=1.0), "min_policies: must be an integer >= 0"),
        (dict(split="yes"), "split: must be a boolean"),
        (dict(one_freeze_per_iteration=1), "one_freeze_per_iteration: must be a boolean"),
    ],
)
def test_each_spec_rule_names_its_field_and_rule(
    overrides: dict[str, object], message: str
) -> None:
    assert refused(spec, **overrides) == message


@pytest.mark.parametrize(
    "overrides",
    [
        dict(eta=1e-9, T_r=0.0, forgetting=1e-9, null_quantile=1e-9, Lambda=1, n_iter=1),
        dict(forgetting=1 - 1e-9, null_quantile=1 - 1e-9, PR_start=1, null_draws=1),
        dict(min_policies=0, split=True, one_freeze_per_iteration=True, eta_mode="absolute"),
        dict(relevance="fixed", algorithm="pg", parameters=(*box("a", 0.3), *box("b", 0.3))),
    ],
)
def test_the_boundaries_inside_each_rule_are_accepted(overrides: dict[str, object]) -> None:
    assert spec(**overrides).eta > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("", 0.0, 1.0, 0.5, 0.1), "parameters.name: must be a non-empty string"),
        (("p", math.nan, 1.0, 0.5, 0.1), "parameters.p.lower: must be a finite number"),
        (("p", 0.0, math.inf, 0.5, 0.1), "parameters.p.upper: must be a finite number"),
        (("p", 0.0, 1.0, "half", 0.1), "parameters.p.initial: must be a finite number"),
        (("p", 0.0, 1.0, 0.5, -math.inf), "parameters.p.eps: must be a finite number"),
        (("p", 1.0, 1.0, 1.0, 0.1), "parameters.p.upper: must be greater than lower"),
        (("p", 0.0, 1.0, -1e-12, 0.1), "parameters.p.initial: must lie in [lower, upper]"),
        (("p", 0.0, 1.0, 1 + 1e-12, 0.1), "parameters.p.initial: must lie in [lower, upper]"),
        (("p", 0.0, 1.0, 0.5, 0.0), "parameters.p.eps: must satisfy 0 < eps < upper - lower"),
        (("p", 0.0, 1.0, 0.5, 1.0), "parameters.p.eps: must satisfy 0 < eps < upper - lower"),
    ],
)
def test_each_parameter_rule_names_its_field_and_rule(
    args: tuple[str, float, float, float, float], message: str
) -> None:
    assert (
        refused(
            ParameterSpec,
            **dict(zip(("name", "lower", "upper", "initial", "eps"), args, strict=True)),
        )
        == message
    )


def test_a_parameter_at_its_bounds_is_accepted() -> None:
    for initial in (-2.0, 3.0):
        p = ParameterSpec("p", -2.0, 3.0, initial, 4.999)
        assert (p.range, p.learned) == (5.0, True)


@pytest.mark.parametrize(
    ("fraction", "message"),
    [
        (0.0, "parameters.X.eps_fraction: must lie in ]0, 1["),
        (1.0, "parameters.X.eps_fraction: must lie in ]0, 1["),
        (math.nan, "parameters.X.eps_fraction: must be a finite number"),
    ],
)
def test_eps_fraction_rules(fraction: float, message: str) -> None:
    assert (
        refused(
            ParameterSpec.with_eps_fraction,
            name="X",
            lower=0.0,
            upper=2.0,
            initial=1.0,
            eps_fraction=fraction,
        )
        == message
    )


def test_eps_fraction_is_a_share_of_the_box() -> None:
    p = ParameterSpec.with_eps_fraction("X", -1.0, 3.0, 0.5, 0.25, learned=False)
    assert (p.name, p.lower, p.upper, p.initial, p.eps, p.learned) == (
        "X",
        -1.0,
        3.0,
        0.5,
        1.0,
        False,
    )
    assert ParameterSpec.with_eps_fraction("Y", -1.0, 3.0, 0.5, 1e-9).learned


def test_the_lab_defaults_are_the_engines() -> None:
    s = EngineSpec("pgpr", box("a", 0.3), eta=0.05)
    assert (s.Lambda, s.n_iter, s.T_r, s.PR_start, s.forgetting) == (2, 20, 0.135, 10, 0.8)
    assert (s.relevance, s.null_quantile, s.null_draws) == ("null-quantile", 0.5, 200)
    assert (s.split, s.eta_mode, s.one_freeze_per_iteration, s.min_policies) == (
        False,
        "fraction",
        False,
        0,
    )
    lab = (defaults.DEFAULT_LAMBDA, defaults.DEFAULT_N_ITER, defaults.DEFAULT_PR_START)
    assert lab == (2, 20, 10) and (defaults.DEFAULT_T_R, defaults.DEFAULT_FORGETTING) == (
        0.135,
        0.8,
    )
    rule = (defaults.DEFAULT_RELEVANCE, defaults.DEFAULT_NULL_QUANTILE, defaults.DEFAULT_NULL_DRAWS)
    assert rule == ("null-quantile", 0.5, 200)


def test_json_round_trip_and_a_spec_stored_before_the_rules() -> None:
    s = spec(relevance="null-quantile", null_draws=7, min_policies=3)
    assert EngineSpec.from_json(s.to_json()) == s
    assert s.to_json()["parameters"][0] == {
        "name": "a",
        "lower": 0.0,
        "upper": 1.0,
        "initial": 0.3,
        "eps": 0.05,
        "learned": True,
    }
    old = {k: v for k, v in s.to_json().items() if k != "relevance"}
    assert EngineSpec.from_json(old).relevance == "fixed"
    mixed = (ParameterSpec("f", 0.0, 1.0, 0.5, 0.1, learned=False), *box("ba", 0.3))
    assert [p.name for p in spec(parameters=mixed).learned] == ["b", "a"]
