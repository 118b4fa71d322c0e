"""What the server asks of an optimiser (`Optimizer`), and the values it hands over."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, ClassVar, Protocol, Self

from backend.engine.spec import EngineSpec


class EngineError(Exception):
    """A call the optimiser's state does not allow (unknown policy, bad fitness, conflicting tell,
    unknown optimiser or state)."""


@dataclass(frozen=True)
class Policy:
    """Policy m of iteration i of a run: values of every parameter; sign -1/0/+1 of rho_j per
    learned one (0 for an optimiser without a sign pattern)."""

    run_id: int
    iteration: int
    index: int
    values: dict[str, float]
    perturbation: dict[str, int]


@dataclass(frozen=True)
class RunInfo:
    """A run of the tree; `iteration` counts its completed iterations (its X is X^iteration)."""

    run_id: int
    parent_id: int | None
    name: str
    forked_at_iteration: int | None
    frozen: dict[str, float]
    iteration: int
    finished: bool


@dataclass(frozen=True)
class IterationReport:
    """Everything iteration i of a run used and produced (Fig. 5 lines 4-20); an optimiser
    without gradient estimates leaves f_minus ... relevance, threshold and estimated empty.

    `relevant` is J^i as line 15's test gave it; `frozen_now` what was frozen (all that failed
    the test, or one of them in split mode or with one_freeze_per_iteration). `threshold[j]` is
    what R^i(j) was compared with (None before its first estimate); `estimated[j]` whether
    G_(-eps,j) and G_(+eps,j) both had policies (a gradient estimate along j).
    """

    run_id: int
    iteration: int
    n_policies: int
    x_before: dict[str, float]
    x_after: dict[str, float]
    mean_fitness: float
    f_minus: dict[str, float | None]
    f_zero: dict[str, float | None]
    f_plus: dict[str, float | None]
    gradient: dict[str, float]
    relevance: dict[str, float | None]
    relevant: list[str]
    frozen_now: list[str]
    best_fitness: float
    best_values: dict[str, float]
    experiments: int
    split_into: int | None
    threshold: dict[str, float | None] = field(default_factory=dict)
    estimated: dict[str, bool] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> IterationReport:
        return cls(**data)


class Optimizer(Protocol):
    """An ask-and-tell optimiser over an `EngineSpec`: pure (no I/O, no clock, no global random
    state) and seeded. `ask` lists the open policies not yet told; `tell` takes one fitness of an
    open iteration (the same value again is a no-op; another value, an unknown policy or a
    closed iteration raises `EngineError`: the server's trials are the record of closed
    iterations' fitnesses, and it tells each once); `step`
    closes every iteration whose fitnesses are all told and reports it. `state()` is plain JSON
    whose "optimizer" key is `name`, and `restore(state())` resumes identically."""

    name: ClassVar[str]

    @classmethod
    def create(cls, spec: EngineSpec, seed: int) -> Self: ...

    @classmethod
    def restore(cls, state: dict[str, Any]) -> Self: ...

    @property
    def spec(self) -> EngineSpec: ...

    @property
    def runs(self) -> list[RunInfo]: ...

    @property
    def finished(self) -> bool: ...

    def ask(self) -> list[Policy]: ...

    def tell(self, run_id: int, iteration: int, index: int, fitness: float) -> None: ...

    def step(self) -> list[IterationReport]: ...

    def state(self) -> dict[str, Any]: ...
