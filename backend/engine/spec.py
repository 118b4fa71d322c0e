"""What a learning campaign asks of the engine: its parameters and the PG/PGPR settings."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

Algorithm = Literal["pg", "pgpr"]
EtaMode = Literal["absolute", "fraction"]
RelevanceRule = Literal["fixed", "null-quantile"]
RELEVANCE_RULES: tuple[RelevanceRule, ...] = ("fixed", "null-quantile")

# The lab's defaults, set here only (the campaign spec takes them from here); docs/engine.md
# gives the reasoning behind each.
DEFAULT_LAMBDA = 2
DEFAULT_N_ITER = 20
DEFAULT_RELEVANCE: RelevanceRule = "null-quantile"
DEFAULT_T_R = 0.135  # the `fixed` rule's threshold, fitness units (bench/relevance_floor.py)
DEFAULT_NULL_QUANTILE = 0.5
DEFAULT_NULL_DRAWS = 200
DEFAULT_PR_START = 10  # ceil(2 / (1 - forgetting))
DEFAULT_FORGETTING = 0.8


class EngineSpecError(ValueError):
    """A spec field breaks a rule: `field` names it ("parameters.X_tot.eps"), `message` the rule."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


def _require(ok: bool, field: str, message: str) -> None:
    if not ok:
        raise EngineSpecError(field, message)


def _finite(field: str, value: float) -> None:
    _require(
        isinstance(value, int | float) and math.isfinite(value), field, "must be a finite number"
    )


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter X_j: box [lower, upper] (range Delta_j), X^0_j = initial, perturbation eps_j.

    `eps` is absolute, in the parameter's unit; `learned=False` fixes the parameter at `initial`.
    """

    name: str
    lower: float
    upper: float
    initial: float
    eps: float
    learned: bool = True

    def __post_init__(self) -> None:
        where = f"parameters.{self.name}"
        _require(bool(self.name), "parameters.name", "must be a non-empty string")
        for attr in ("lower", "upper", "initial", "eps"):
            _finite(f"{where}.{attr}", getattr(self, attr))
        _require(self.lower < self.upper, f"{where}.upper", "must be greater than lower")
        _require(
            self.lower <= self.initial <= self.upper,
            f"{where}.initial",
            "must lie in [lower, upper]",
        )
        _require(
            0 < self.eps < self.upper - self.lower,
            f"{where}.eps",
            "must satisfy 0 < eps < upper - lower",
        )

    @property
    def range(self) -> float:
        """Delta_j, the size of the box."""
        return self.upper - self.lower

    @classmethod
    def with_eps_fraction(
        cls,
        name: str,
        lower: float,
        upper: float,
        initial: float,
        eps_fraction: float,
        learned: bool = True,
    ) -> ParameterSpec:
        """A parameter whose eps_j is given as a fraction of its range Delta_j."""
        _finite(f"parameters.{name}.eps_fraction", eps_fraction)
        _require(0 < eps_fraction < 1, f"parameters.{name}.eps_fraction", "must lie in ]0, 1[")
        return cls(name, lower, upper, initial, eps_fraction * (upper - lower), learned)


@dataclass(frozen=True)
class EngineSpec:
    """PG (section 4.1) or PGPR (section 4.2, Fig. 5) settings; `split` is section 6.1.2.

    eta: step size; with eta_mode="fraction" parameter j moves by eta * Delta_j * g_j / |g|, with
    "absolute" by eta * g_j / |g| (Fig. 5 line 19 literally, in each parameter's own unit).
    relevance: the test of line 15. "fixed": R^i(j) > T_r (fitness units, the paper's form);
    "null-quantile": R^i(j) > the null_quantile of R^i(j)'s permutation null (null_draws draws).
    PR_start: Fig. 5 line 15, a parameter is kept while i < PR_start. forgetting: lambda in ]0, 1[.
    Guards beyond Fig. 5 (off by default): one_freeze_per_iteration drops only the least relevant
    parameter that fails the test; min_policies is a floor on p^i (0: p^i = Lambda |J^i|).
    """

    algorithm: Algorithm
    parameters: tuple[ParameterSpec, ...]
    eta: float
    Lambda: int = DEFAULT_LAMBDA
    n_iter: int = DEFAULT_N_ITER
    T_r: float = DEFAULT_T_R
    PR_start: int = DEFAULT_PR_START
    forgetting: float = DEFAULT_FORGETTING
    split: bool = False
    eta_mode: EtaMode = "fraction"
    relevance: RelevanceRule = DEFAULT_RELEVANCE
    null_quantile: float = DEFAULT_NULL_QUANTILE
    null_draws: int = DEFAULT_NULL_DRAWS
    one_freeze_per_iteration: bool = False
    min_policies: int = 0

    def __post_init__(self) -> None:
        _require(self.algorithm in ("pg", "pgpr"), "algorithm", "must be 'pg' or 'pgpr'")
        _require(
            self.eta_mode in ("absolute", "fraction"),
            "eta_mode",
            "must be 'absolute' or 'fraction'",
        )
        _require(len(self.parameters) > 0, "parameters", "must hold at least one parameter")
        names = [p.name for p in self.parameters]
        _require(len(set(names)) == len(names), "parameters", "names must be unique")
        _require(
            any(p.learned for p in self.parameters), "parameters", "at least one must be learned"
        )
        _require(
            self.relevance in RELEVANCE_RULES, "relevance", "must be 'fixed' or 'null-quantile'"
        )
        for attr in ("eta", "T_r", "forgetting", "null_quantile"):
            _finite(attr, getattr(self, attr))
        _require(self.eta > 0, "eta", "must be > 0")
        _require(self.T_r >= 0, "T_r", "must be >= 0")
        _require(0 < self.forgetting < 1, "forgetting", "must satisfy 0 < forgetting < 1")
        _require(0 < self.null_quantile < 1, "null_quantile", "must satisfy 0 < quantile < 1")
        for attr in ("Lambda", "n_iter", "PR_start", "null_draws"):
            value = getattr(self, attr)
            _require(type(value) is int and value >= 1, attr, "must be an integer >= 1")
        _require(
            type(self.min_policies) is int and self.min_policies >= 0,
            "min_policies",
            "must be an integer >= 0",
        )
        for attr in ("split", "one_freeze_per_iteration"):
            _require(isinstance(getattr(self, attr), bool), attr, "must be a boolean")

    @property
    def learned(self) -> tuple[ParameterSpec, ...]:
        """The learned parameters, in spec order (J^0)."""
        return tuple(p for p in self.parameters if p.learned)

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["parameters"] = [asdict(p) for p in self.parameters]
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> EngineSpec:
        """The spec of `to_json()`; one stored before relevance rules existed used T_r."""
        fields = {"relevance": "fixed", **data}
        fields["parameters"] = tuple(ParameterSpec(**p) for p in data["parameters"])
        return cls(**fields)
