"""The optimisers a campaign can run, by the name its stored state carries."""

from __future__ import annotations

from typing import Any

from backend.engine.engine import Engine
from backend.engine.protocol import EngineError, Optimizer

DEFAULT_OPTIMIZER = Engine.name
OPTIMIZERS: dict[str, type[Optimizer]] = {Engine.name: Engine}


def optimizer_class(name: str) -> type[Optimizer]:
    """The optimiser registered as ``name``."""
    try:
        return OPTIMIZERS[name]
    except KeyError:
        known = ", ".join(sorted(OPTIMIZERS))
        raise EngineError(f"unknown optimizer {name!r}; known: {known}") from None


def restore(state: dict[str, Any]) -> Optimizer:
    """The optimiser a stored state belongs to, resumed; a state stored before states named
    their optimiser is the PG/PGPR engine's."""
    return optimizer_class(str(state.get("optimizer", DEFAULT_OPTIMIZER))).restore(state)
