"""The PG / PGPR learning engine (Cherubini et al. 2009, sections 4.1, 4.2, 6.1.2): pure and seeded,
behind the `Optimizer` protocol that the server drives.

See docs/engine.md for the protocol and how each line of Fig. 5 maps to the code.
"""

from backend.engine.engine import Engine
from backend.engine.protocol import EngineError, IterationReport, Optimizer, Policy, RunInfo
from backend.engine.registry import DEFAULT_OPTIMIZER, OPTIMIZERS, optimizer_class, restore
from backend.engine.spec import EngineSpec, EngineSpecError, ParameterSpec

__all__ = [
    "DEFAULT_OPTIMIZER",
    "OPTIMIZERS",
    "Engine",
    "EngineError",
    "EngineSpec",
    "EngineSpecError",
    "IterationReport",
    "Optimizer",
    "ParameterSpec",
    "Policy",
    "RunInfo",
    "optimizer_class",
    "restore",
]
