"""PG vs PGPR on a noisy analytic surrogate of the gait fitness (8 learned parameters, Lambda = 2).

    .venv/bin/python bench/pg_vs_pgpr.py --seeds 20 --json

Each seed runs PG and PGPR from the same X^0 with the same campaign seed, (a) for N_iter = 20
iterations and (b) at a fixed budget of experiments (whole iterations while they fit in it).
Reported: best observed fitness, noise-free fitness of the final X, experiments (eqs. 3, 4).
"""

from __future__ import annotations

import argparse
import json
import statistics
from typing import Any

import numpy as np

from backend.engine import Engine, EngineSpec, ParameterSpec

# Table 1's learned parameters; in range-normalised units u in [0, 1]: (u0, optimum, curvature).
SURROGATE = {
    "Z_st": (0.30, 0.55, 1.6),
    "Y_ds": (0.25, 0.50, 1.2),
    "Y_ss": (0.70, 0.45, 1.2),
    "Z_sw": (0.40, 0.70, 0.02),  # nearly flat: the paper's Z_sw, X_ds, K_R
    "X_tot": (0.20, 0.60, 2.0),
    "X_sw0": (0.60, 0.35, 1.6),
    "X_ds": (0.50, 0.20, 0.03),
    "K_R": (0.30, 0.60, 0.02),
}
F_MAX, NOISE_SD = 2.4, 0.02
ALGORITHMS = ("pg", "pgpr")


def true_fitness(u: dict[str, float]) -> float:
    """A concave bowl with an X_tot-X_sw0 coupling; F(X^0) ~ 1.6 like the paper's runs."""
    bowl = sum(w * (u[n] - c) ** 2 for n, (_, c, w) in SURROGATE.items())
    coupling = 0.8 * (u["X_tot"] - 0.6) * (u["X_sw0"] - 0.35)
    return F_MAX - bowl + coupling


def trial_fitness(u: dict[str, float], seed: int, run_id: int, iteration: int, index: int) -> float:
    noise = np.random.default_rng([seed, run_id, iteration, index, 7]).normal(0.0, NOISE_SD)
    return true_fitness(u) + float(noise)


def spec(algorithm: str, n_iter: int) -> EngineSpec:
    params = tuple(
        ParameterSpec.with_eps_fraction(n, 0.0, 1.0, u0, 0.05)
        for n, (u0, _, _) in SURROGATE.items()
    )
    return EngineSpec(
        algorithm,  # type: ignore[arg-type]
        params,
        eta=0.04,
        Lambda=2,
        n_iter=n_iter,
        relevance="fixed",  # the surrogate's T_r, in its fitness units
        T_r=0.01,
        PR_start=5,
        forgetting=0.8,
    )


def learn(spec: EngineSpec, seed: int, budget: int | None) -> dict[str, Any]:
    """Run to N_iter, or while the next whole iteration still fits in `budget` experiments."""
    engine, experiments, best = Engine.create(spec, seed), 0, -np.inf
    x = {p.name: p.initial for p in spec.parameters}
    while not engine.finished:
        policies = engine.ask()
        if budget is not None and experiments + len(policies) > budget:
            break
        for p in policies:
            fitness = trial_fitness(p.values, seed, p.run_id, p.iteration, p.index)
            engine.tell(p.run_id, p.iteration, p.index, fitness)
        (report,) = engine.step()
        experiments, best, x = report.experiments, report.best_fitness, report.x_after
    frozen = engine.runs[0].frozen
    return {
        "best_fitness": best,
        "final_true_fitness": true_fitness(x),
        "experiments": experiments,
        "iterations": engine.runs[0].iteration,
        "frozen": sorted(frozen),
    }


def summary(rows: list[dict[str, Any]]) -> dict[str, float]:
    keys = ("best_fitness", "final_true_fitness", "experiments", "iterations")
    return {k: statistics.fmean(r[k] for r in rows) for k in keys} | {
        f"{k}_sd": statistics.stdev(r[k] for r in rows) for k in keys[:2]
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument(
        "--budgets", default="160,240", help="experiments, view (b), comma-separated"
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    seeds = range(args.seeds)
    views = {"n_iter_20": {a: [learn(spec(a, 20), s, None) for s in seeds] for a in ALGORITHMS}}
    for budget in map(int, args.budgets.split(",")):
        views[f"budget_{budget}"] = {
            a: [learn(spec(a, 200), s, budget) for s in seeds] for a in ALGORITHMS
        }
    result: dict[str, Any] = {"seeds": args.seeds, "optimum": F_MAX, "noise_sd": NOISE_SD}
    for view, rows in views.items():
        pg, pgpr = summary(rows["pg"]), summary(rows["pgpr"])
        result[view] = {
            "pg": pg,
            "pgpr": pgpr,
            "experiments_saved_pct": 100 * (1 - pgpr["experiments"] / pg["experiments"]),
            "pgpr_better_final_true_seeds": sum(
                b["final_true_fitness"] > a["final_true_fitness"]
                for a, b in zip(rows["pg"], rows["pgpr"], strict=True)
            ),
            "frozen_count": _counts(rows["pgpr"]),
        }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for view in views:
        r = result[view]
        print(
            f"{view}: PGPR saves {r['experiments_saved_pct']:.1f}% of the experiments, ends with"
            f" the better true fitness in {r['pgpr_better_final_true_seeds']}/{args.seeds} seeds;"
            f" frozen (seeds): {r['frozen_count']}"
        )
        for a in ("pg", "pgpr"):
            s = r[a]
            print(
                f"  {a:5s} best {s['best_fitness']:.3f}±{s['best_fitness_sd']:.3f}  final true"
                f" {s['final_true_fitness']:.3f}±{s['final_true_fitness_sd']:.3f}"
                f"  N {s['experiments']:.1f}  iterations {s['iterations']:.1f}"
            )


def _counts(rows: list[dict[str, Any]]) -> dict[str, int]:
    names = [n for r in rows for n in r["frozen"]]
    return {n: names.count(n) for n in sorted(set(names))}


if __name__ == "__main__":
    main()
