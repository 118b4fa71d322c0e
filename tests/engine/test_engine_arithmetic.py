"""Fig. 5's arithmetic pinned in closed form: the gradient per group, the relevance with its
forgetting factor, the step under each eta_mode, the frozen value, the strict inequalities of
lines 9 and 15, the relevance rules and the guards."""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import replace

import numpy as np
import pytest
from engine_drive import Fitness, drive, run

from backend.engine import Engine, EngineSpec, IterationReport, ParameterSpec
from backend.engine.engine import NULL_STREAM
from backend.engine.gradient import component
from backend.engine.relevance import null_gradients, null_threshold

# boxes that are not [0, 1]: the step's scale and the clipping show
WIDE = (
    ParameterSpec("a", -2.0, 3.0, 0.5, 0.25),
    ParameterSpec("b", 10.0, 10.5, 10.2, 0.02),
    ParameterSpec("c", -1.0, -0.2, -0.6, 0.04),
)


DRAWS = 40  # null draws in the longer null-quantile runs (the default, 200, is slower)


def tilted(v: dict[str, float]) -> float:
    """Different slopes per parameter, a curvature along c, nothing symmetric."""
    return 0.3 * v["a"] - 2.0 * v["b"] - 5.0 * (v["c"] + 0.5) ** 2


def wide(**overrides: object) -> EngineSpec:
    fields: dict[str, object] = dict(
        algorithm="pg", parameters=WIDE, eta=0.05, relevance="fixed", T_r=0.01, PR_start=10
    )
    return EngineSpec(**{**fields, **overrides})  # type: ignore[arg-type]


def one_iteration(engine: Engine, fitness: Fitness) -> tuple[list[float], IterationReport]:
    """Tell the current iteration's policies; return their fitnesses (by index) and the report."""
    asked = sorted(engine.ask(), key=lambda p: p.index)
    told = [fitness(p.values) for p in asked]
    for p, f in zip(asked, told, strict=True):
        engine.tell(p.run_id, p.iteration, p.index, f)
    (report,) = engine.step()
    return told, report


def mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


# -- lines 8-13: the gradient per group ------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_each_component_is_the_difference_of_the_side_groups_means(seed: int) -> None:
    engine = Engine.create(wide(Lambda=3), seed)
    policies = sorted(engine.ask(), key=lambda p: p.index)
    told, report = one_iteration(engine, tilted)
    for j in "abc":
        groups = {
            s: [f for p, f in zip(policies, told, strict=True) if p.perturbation[j] == s]
            for s in (-1, 0, 1)
        }
        f_minus, f_zero, f_plus = (mean(groups[s]) for s in (-1, 0, 1))
        assert (report.f_minus[j], report.f_zero[j], report.f_plus[j]) == (f_minus, f_zero, f_plus)
        assert report.estimated[j] == (f_minus is not None and f_plus is not None)
        if f_minus is None or f_plus is None:
            expected = 0.0  # no estimate
        else:
            beaten = f_zero is not None and f_zero > f_minus and f_zero > f_plus
            expected = 0.0 if beaten else f_plus - f_minus
        assert report.gradient[j] == expected


def test_line_9_is_strict_on_both_sides() -> None:
    assert component([-1, 0, 1], [2.0, 2.0, 1.0]).gradient == -1.0  # F_0 = F_-: line 12
    assert component([-1, 0, 1], [1.0, 2.0, 2.0]).gradient == 1.0  # F_0 = F_+: line 12
    assert component([-1, 0, 1], [1.0, 2.5, 2.0]).gradient == 0.0  # F_0 above both: line 10
    assert component([-1, 0, 1], [3.0, 2.5, 2.0]).gradient == -1.0  # F_0 above one only
    assert component([-1, 0, 1], [2.0, 2.5, 3.0]).gradient == 1.0
    with pytest.raises(ValueError):
        component([-1, 1], [1.0])  # a sign without its fitness
    no_minus = component([0, 1], [1.0, 2.0])
    no_plus = component([-1, 0], [1.0, 2.0])
    assert (no_minus.gradient, no_minus.estimated) == (no_plus.gradient, no_plus.estimated)
    assert (no_minus.gradient, no_minus.estimated) == (0.0, False)


# -- line 14: relevance with its forgetting factor -------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_relevance_is_the_forgetting_weighted_mean_over_estimated_iterations(seed: int) -> None:
    """Lambda = 1 on three parameters (p = 3): some iterations have no estimate along j."""
    forgetting = 0.55
    _, reports = run(wide(Lambda=1, forgetting=forgetting, n_iter=8), seed, tilted)
    skipped = 0
    for j in "abc":
        history: list[float] = []  # grad_j of the iterations that estimated it
        for report in reports:
            if report.estimated[j]:
                history.append(report.gradient[j])
            skipped += not report.estimated[j]
            if not history:
                assert report.relevance[j] is None and report.threshold[j] is None
                continue
            n = len(history)
            weights = [forgetting ** (n - 1 - t) for t in range(n)]
            expected = abs(sum(w * g for w, g in zip(weights, history, strict=True))) / sum(weights)
            assert report.relevance[j] == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert skipped > 0  # the case is exercised


# -- lines 19-20: the step under each eta_mode, on boxes that are not [0, 1] -----------------


@pytest.mark.parametrize("eta_mode", ["fraction", "absolute"])
@pytest.mark.parametrize("seed", range(4))
def test_the_step_is_eta_times_the_normalised_gradient(eta_mode: str, seed: int) -> None:
    eta = 0.05 if eta_mode == "fraction" else 0.01
    engine = Engine.create(wide(eta=eta, eta_mode=eta_mode, Lambda=4), seed)
    _, report = one_iteration(engine, tilted)
    norm = math.sqrt(sum(g * g for g in report.gradient.values()))
    assert norm > 0
    for p in WIDE:
        scale = p.range if eta_mode == "fraction" else 1.0
        expected = report.x_before[p.name] + eta * scale * report.gradient[p.name] / norm
        assert p.lower < expected < p.upper  # no clipping here
        assert report.x_after[p.name] == pytest.approx(expected, rel=1e-12)


def test_a_step_out_of_the_box_is_clipped_to_its_bound() -> None:
    start = (ParameterSpec("a", -2.0, 3.0, 2.9, 0.25), *WIDE[1:])
    engine = Engine.create(wide(parameters=start, eta=0.5), 0)
    _, report = one_iteration(engine, lambda v: v["a"])
    assert report.gradient["a"] > 0 and report.x_after["a"] == 3.0


def test_a_zero_gradient_leaves_x_where_it_was() -> None:
    engine = Engine.create(wide(), 1)
    _, report = one_iteration(engine, lambda v: 1.0)
    assert report.x_after == report.x_before


# -- line 15: strict inequalities, PR_start, the frozen value ----------------------------------


def _first(seed: int, **overrides: object) -> IterationReport:
    engine = Engine.create(wide(algorithm="pgpr", **overrides), seed)
    return one_iteration(engine, tilted)[1]


@pytest.mark.parametrize("seed", range(3))
def test_line_15_freezes_a_relevance_equal_to_T_r(seed: int) -> None:
    probe = _first(seed, PR_start=1, T_r=0.0)
    j = next(j for j in "abc" if (probe.relevance[j] or 0.0) > 0)
    r = probe.relevance[j]
    assert r is not None
    at = _first(seed, PR_start=1, T_r=r)
    assert j not in at.relevant and j in at.frozen_now  # R > T_r fails at equality
    below = _first(seed, PR_start=1, T_r=math.nextafter(r, 0.0))
    assert j in below.relevant and j not in below.frozen_now


def test_every_parameter_is_kept_while_i_is_below_PR_start() -> None:
    engine = Engine.create(wide(algorithm="pgpr", PR_start=3, T_r=1e6, n_iter=6), 2)
    reports = drive(engine, tilted)
    assert [r.iteration for r in reports] == [1, 2, 3]
    assert [r.frozen_now for r in reports[:2]] == [[], []]
    assert sorted(reports[2].frozen_now) == ["a", "b", "c"]


@pytest.mark.parametrize("seed", range(3))
def test_a_frozen_parameter_keeps_its_value_after_the_step(seed: int) -> None:
    engine = Engine.create(wide(algorithm="pgpr", PR_start=1, T_r=1e6, Lambda=4), seed)
    _, report = one_iteration(engine, tilted)
    frozen = engine.runs[0].frozen
    assert set(frozen) == {"a", "b", "c"} and engine.finished
    assert frozen == report.x_after
    assert any(report.x_after[j] != report.x_before[j] for j in frozen)


def test_a_frozen_parameter_is_no_longer_perturbed() -> None:
    spec = wide(algorithm="pgpr", PR_start=1, T_r=1e6, Lambda=4, one_freeze_per_iteration=True)
    engine = Engine.create(spec, 0)
    _, first = one_iteration(engine, tilted)
    (j,) = first.frozen_now
    later = engine.ask()
    assert len(later) == 4 * 2
    assert all(p.perturbation[j] == 0 and p.values[j] == first.x_after[j] for p in later)
    assert all(set(p.perturbation) == {"a", "b", "c"} for p in later)


# -- the null-quantile rule ------------------------------------------------------------------


def test_null_threshold_is_the_quantile_of_the_null_relevances() -> None:
    assert null_threshold([3.0, -1.0, 2.0, -4.0], 2.0, 0.5) == 1.25  # median of 1.5 .5 1 2
    assert null_threshold([3.0, -1.0, 2.0, -4.0], 2.0, 0.75) == pytest.approx(1.625)
    assert null_threshold([3.0, -1.0, 2.0, -4.0], 4.0, 0.5) == 0.625


def test_null_gradients_permute_the_signs_among_the_policies() -> None:
    rng = np.random.default_rng(0)
    draws = null_gradients([-1, 1, 0], [0.0, 1.0, 5.0], 300, rng)
    # the six orders of (-1, 1, 0) over fitnesses (0, 1, 5): 0 twice (F_0 = 5 beats both
    # sides), then +-5 and +-4
    assert set(draws) == {0.0, 5.0, -5.0, 4.0, -4.0}


@pytest.mark.parametrize("seed", range(3))
def test_the_null_threshold_follows_the_runs_own_permutations(seed: int) -> None:
    """Replay the null of two iterations from its documented stream: T^2(j) in closed form."""
    spec = wide(relevance="null-quantile", null_draws=50, null_quantile=0.3, forgetting=0.6)
    engine = Engine.create(spec, seed)
    sums = {j: [0.0] * 50 for j in "abc"}
    weight = {j: 0.0 for j in "abc"}
    for i in (1, 2):
        policies = sorted(engine.ask(), key=lambda p: p.index)
        told, report = one_iteration(engine, tilted)
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0, i, NULL_STREAM]))
        for j in "abc":
            if not report.estimated[j]:
                continue
            column = [p.perturbation[j] for p in policies]
            shuffled = rng.permuted(np.tile(column, (50, 1)), axis=1).tolist()
            null = [component(row, told).gradient for row in shuffled]
            sums[j] = [0.6 * s + g for s, g in zip(sums[j], null, strict=True)]
            weight[j] = 0.6 * weight[j] + 1.0
        for j in "abc":
            if weight[j] == 0:
                assert report.threshold[j] is None
                continue
            expected = float(np.quantile([abs(s) / weight[j] for s in sums[j]], 0.3))
            assert report.threshold[j] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("scale", [1 / 64, 32.0])
@pytest.mark.parametrize("split", [False, True])
def test_null_quantile_decides_the_same_at_any_fitness_scale(scale: float, split: bool) -> None:
    """F times a power of two (exact in floating point): every decision is the same; the fixed
    rule's are not."""
    params = tuple(ParameterSpec(n, 0.0, 1.0, 0.3, 0.05) for n in "xyabcd")

    def f(v: dict[str, float]) -> float:
        return v["x"] + 0.2 * v["y"] - (v["a"] - 0.4) ** 2

    spec = EngineSpec(
        "pgpr", params, eta=0.03, PR_start=4, n_iter=14, split=split, null_draws=DRAWS
    )
    assert spec.relevance == "null-quantile"

    def decisions(rule: EngineSpec, c: float) -> list[tuple[int, list[str], list[str], int | None]]:
        _, reports = run(rule, 7, lambda v: c * f(v))
        return [(r.run_id, r.relevant, r.frozen_now, r.split_into) for r in reports]

    at_one = decisions(spec, 1.0)
    assert at_one == decisions(spec, scale)
    assert any(frozen or child is not None for _, _, frozen, child in at_one)
    fixed = replace(spec, relevance="fixed", T_r=0.01)
    assert decisions(fixed, 1.0) != decisions(fixed, scale)


def flat_but_two(v: dict[str, float]) -> float:
    return v["x"] + 0.5 * v["y"]


def test_pgpr_freezes_the_flat_parameters_once_i_reaches_PR_start() -> None:
    """The default rule, PR_start 5 < N_iter 20, 12 sessions: none freezes before i = 5; the
    steepest parameter x never freezes; nearly every flat one does, the gentle y seldom."""
    params = tuple(ParameterSpec(n, 0.0, 1.0, 0.2, 0.05) for n in "xyabcd")
    spec = EngineSpec("pgpr", params, eta=0.02, PR_start=5, n_iter=20, null_draws=DRAWS)
    frozen: list[str] = []
    for seed in range(12):
        engine, reports = run(spec, seed, flat_but_two)
        assert min(r.iteration for r in reports if r.frozen_now) >= 5
        assert reports[-1].iteration == 20 and reports[-1].experiments < 2 * 6 * 20
        frozen += engine.runs[0].frozen
    assert "x" not in frozen
    assert sum(j in "abcd" for j in frozen) >= 44 and frozen.count("y") <= 2


# -- split mode (6.1.2) and the guards ---------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_a_split_fixes_the_least_relevant_failing_parameter(seed: int) -> None:
    params = tuple(ParameterSpec(n, 0.0, 1.0, 0.2, 0.05) for n in "xyabcd")
    spec = EngineSpec("pg", params, eta=0.02, PR_start=5, n_iter=20, split=True, null_draws=DRAWS)
    engine, reports = run(spec, seed, flat_but_two)
    runs = engine.runs
    assert [r.name for r in runs] == ["PG", *(f"PGPR-{n}" for n in range(1, len(runs)))]
    assert len(runs) >= 3
    for parent, child in itertools.pairwise(runs):
        (new,) = set(child.frozen) - set(parent.frozen)  # one parameter per split
        fork = next(
            r for r in reports if r.run_id == parent.run_id and r.split_into == child.run_id
        )
        assert fork.iteration == child.forked_at_iteration
        failing = {
            j: r for j, r in fork.relevance.items() if j not in fork.relevant and r is not None
        }
        assert failing[new] == min(failing.values())
        assert child.frozen[new] == fork.x_after[new]
        earlier = [r for r in reports if r.run_id == parent.run_id and r.iteration < fork.iteration]
        assert all(
            set(r.relevant) == set(r.relevance) for r in earlier
        )  # the first test that fired


@pytest.mark.parametrize("seed", range(4))
def test_one_freeze_per_iteration_freezes_the_least_relevant_only(seed: int) -> None:
    params = tuple(ParameterSpec(n, 0.0, 1.0, 0.2, 0.05) for n in "xyabcd")
    spec = EngineSpec(
        "pgpr",
        params,
        eta=0.02,
        relevance="fixed",
        T_r=1e6,
        PR_start=3,
        one_freeze_per_iteration=True,
    )
    _, reports = run(spec, seed, flat_but_two)
    froze = [r for r in reports if r.frozen_now]
    assert [r.iteration for r in froze] == list(range(3, 9))  # one per iteration, all six
    for r in froze:
        (j,) = r.frozen_now
        assert r.relevance[j] == min(v for v in r.relevance.values() if v is not None)


@pytest.mark.parametrize("floor", [0, 5, 9])
def test_min_policies_is_a_floor_on_p(floor: int) -> None:
    spec = wide(algorithm="pgpr", Lambda=1, min_policies=floor, PR_start=2, T_r=1e6)
    engine = Engine.create(spec, 3)
    assert len(engine.ask()) == max(3, floor)
    _, first = one_iteration(engine, tilted)
    assert first.n_policies == max(3, floor)


# -- learning: PG improves the learned set ---------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_pg_improves_the_learned_set_on_a_noisy_surrogate(seed: int) -> None:
    """A concave surrogate with walk-to-walk noise (sd 0.02): F of X^20, noise-free, gains at
    least half the way from F(X^0) to the optimum 0."""
    optimum = {"a": 1.4, "b": 10.35, "c": -0.45}
    noise = random.Random(seed)

    def clean(v: dict[str, float]) -> float:
        return -sum(((v[p.name] - optimum[p.name]) / p.range) ** 2 for p in WIDE)

    spec = wide(n_iter=20, Lambda=2, eta=0.04)
    _, reports = run(spec, seed, lambda v: clean(v) + noise.gauss(0.0, 0.02))
    start = clean({p.name: p.initial for p in WIDE})
    assert start < -0.05
    assert clean(reports[-1].x_after) > start / 2


# -- the report's means and the best policy of the lineage -------------------------------------


def test_the_report_holds_the_mean_and_the_best_policy_so_far() -> None:
    engine = Engine.create(wide(Lambda=2), 4)
    seen: list[tuple[float, dict[str, float]]] = []
    for _ in range(3):
        policies = sorted(engine.ask(), key=lambda p: p.index)
        told, report = one_iteration(engine, tilted)
        assert report.mean_fitness == pytest.approx(sum(told) / len(told), rel=1e-12)
        seen += [(f, p.values) for f, p in zip(told, policies, strict=True)]
        top = max(f for f, _ in seen)
        assert report.best_fitness == top
        assert report.best_values == next(v for f, v in seen if f == top)  # the first of a tie


def test_a_tie_keeps_the_first_best_policy() -> None:
    engine = Engine.create(wide(Lambda=2), 4)
    first = sorted(engine.ask(), key=lambda p: p.index)[0]
    one_iteration(engine, lambda v: 1.0)
    _, second = one_iteration(engine, lambda v: 1.0)
    assert second.best_fitness == 1.0 and second.best_values == first.values


def test_a_split_child_starts_with_its_parents_best_policy() -> None:
    params = tuple(ParameterSpec(n, 0.0, 1.0, 0.2, 0.05) for n in "xyabcd")
    spec = EngineSpec("pg", params, eta=0.02, relevance="fixed", T_r=1e6, PR_start=2, split=True)
    engine = Engine.create(spec, 0)
    one_iteration(engine, flat_but_two)
    _, fork = one_iteration(engine, flat_but_two)
    assert fork.split_into == 1
    child = next(r for r in engine.runs if r.run_id == 1)
    assert child.frozen and engine.state()["runs"][1]["best_values"] == fork.best_values
    reports = drive(engine, lambda v: 0.0)  # nothing beats the fork's best: it stays
    assert all(r.best_values == fork.best_values for r in reports if r.run_id == 1)


@pytest.mark.parametrize(
    ("algorithm", "split", "name"),
    [("pg", False, "PG"), ("pgpr", False, "PGPR"), ("pg", True, "PG"), ("pgpr", True, "PG")],
)
def test_the_root_run_is_named_after_what_it_runs(algorithm: str, split: bool, name: str) -> None:
    engine = Engine.create(wide(algorithm=algorithm, split=split), 0)
    assert [(r.name, r.parent_id, r.frozen) for r in engine.runs] == [(name, None, {})]


def test_the_signs_come_from_the_documented_stream() -> None:
    """Iteration i of run r draws its p x |J| signs from SeedSequence([seed, r, i])."""
    engine = Engine.create(wide(Lambda=2), 11)
    for i in (1, 2):
        policies = sorted(engine.ask(), key=lambda p: p.index)
        rng = np.random.default_rng(np.random.SeedSequence([11, 0, i]))
        expected = rng.integers(-1, 2, size=(6, 3)).tolist()
        assert [[p.perturbation[j] for j in "abc"] for p in policies] == expected
        one_iteration(engine, tilted)
