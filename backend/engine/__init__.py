"""The PG / PGPR learning engine (Cherubini et al. 2009, sections 4.1, 4.2, 6.1.2): pure and seeded.

See docs/engine.md for how each line of Fig. 5 maps to the code.
"""

from backend.engine.engine import Engine, EngineError, IterationReport, Policy, RunInfo
from backend.engine.spec import EngineSpec, EngineSpecError, ParameterSpec

__all__ = [
    "Engine",
    "EngineError",
    "EngineSpec",
    "EngineSpecError",
    "IterationReport",
    "ParameterSpec",
    "Policy",
    "RunInfo",
]
