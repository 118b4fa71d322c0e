"""Drive an engine to the end with an analytic fitness (shared by the engine tests)."""

from __future__ import annotations

from collections.abc import Callable

from backend.engine import Engine, EngineSpec, IterationReport, Optimizer, ParameterSpec

Fitness = Callable[[dict[str, float]], float]


def box(names: str, initial: float, eps: float = 0.05) -> tuple[ParameterSpec, ...]:
    """Parameters named by the characters of `names`, each in [0, 1], starting at `initial`."""
    return tuple(ParameterSpec(n, 0.0, 1.0, initial, eps) for n in names)


def drive(engine: Optimizer, fitness: Fitness) -> list[IterationReport]:
    """Tell every proposal its fitness and step until every run has finished (any optimiser)."""
    reports: list[IterationReport] = []
    while not engine.finished:
        for p in engine.ask():
            engine.tell(p.run_id, p.iteration, p.index, fitness(p.values))
        reports += engine.step()
    return reports


def run(spec: EngineSpec, seed: int, fitness: Fitness) -> tuple[Engine, list[IterationReport]]:
    engine = Engine.create(spec, seed)
    return engine, drive(engine, fitness)
