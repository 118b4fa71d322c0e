"""Ask-and-tell PG / PGPR (Fig. 5) over a tree of runs (section 6.1.2), with a JSON state."""

from __future__ import annotations

import math
from copy import copy
from dataclasses import dataclass, field, fields, replace
from typing import Any, ClassVar

import numpy as np

from backend.engine.gradient import Component, component, normalised
from backend.engine.protocol import EngineError, IterationReport, Policy, RunInfo
from backend.engine.relevance import forget, null_gradients, null_threshold
from backend.engine.spec import EngineSpec

STATE_VERSION = 1
NULL_STREAM = 1  # the permutation null's stream of iteration i: [seed, run, i, NULL_STREAM]


@dataclass
class _Run:
    run_id: int
    parent_id: int | None
    name: str
    forked_at_iteration: int | None
    x: dict[str, float]
    active: list[str]  # J^iteration, in spec order
    frozen: dict[str, float] = field(default_factory=dict)
    iteration: int = 0
    relevance_sum: dict[str, float] = field(default_factory=dict)  # sum lambda^(i-t) grad_j^t
    relevance_weight: dict[str, float] = field(default_factory=dict)  # sum lambda^(i-t)
    # "null-quantile": per null draw b, sum lambda^(i-t) grad_j^t(b); lists are replaced, never
    # changed in place (state() and a split's child share them)
    null_sum: dict[str, list[float]] = field(default_factory=dict)
    may_split: bool = False
    # the current iteration's fitnesses; a closed iteration's are its trials' (the server's
    # trials table), not the engine's, so the state does not grow with the iterations
    told: dict[int, float] = field(default_factory=dict)
    experiments: int = 0
    best_fitness: float | None = None
    best_values: dict[str, float] | None = None
    finished: bool = False

    def to_json(self) -> dict[str, Any]:
        """Plain copies (no ``asdict``: its deep copy of every float was a result's costliest
        step)."""
        data = {f.name: copy(getattr(self, f.name)) for f in fields(self)}
        data["told"] = [[m, f] for m, f in sorted(self.told.items())]
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> _Run:
        fields = dict(data)  # (a state stored before 0013 lost its "closed" in that migration)
        fields["told"] = {int(m): float(f) for m, f in data["told"]}
        return cls(**fields)


class Engine:
    """PG / PGPR as an `Optimizer`: `Engine.create(spec, seed)` or `Engine.restore(state)`."""

    name: ClassVar[str] = "pg-pgpr"

    def __init__(
        self,
        spec: EngineSpec,
        seed: int,
        runs: list[_Run],
        spec_json: dict[str, Any] | None = None,
    ) -> None:
        self.spec = spec
        self.seed = seed
        self._runs = runs
        self._by_name = {p.name: p for p in spec.parameters}
        self._spec_json = spec_json or spec.to_json()
        # (run, iteration) -> its policies; a run's x and J change only as its iteration does
        self._policies_of: dict[tuple[int, int], list[Policy]] = {}

    @classmethod
    def create(cls, spec: EngineSpec, seed: int) -> Engine:
        if type(seed) is not int or seed < 0:
            raise EngineError("seed must be an integer >= 0")
        tree = spec.split or spec.algorithm == "pg"
        root = _Run(
            run_id=0,
            parent_id=None,
            name="PG" if tree else "PGPR",
            forked_at_iteration=None,
            x={p.name: float(p.initial) for p in spec.parameters},  # line 2: X <- X^0
            active=[p.name for p in spec.learned],  # line 2: J^0 = {1..k}
            relevance_sum={p.name: 0.0 for p in spec.learned},
            relevance_weight={p.name: 0.0 for p in spec.learned},
            null_sum={
                p.name: [0.0] * spec.null_draws
                for p in spec.learned
                if spec.relevance == "null-quantile"
            },
            may_split=spec.split,
        )
        return cls(spec, seed, [root])

    # -- queries -------------------------------------------------------------------------------

    @property
    def runs(self) -> list[RunInfo]:
        return [
            RunInfo(
                r.run_id,
                r.parent_id,
                r.name,
                r.forked_at_iteration,
                dict(r.frozen),
                r.iteration,
                r.finished,
            )
            for r in self._runs
        ]

    @property
    def finished(self) -> bool:
        return all(r.finished for r in self._runs)

    def ask(self) -> list[Policy]:
        """The open policies of every active run's current iteration, not yet told."""
        return [
            policy
            for run in self._runs
            if not run.finished
            for policy in self._policies(run)
            if policy.index not in run.told
        ]

    # -- Fig. 5 line 4: p^(i-1) = Lambda |J^(i-1)| random policies near X^(i-1) on J^(i-1) ------

    def _p(self, run: _Run) -> int:
        """p^(i-1) = Lambda |J^(i-1)|, at least `min_policies` (a guard beyond Fig. 5)."""
        return max(self.spec.Lambda * len(run.active), self.spec.min_policies)

    def _signs(self, run: _Run) -> list[list[int]]:
        stream = np.random.SeedSequence([self.seed, run.run_id, run.iteration + 1])
        shape = (self._p(run), len(run.active))
        signs: list[list[int]] = np.random.default_rng(stream).integers(-1, 2, size=shape).tolist()
        return signs

    def _policies(self, run: _Run) -> list[Policy]:
        key = (run.run_id, run.iteration)
        if key not in self._policies_of:
            self._policies_of[key] = self._draw_policies(run)
        return self._policies_of[key]

    def _draw_policies(self, run: _Run) -> list[Policy]:
        learned = [p.name for p in self.spec.learned]
        policies = []
        for m, row in enumerate(self._signs(run)):
            sign = dict(zip(run.active, row, strict=True))
            values = {
                name: self._clip(name, x + sign.get(name, 0) * self._by_name[name].eps)
                for name, x in run.x.items()
            }
            perturbation = {name: sign.get(name, 0) for name in learned}
            policies.append(Policy(run.run_id, run.iteration + 1, m, values, perturbation))
        return policies

    def _clip(self, name: str, value: float) -> float:
        p = self._by_name[name]
        return min(max(value, p.lower), p.upper)

    # -- line 5: evaluate F at every policy ----------------------------------------------------

    def tell(self, run_id: int, iteration: int, index: int, fitness: float) -> None:
        """Record F(_m X^(i-1)); a repeated tell of the same value is a no-op while the
        iteration is open; a tell of a closed iteration raises (its fitnesses are no longer
        kept: the trials that gave them are their record)."""
        run = next((r for r in self._runs if r.run_id == run_id), None)
        if run is None:
            raise EngineError(f"unknown run {run_id}")
        if (
            isinstance(fitness, bool)
            or not isinstance(fitness, int | float)
            or not math.isfinite(fitness)
        ):
            raise EngineError(f"fitness must be a finite number, got {fitness!r}")
        value, p = float(fitness), self._p(run)
        if 1 <= iteration <= run.iteration and index >= 0:
            raise EngineError(
                f"policy ({run_id}, {iteration}, {index}): iteration {iteration} of run "
                f"{run_id} is closed"
            )
        if iteration == run.iteration + 1 and not run.finished and 0 <= index < p:
            previous = run.told.setdefault(index, value)
        else:
            raise EngineError(f"unknown policy: run {run_id}, iteration {iteration}, index {index}")
        if previous != value:
            raise EngineError(
                f"policy ({run_id}, {iteration}, {index}) was already told fitness {previous!r}"
            )

    # -- lines 6-20, then splits ---------------------------------------------------------------

    def step(self) -> list[IterationReport]:
        """Close every run whose current iteration has all its fitnesses; draw nothing else."""
        return [
            self._close(run)
            for run in list(self._runs)
            if not run.finished and len(run.told) == self._p(run)
        ]

    def _close(self, run: _Run) -> IterationReport:
        spec, i = self.spec, run.iteration + 1
        signs, fitness = self._signs(run), [run.told[m] for m in range(len(run.told))]
        x_before, policies = dict(run.x), self._policies(run)
        columns = {j: [row[k] for row in signs] for k, j in enumerate(run.active)}
        comps = {j: component(column, fitness) for j, column in columns.items()}  # lines 7-13
        relevance, threshold = self._relevance(run, columns, comps, fitness)  # line 14
        relevant = [  # lines 15-16; a parameter never estimated yet is kept
            j
            for j in run.active
            if (r := relevance[j]) is None or r > threshold[j] or i < spec.PR_start
        ]
        direction = normalised([c.gradient for c in comps.values()])  # line 19
        for j, d in zip(run.active, direction, strict=True):  # line 20
            step = spec.eta * (self._by_name[j].range if spec.eta_mode == "fraction" else 1.0)
            run.x[j] = self._clip(j, run.x[j] + step * d)
        best = max(range(len(fitness)), key=lambda m: fitness[m])
        if run.best_fitness is None or fitness[best] > run.best_fitness:
            run.best_fitness, run.best_values = fitness[best], dict(policies[best].values)
        run.experiments += len(fitness)
        run.told, run.iteration = {}, i
        known = {j: r for j, r in relevance.items() if r is not None}  # every failing j is here
        failing = sorted((j for j in run.active if j not in relevant), key=known.__getitem__)
        one = spec.split or spec.one_freeze_per_iteration  # 6.1.2 fixes one; the guard too
        dropped = failing[:1] if one else failing
        frozen_now, child = self._drop(run, dropped) if dropped else ([], None)
        run.finished = i >= spec.n_iter or not run.active
        assert run.best_values is not None
        return IterationReport(
            run_id=run.run_id,
            iteration=i,
            n_policies=len(fitness),
            x_before=x_before,
            x_after=dict(run.x),
            mean_fitness=sum(fitness) / len(fitness),
            f_minus={j: c.f_minus for j, c in comps.items()},
            f_zero={j: c.f_zero for j, c in comps.items()},
            f_plus={j: c.f_plus for j, c in comps.items()},
            gradient={j: c.gradient for j, c in comps.items()},
            relevance=relevance,
            relevant=relevant,
            threshold={j: threshold.get(j) for j in comps},
            estimated={j: c.estimated for j, c in comps.items()},
            frozen_now=frozen_now,
            best_fitness=run.best_fitness,
            best_values=dict(run.best_values),
            experiments=run.experiments,
            split_into=child,
        )

    def _relevance(
        self,
        run: _Run,
        columns: dict[str, list[int]],
        comps: dict[str, Component],
        fitness: list[float],
    ) -> tuple[dict[str, float | None], dict[str, float]]:
        """Line 14 over the iterations that had an estimate of grad_j (None before the first),
        and the threshold of line 15 for each parameter estimated so far."""
        spec = self.spec
        stream = np.random.SeedSequence([self.seed, run.run_id, run.iteration + 1, NULL_STREAM])
        rng = np.random.default_rng(stream)
        relevance: dict[str, float | None] = {}
        threshold: dict[str, float] = {}
        for j, c in comps.items():
            if c.estimated:
                run.relevance_sum[j] = forget(run.relevance_sum[j], c.gradient, spec.forgetting)
                run.relevance_weight[j] = forget(run.relevance_weight[j], 1.0, spec.forgetting)
            if c.estimated and spec.relevance == "null-quantile":
                null = null_gradients(columns[j], fitness, spec.null_draws, rng)
                run.null_sum[j] = [
                    forget(s, g, spec.forgetting)
                    for s, g in zip(run.null_sum[j], null, strict=True)
                ]
            weight = run.relevance_weight[j]
            relevance[j] = abs(run.relevance_sum[j]) / weight if weight > 0 else None
            if weight > 0:
                threshold[j] = (
                    spec.T_r
                    if spec.relevance == "fixed"
                    else null_threshold(run.null_sum[j], weight, spec.null_quantile)
                )
        return relevance, threshold

    def _drop(self, run: _Run, dropped: list[str]) -> tuple[list[str], int | None]:
        """Remove J^(i-1) minus J^i: PGPR freezes them; a splitting run forks a child instead."""
        frozen = {**run.frozen, **{j: run.x[j] for j in dropped}}
        if self.spec.algorithm == "pgpr" and not self.spec.split:
            run.active = [j for j in run.active if j not in dropped]
            run.frozen = frozen
            return dropped, None
        if (
            not run.may_split
            or run.iteration >= self.spec.n_iter
            or len(dropped) == len(run.active)
        ):
            return [], None
        run.may_split = False
        child = replace(
            run,
            run_id=len(self._runs),
            parent_id=run.run_id,
            name=f"PGPR-{len(frozen)}",
            forked_at_iteration=run.iteration,
            x=dict(run.x),
            active=[j for j in run.active if j not in dropped],
            frozen=frozen,
            relevance_sum=dict(run.relevance_sum),
            relevance_weight=dict(run.relevance_weight),
            null_sum=dict(run.null_sum),
            may_split=True,
            told={},
            best_values=dict(run.best_values or {}),
        )
        self._runs.append(child)
        return [], child.run_id

    # -- state ---------------------------------------------------------------------------------

    def state(self) -> dict[str, Any]:
        return {
            "optimizer": self.name,
            "version": STATE_VERSION,
            "spec": self._spec_json,
            "seed": self.seed,
            "runs": [r.to_json() for r in self._runs],
        }

    @classmethod
    def restore(cls, state: dict[str, Any]) -> Engine:
        """The engine of `state()`; a state without the "optimizer" key (stored before it
        existed) is one too."""
        if state.get("optimizer", cls.name) != cls.name:
            raise EngineError(f"not a {cls.name} state: {state.get('optimizer')!r}")
        if state.get("version") != STATE_VERSION:
            raise EngineError(f"unsupported engine state version {state.get('version')!r}")
        return cls(
            EngineSpec.from_json(state["spec"]),
            int(state["seed"]),
            [_Run.from_json(r) for r in state["runs"]],
            spec_json=state["spec"],
        )
