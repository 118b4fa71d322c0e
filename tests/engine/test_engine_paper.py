"""PG and PGPR on analytic functions: what sections 4.1 and 4.2 (Figs. 5 and 6) claim."""

from __future__ import annotations

from dataclasses import replace

import pytest
from engine_drive import box, run

from backend.engine import EngineSpec
from backend.engine.spec import Algorithm

SEEDS = range(10)


def linear_in_x_y(v: dict[str, float]) -> float:
    """Rises along x and y, flat along the other four coordinates."""
    return v["x"] + v["y"]


@pytest.mark.parametrize("seed", SEEDS)
def test_pgpr_freezes_exactly_the_flat_coordinates(seed: int) -> None:
    params = box("xyabcd", initial=0.2)
    pgpr_spec = EngineSpec(
        "pgpr",
        params,
        eta=0.02,
        Lambda=4,
        relevance="fixed",
        T_r=0.045,
        PR_start=5,
        forgetting=0.8,
        n_iter=20,
    )
    pgpr, pgpr_reports = run(pgpr_spec, seed, linear_in_x_y)
    _, pg_reports = run(replace(pgpr_spec, algorithm="pg"), seed, linear_in_x_y)
    assert set(pgpr.runs[0].frozen) == set("abcd")
    assert pgpr_reports[-1].iteration == pg_reports[-1].iteration == 20
    n_pg = pg_reports[-1].experiments
    assert n_pg == 4 * 6 * 20  # eq. 3
    assert pgpr_reports[-1].experiments == sum(r.n_policies for r in pgpr_reports) < n_pg  # eq. 4


def test_pgpr_draws_the_same_policies_as_pg_until_it_freezes() -> None:
    params = box("xyabcd", initial=0.2)
    pg_spec = EngineSpec("pg", params, eta=0.02, relevance="fixed", T_r=0.045, PR_start=5)
    _, pg = run(pg_spec, 3, linear_in_x_y)
    _, pgpr = run(
        EngineSpec("pgpr", params, eta=0.02, relevance="fixed", T_r=0.045, PR_start=5),
        3,
        linear_in_x_y,
    )
    first_freeze = next(r.iteration for r in pgpr if r.frozen_now)
    assert [r.x_after for r in pg[:first_freeze]] == [r.x_after for r in pgpr[:first_freeze]]
    assert pg[first_freeze].n_policies > pgpr[first_freeze].n_policies


OPTIMUM = {"a": 0.6, "b": 0.65, "c": 0.55, "d": 0.6}


def concave(v: dict[str, float]) -> float:
    return -sum((v[n] - x) ** 2 for n, x in OPTIMUM.items())


@pytest.mark.parametrize("algorithm", ["pg", "pgpr"])
@pytest.mark.parametrize("seed", range(5))
def test_both_climb_a_smooth_concave_function(algorithm: Algorithm, seed: int) -> None:
    """From F(X^0) = -1.0, both end within 0.1 of the optimum per coordinate, best F >= -0.005."""
    spec = EngineSpec(
        algorithm, box("abcd", 0.1), eta=0.05, relevance="fixed", T_r=0.005, PR_start=5, n_iter=40
    )
    _, reports = run(spec, seed, concave)
    last = reports[-1]
    assert reports[0].mean_fitness < -0.9
    assert max(abs(last.x_after[n] - x) for n, x in OPTIMUM.items()) <= 0.1
    assert last.best_fitness >= -0.005


def banana(v: dict[str, float]) -> float:
    """Optimum (0.8, 0.8); along y the slope is negligible while x is small (Fig. 6, right)."""
    return -((v["x"] - 0.8) ** 2) - 4 * v["x"] ** 4 * (v["y"] - 0.8) ** 2


def best_along_frozen_y(y: float) -> float:
    """The optimum of the 1-D search left once y is frozen."""
    return max(banana({"x": k / 1000, "y": y}) for k in range(1001))


def test_fig6_right_a_coordinate_frozen_at_a_poor_value() -> None:
    """y is frozen early far from 0.8: PGPR cannot pass the 1-D optimum, which PG passes."""
    params = (*box("x", 0.0), *box("y", 0.2))
    frozen_runs = 0
    for seed in SEEDS:
        pgpr_spec = EngineSpec(
            "pgpr", params, eta=0.05, relevance="fixed", T_r=0.01, PR_start=5, n_iter=30
        )
        pgpr, pgpr_reports = run(pgpr_spec, seed, banana)
        _, pg_reports = run(replace(pgpr_spec, algorithm="pg"), seed, banana)
        frozen = pgpr.runs[0].frozen
        if "y" not in frozen:
            continue
        frozen_runs += 1
        ceiling = best_along_frozen_y(frozen["y"])
        assert ceiling < -0.05  # the 2-D optimum is 0
        assert pgpr_reports[-1].best_fitness <= ceiling < pg_reports[-1].best_fitness
        assert pgpr_reports[-1].experiments < pg_reports[-1].experiments
    assert frozen_runs >= 8
