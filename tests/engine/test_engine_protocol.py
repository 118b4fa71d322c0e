"""Ask and tell, validation, box limits, JSON state and the split tree of section 6.1.2."""

from __future__ import annotations

import json
import math
import random

import pytest
from engine_drive import box, drive, run
from hypothesis import given, settings
from hypothesis import strategies as st

from backend.engine import (
    Engine,
    EngineError,
    EngineSpec,
    EngineSpecError,
    IterationReport,
    ParameterSpec,
    optimizer_class,
    restore,
)
from backend.engine.gradient import component
from backend.engine.registry import OPTIMIZERS


def graded(v: dict[str, float]) -> float:
    """Steep along a, gentle along b, peaked near the start along c, flat along d."""
    return v["a"] + 0.3 * v["b"] - 4 * (v["c"] - 0.45) ** 2


def spec(**overrides: object) -> EngineSpec:
    fields: dict[str, object] = dict(
        algorithm="pgpr",
        parameters=box("abcd", 0.3),
        eta=0.04,
        relevance="fixed",
        T_r=0.03,
        PR_start=5,
        n_iter=12,
    )
    return EngineSpec(**{**fields, **overrides})  # type: ignore[arg-type]


# -- Fig. 5 lines 8-13 -----------------------------------------------------------------------


def test_gradient_component_follows_lines_9_to_12() -> None:
    assert component([-1, 0, 1], [1.0, 2.0, 3.0]).gradient == 2.0  # line 12
    assert component([-1, 0, 1, 1], [1.0, 5.0, 3.0, 2.0]).gradient == 0.0  # line 9: F0 beats both
    assert component([-1, 1, 1], [1.0, 3.0, 2.0]).gradient == 1.5  # no G_0: line 12
    empty = component([0, 1, 1], [1.0, 3.0, 2.0])  # no G_-eps: no estimate
    assert (empty.f_minus, empty.f_zero, empty.f_plus) == (None, 1.0, 2.5)
    assert (empty.gradient, empty.estimated) == (0.0, False)


# -- validation ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        (dict(eta=0.0), "eta"),
        (dict(Lambda=0), "Lambda"),
        (dict(forgetting=1.0), "forgetting"),
        (dict(PR_start=0), "PR_start"),
        (dict(n_iter=2.5), "n_iter"),
        (dict(T_r=math.nan), "T_r"),
        (dict(algorithm="sgd"), "algorithm"),
        (dict(parameters=()), "parameters"),
        (dict(parameters=box("aa", 0.3)), "parameters"),
    ],
)
def test_spec_errors_name_the_field(overrides: dict[str, object], field: str) -> None:
    with pytest.raises(EngineSpecError) as caught:
        spec(**overrides)
    assert caught.value.field == field


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((1.0, 0.0, 0.5, 0.1), "parameters.p.upper"),
        ((0.0, 1.0, 1.5, 0.1), "parameters.p.initial"),
        ((0.0, 1.0, 0.5, 0.0), "parameters.p.eps"),
        ((0.0, 1.0, 0.5, 1.0), "parameters.p.eps"),
    ],
)
def test_parameter_errors_name_the_field(
    args: tuple[float, float, float, float], field: str
) -> None:
    with pytest.raises(EngineSpecError) as caught:
        ParameterSpec("p", *args)
    assert caught.value.field == field


def test_eps_as_a_fraction_of_the_range() -> None:
    assert ParameterSpec.with_eps_fraction("X_tot", 0.02, 0.1, 0.05, 0.05).eps == pytest.approx(
        0.004
    )


# -- ask and tell ----------------------------------------------------------------------------


def test_ask_is_pure_and_a_policy_never_told_blocks_the_iteration() -> None:
    engine = Engine.create(spec(), seed=5)
    first = engine.ask()
    assert engine.ask() == first and len(first) == 2 * 4
    for p in first[1:]:
        engine.tell(p.run_id, p.iteration, p.index, graded(p.values))
    assert engine.step() == []  # policy 0's trial failed: no gradient from a missing fitness
    assert engine.ask() == first[:1]
    engine.tell(0, 1, 0, graded(first[0].values))
    assert [r.iteration for r in engine.step()] == [1]
    assert all(p.iteration == 2 for p in engine.ask())


def test_seed_errors() -> None:
    for seed in (-1, 1.5, True):
        with pytest.raises(EngineError, match=r"^seed must be an integer >= 0$"):
            Engine.create(spec(), seed)  # type: ignore[arg-type]
    assert Engine.create(spec(), 0).seed == 0


def test_tell_errors() -> None:
    engine = Engine.create(spec(), seed=5)
    p = engine.ask()[0]
    for odd in (True, "1.0"):
        with pytest.raises(EngineError, match=rf"^fitness must be a finite number, got {odd!r}$"):
            engine.tell(p.run_id, p.iteration, p.index, odd)  # type: ignore[arg-type]
    for bad in [(9, 1, 0, 1.0), (0, 0, 0, 1.0), (0, 2, 0, 1.0), (0, 1, 8, 1.0), (0, 1, -1, 1.0)]:
        with pytest.raises(EngineError, match="unknown"):
            engine.tell(*bad)
    for value in (math.nan, math.inf, -math.inf):
        with pytest.raises(EngineError, match="finite"):
            engine.tell(p.run_id, p.iteration, p.index, value)
    engine.tell(p.run_id, p.iteration, p.index, 1.0)
    engine.tell(p.run_id, p.iteration, p.index, 1.0)  # at-least-once delivery: a no-op
    with pytest.raises(EngineError, match="already told"):
        engine.tell(p.run_id, p.iteration, p.index, 2.0)
    for q in engine.ask():
        engine.tell(q.run_id, q.iteration, q.index, 0.5)
    engine.step()
    # a closed iteration takes no tell, not even its own value again: its fitnesses are the
    # trials', which the server counts once (docs/engine.md, State)
    for value in (1.0, 3.0):
        with pytest.raises(
            EngineError, match=r"^policy \(0, 1, 0\): iteration 1 of run 0 is closed$"
        ):
            engine.tell(p.run_id, p.iteration, p.index, value)
    with pytest.raises(EngineError, match=r"^policy \(0, 1, 8\): iteration 1 of run 0 is closed$"):
        engine.tell(0, 1, 8, 1.0)
    with pytest.raises(EngineError, match=r"^unknown policy: run 0, iteration 1, index -1$"):
        engine.tell(0, 1, -1, 1.0)
    assert "closed" not in engine.state()["runs"][0], "the state does not grow per iteration"


def test_policies_and_steps_stay_inside_the_box() -> None:
    def climb_to_upper_corner(v: dict[str, float]) -> float:
        return sum(v.values())

    engine = Engine.create(spec(parameters=box("abcd", 0.97), eta=0.1), seed=2)
    while not engine.finished:
        for p in engine.ask():
            assert all(0.0 <= x <= 1.0 for x in p.values.values())
            engine.tell(p.run_id, p.iteration, p.index, climb_to_upper_corner(p.values))
        for r in engine.step():
            assert all(0.0 <= x <= 1.0 for x in r.x_after.values())
    assert engine.runs[0].iteration >= 1


def test_fixed_parameters_keep_their_value_and_are_never_perturbed() -> None:
    fixed = ParameterSpec("ss_ratio", 0.3, 0.9, 0.6, 0.05, learned=False)
    engine = Engine.create(spec(parameters=(*box("abcd", 0.3), fixed)), seed=1)
    reports = drive(engine, graded)
    assert all(r.x_after["ss_ratio"] == 0.6 and "ss_ratio" not in r.gradient for r in reports)
    assert engine.ask() == []


def test_pgpr_finishes_when_every_parameter_is_frozen() -> None:
    engine, reports = run(spec(T_r=10.0, PR_start=2, n_iter=20), 0, graded)
    assert reports[-1].iteration == 2 and engine.finished
    assert set(engine.runs[0].frozen) == set("abcd")


# -- JSON state ------------------------------------------------------------------------------


def test_state_and_reports_are_plain_json() -> None:
    engine = Engine.create(spec(split=True), seed=9)
    reports = drive(engine, graded)
    state = engine.state()
    assert json.loads(json.dumps(state, allow_nan=False)) == state
    for r in reports:
        assert IterationReport.from_json(json.loads(json.dumps(r.to_json(), allow_nan=False))) == r


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32),
    split=st.booleans(),
    algorithm=st.sampled_from(["pg", "pgpr"]),
    relevance=st.sampled_from(["fixed", "null-quantile"]),
    tells_before_snapshot=st.integers(0, 200),
    order=st.randoms(use_true_random=False),
)
def test_a_json_round_trip_at_any_point_resumes_identically(
    seed: int,
    split: bool,
    algorithm: str,
    relevance: str,
    tells_before_snapshot: int,
    order: random.Random,
) -> None:
    rule = dict(relevance=relevance, null_draws=20, PR_start=3)
    engine = Engine.create(spec(algorithm=algorithm, split=split, n_iter=8, **rule), seed)
    tells = 0
    while not engine.finished and tells < tells_before_snapshot:  # stop anywhere, mid-iteration too
        p = order.choice(engine.ask())  # fitnesses arrive in any order
        engine.tell(p.run_id, p.iteration, p.index, graded(p.values))
        tells += 1
        engine.step()
    restored = Engine.restore(json.loads(json.dumps(engine.state())))
    assert restored.ask() == engine.ask() and restored.runs == engine.runs
    assert [r.to_json() for r in drive(restored, graded)] == [
        r.to_json() for r in drive(engine, graded)
    ]
    assert restored.state() == engine.state()


def test_the_registry_restores_a_state_by_the_optimizer_it_names() -> None:
    engine = Engine.create(spec(), seed=3)
    state = engine.state()
    assert state["optimizer"] == Engine.name and optimizer_class(Engine.name) is Engine
    unnamed = {k: v for k, v in state.items() if k != "optimizer"}  # stored before the key
    assert restore(unnamed).ask() == restore(state).ask() == engine.ask()
    with pytest.raises(EngineError, match=r"^unknown optimizer 'simplex'; known: pg-pgpr$"):
        restore({**state, "optimizer": "simplex"})
    with pytest.raises(EngineError, match=r"^not a pg-pgpr state: 'simplex'$"):
        Engine.restore({**state, "optimizer": "simplex"})
    with pytest.raises(EngineError, match=r"^unsupported engine state version 2$"):
        Engine.restore({**state, "version": 2})


def test_an_unknown_optimizer_lists_every_known_one(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(OPTIMIZERS, "annealing", Engine)
    with pytest.raises(EngineError, match=r"^unknown optimizer 'x'; known: annealing, pg-pgpr$"):
        optimizer_class("x")


def test_a_state_stored_before_the_relevance_rules_resumes_as_stored() -> None:
    """Its spec has no "relevance" (so `fixed`); state() gives back the stored spec as it was."""
    engine = Engine.create(spec(relevance="fixed"), seed=3)
    drive_steps = engine.ask()
    for p in drive_steps:
        engine.tell(p.run_id, p.iteration, p.index, graded(p.values))
    engine.step()
    old = engine.state()
    old["spec"] = {k: v for k, v in old["spec"].items() if k != "relevance"}
    resumed = Engine.restore(json.loads(json.dumps(old)))
    assert resumed.spec.relevance == "fixed" and resumed.state() == old
    assert resumed.ask() == engine.ask()


# -- the split tree (section 6.1.2) ----------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_split_tree_names_and_nesting(seed: int) -> None:
    engine, _ = run(spec(split=True, n_iter=20), seed, graded)
    assert engine.runs[0].name == "PG" and len(engine.runs) >= 2
    for parent, child in zip(engine.runs, engine.runs[1:], strict=False):
        assert child.parent_id == parent.run_id  # a chain: each run splits once
        assert (
            set(parent.frozen) < set(child.frozen) and len(child.frozen) == len(parent.frozen) + 1
        )
        assert child.forked_at_iteration is not None
        assert all(v == child.frozen[j] for j, v in parent.frozen.items())
        assert child.name == f"PGPR-{len(child.frozen)}"
    assert all(r.finished and r.iteration == 20 for r in engine.runs)
    assert all(r["may_split"] is False for r in engine.state()["runs"][:-1])  # each split once


def test_no_split_at_the_last_iteration() -> None:
    """The first failing test comes at i = N_iter: no child (it would have nothing to run)."""
    engine, reports = run(spec(split=True, T_r=1e6, PR_start=3, n_iter=3), 0, graded)
    assert [r.split_into for r in reports] == [None] * 3
    assert [(r.name, r.iteration, r.finished) for r in engine.runs] == [("PG", 3, True)]
    assert engine.state()["runs"][0]["may_split"] is True


def test_a_split_child_does_not_alter_its_parent() -> None:
    split_engine, split_reports = run(spec(split=True, n_iter=20), 4, graded)
    _, pg_reports = run(spec(algorithm="pg", n_iter=20), 4, graded)
    assert len(split_engine.runs) >= 2
    parent = [r for r in split_reports if r.run_id == 0]
    assert [(r.x_after, r.best_fitness, r.relevance) for r in parent] == [
        (r.x_after, r.best_fitness, r.relevance) for r in pg_reports
    ]
    child = split_engine.runs[1]
    fork = child.forked_at_iteration
    assert fork is not None
    child_first = next(r for r in split_reports if r.run_id == child.run_id)
    assert child_first.x_before == parent[fork - 1].x_after
    assert child_first.experiments == parent[fork - 1].experiments + child_first.n_policies
