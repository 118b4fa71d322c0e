"""A second optimiser behind backend.engine's `Optimizer` protocol: seeded random search.

Each iteration asks Lambda * k policies, every learned parameter moved by a uniform draw in
[-eps_j, +eps_j] from X (clipped to the box); once all are told, X moves to the iteration's best
policy if it beats every earlier one. One run, no gradient, nothing frozen.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from backend.engine import EngineError, EngineSpec, IterationReport, Policy, RunInfo


class RandomSearch:
    name: ClassVar[str] = "random-search"

    def __init__(self, spec: EngineSpec, seed: int, state: dict[str, Any]) -> None:
        self.spec = spec
        self.seed = seed
        self.x: dict[str, float] = dict(state["x"])
        self.iteration: int = state["iteration"]  # completed iterations
        self.told: dict[int, float] = {int(m): f for m, f in state["told"]}
        self.closed: list[list[float]] = state["closed"]  # told fitnesses of iterations 1..
        self.best_fitness: float | None = state["best_fitness"]

    @classmethod
    def create(cls, spec: EngineSpec, seed: int) -> RandomSearch:
        x = {p.name: float(p.initial) for p in spec.parameters}
        return cls(
            spec, seed, {"x": x, "iteration": 0, "told": [], "closed": [], "best_fitness": None}
        )

    @classmethod
    def restore(cls, state: dict[str, Any]) -> RandomSearch:
        if state.get("optimizer") != cls.name:
            raise EngineError(f"not a {cls.name} state: {state.get('optimizer')!r}")
        return cls(EngineSpec.from_json(state["spec"]), int(state["seed"]), state)

    def state(self) -> dict[str, Any]:
        return {
            "optimizer": self.name,
            "spec": self.spec.to_json(),
            "seed": self.seed,
            "x": dict(self.x),
            "iteration": self.iteration,
            "told": [[m, f] for m, f in sorted(self.told.items())],
            "closed": [list(f) for f in self.closed],
            "best_fitness": self.best_fitness,
        }

    @property
    def runs(self) -> list[RunInfo]:
        return [RunInfo(0, None, "random", None, {}, self.iteration, self.finished)]

    @property
    def finished(self) -> bool:
        return self.iteration >= self.spec.n_iter

    def _policies(self) -> list[Policy]:
        learned = self.spec.learned
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, self.iteration + 1]))
        draws = rng.uniform(-1.0, 1.0, size=(self.spec.Lambda * len(learned), len(learned)))
        policies = []
        for m, row in enumerate(draws.tolist()):
            values = dict(self.x)
            for p, u in zip(learned, row, strict=True):
                values[p.name] = min(max(self.x[p.name] + u * p.eps, p.lower), p.upper)
            perturbation = {p.name: 0 for p in learned}
            policies.append(Policy(0, self.iteration + 1, m, values, perturbation))
        return policies

    def ask(self) -> list[Policy]:
        if self.finished:
            return []
        return [p for p in self._policies() if p.index not in self.told]

    def tell(self, run_id: int, iteration: int, index: int, fitness: float) -> None:
        if not math.isfinite(fitness):
            raise EngineError(f"fitness must be a finite number, got {fitness!r}")
        p = self.spec.Lambda * len(self.spec.learned)
        if run_id == 0 and 1 <= iteration <= self.iteration and 0 <= index < p:
            previous = self.closed[iteration - 1][index]
        elif (run_id, iteration) == (0, self.iteration + 1) and not self.finished and index < p:
            previous = self.told.setdefault(index, float(fitness))
        else:
            raise EngineError(f"unknown policy: run {run_id}, iteration {iteration}, index {index}")
        if previous != fitness:
            raise EngineError(f"policy {index} was already told fitness {previous!r}")

    def step(self) -> list[IterationReport]:
        p = self.spec.Lambda * len(self.spec.learned)
        if self.finished or len(self.told) < p:
            return []
        fitness = [self.told[m] for m in range(p)]
        policies, x_before = self._policies(), dict(self.x)
        best = max(range(p), key=lambda m: fitness[m])
        best_fitness = self.best_fitness
        if best_fitness is None or fitness[best] > best_fitness:
            self.x, best_fitness = dict(policies[best].values), fitness[best]
        self.best_fitness = best_fitness
        self.closed.append(fitness)
        self.told, self.iteration = {}, self.iteration + 1
        return [
            IterationReport(
                run_id=0,
                iteration=self.iteration,
                n_policies=p,
                x_before=x_before,
                x_after=dict(self.x),
                mean_fitness=sum(fitness) / p,
                f_minus={},
                f_zero={},
                f_plus={},
                gradient={},
                relevance={},
                relevant=[q.name for q in self.spec.learned],
                frozen_now=[],
                best_fitness=best_fitness,
                best_values=dict(self.x),
                experiments=self.iteration * p,
                split_into=None,
            )
        ]
