"""The campaign spec: what a user asks for (API body, YAML file); defaults from the gait table."""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import (
    AliasChoices,
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    ValidationInfo,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from backend.core.errors import BodyError
from backend.db.enums import RobotKind
from backend.engine import EngineSpec, EngineSpecError, ParameterSpec
from backend.engine.spec import (
    DEFAULT_FORGETTING,
    DEFAULT_LAMBDA,
    DEFAULT_N_ITER,
    DEFAULT_NULL_DRAWS,
    DEFAULT_NULL_QUANTILE,
    DEFAULT_PR_START,
    DEFAULT_RELEVANCE,
    DEFAULT_T_R,
    RelevanceRule,
)
from backend.schemas.common import JSON_INTEGER, LINE_PATTERN, MAX_WEIGHT, Line, Weight
from sim_worker.simulation.gait import (
    GAIT_PARAMETERS,
    PARAMETERS_BY_NAME,
    RAMP_S,
    STAND_S,
    GaitParameter,
)
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.tasks import Task

DEFAULT_EPS_FRACTION = 0.05  # eps_j as a share of the box Delta_j when the spec gives none
PAPER_FIXED = ("ss_ratio", "K_S", "Y_ft")  # section 6.1: fixed to hand-tuned values, k = 8
MAX_SEED = 2**62
DEFAULT_REWALKS = 4
MAX_REWALKS = 32
MAX_ETA = 1e3  # a step of a thousand boxes (fraction) or metres (absolute) is more than enough
MAX_PR_START = 10_000
MAX_T_R = 1e6
MAX_NULL_DRAWS = 2000  # the state keeps one relevance sum per draw and learned parameter
BOUND_TOLERANCE = 1e-3  # a value within 0.1 % of the box from an edge is on that edge


class SpecError(BodyError):
    """A spec field breaks a rule the engine checks; ``loc`` is its path in the request body."""


def gait_parameter(name: str) -> GaitParameter | None:
    """The gait-table entry of a name, or of the base of a ``<name>_left|_right`` split."""
    base, _, side = name.rpartition("_")
    if side in ("left", "right") and base in PARAMETERS_BY_NAME:
        return PARAMETERS_BY_NAME[base]
    return PARAMETERS_BY_NAME.get(name)


# Left out (null) for the default; always a number once validated, so always one in a response.
Filled = Annotated[StrictFloat | None, WithJsonSchema({"type": "number"}, mode="serialization")]


# The schema names every parameter the spec takes (the validator below says which, on a miss).
PARAMETER_NAME_PATTERN = "^(" + "|".join(p.name for p in GAIT_PARAMETERS) + ")(_left|_right)?$"


class ParameterIn(BaseModel):
    """One parameter; bounds and initial value default to the gait table, eps to 5% of the box."""

    model_config = ConfigDict(extra="forbid", json_schema_serialization_defaults_required=True)

    name: str = Field(
        max_length=64,
        pattern=PARAMETER_NAME_PATTERN,
        description="a gait parameter, or <name>_left / <name>_right",
    )
    lower: Filled = Field(default=None, allow_inf_nan=False)
    upper: Filled = Field(default=None, allow_inf_nan=False)
    initial: Filled = Field(default=None, allow_inf_nan=False)
    eps: Filled = Field(default=None, allow_inf_nan=False, description="absolute")
    learned: StrictBool = True

    @field_validator("name")
    @classmethod
    def _known(cls, name: str) -> str:
        if gait_parameter(name) is None:
            known = ", ".join(p.name for p in GAIT_PARAMETERS)
            raise ValueError(f"unknown gait parameter {name!r} (known: {known})")
        return name

    @field_validator("lower", "upper")
    @classmethod
    def _within_box(cls, bound: float | None, info: ValidationInfo) -> float | None:
        """The gait's box (sim_worker.simulation.gait.GAIT_PARAMETERS) is the widest a search may
        go: the simulator refuses any value outside it, so wider bounds are refused here, at
        creation."""
        table = gait_parameter(info.data.get("name", ""))
        if bound is None or table is None:
            return bound
        if not table.lower <= bound <= table.upper:
            raise ValueError(
                f"{bound:g} {table.unit} is outside the gait's box "
                f"[{table.lower:g}, {table.upper:g}] {table.unit} of {table.name}"
            )
        return bound

    @model_validator(mode="after")
    def _fill_defaults(self) -> Self:
        table = gait_parameter(self.name)
        assert table is not None
        self.lower = table.lower if self.lower is None else self.lower
        self.upper = table.upper if self.upper is None else self.upper
        self.initial = table.default if self.initial is None else self.initial
        if self.eps is None:
            self.eps = DEFAULT_EPS_FRACTION * (self.upper - self.lower)
        return self


def paper_parameters() -> list[ParameterIn]:
    """Section 6.1: every parameter at its default, ss%, K_S and Y_ft fixed."""
    return [ParameterIn(name=p.name, learned=p.name not in PAPER_FIXED) for p in GAIT_PARAMETERS]


# Line 15's test (the engine's EngineSpec checks the same rules).
Relevance = Annotated[
    RelevanceRule,
    Field(
        description=(
            "line 15's test: 'fixed' (R > T_r, in fitness units, the paper's form) or "
            "'null-quantile' (R above the null_quantile of its permutation null, from the "
            "campaign's own policies: the same at any fitness scale)"
        )
    ),
]
Threshold = Annotated[
    StrictFloat,
    Field(ge=0, le=MAX_T_R, allow_inf_nan=False, description="rule 'fixed', fitness units"),
]
NullQuantile = Annotated[
    StrictFloat, Field(gt=0, lt=1, allow_inf_nan=False, description="rule 'null-quantile'")
]
NullDraws = Annotated[
    int, Field(ge=1, le=MAX_NULL_DRAWS, description="rule 'null-quantile'"), JSON_INTEGER
]
# A run's settings, as a campaign spec and a hand-off (backend/schemas/robots.py) take them.
Eta = Annotated[StrictFloat, Field(gt=0, le=MAX_ETA, allow_inf_nan=False)]
LambdaCount = Annotated[int, Field(ge=1, le=16), JSON_INTEGER]
IterationCount = Annotated[int, Field(ge=1, le=500), JSON_INTEGER]
Seed = Annotated[int, Field(ge=0, lt=MAX_SEED), JSON_INTEGER]


# Bounded so that every term of the real fitness stays finite (|F| <= 3e12).
StabilityBound = Annotated[StrictFloat, Field(ge=-MAX_WEIGHT, le=MAX_WEIGHT, allow_inf_nan=False)]


class RealScoring(BaseModel):
    """A real trial's fitness: ``distance_weight_per_m * distance_m + stability_weight *
    stability - fall_penalty * fell``, the stability judged on [stability_min, stability_max]."""

    model_config = ConfigDict(extra="forbid", json_schema_serialization_defaults_required=True)

    stability_min: StabilityBound = 0.0
    stability_max: StabilityBound = Field(default=10.0, validate_default=True)
    stability_step: StrictFloat | None = Field(
        default=None,
        gt=0,
        le=1e6,
        allow_inf_nan=False,
        description="the scale's step (0.5: 7 or 7.5, not 7.3); null: any value on the scale",
    )
    distance_weight_per_m: Weight = 10.0
    stability_weight: Weight = 5.0
    fall_penalty: Weight = 10.0
    max_distance_m: StrictFloat = Field(
        default=10.0, gt=0, le=1000, allow_inf_nan=False, description="larger is refused"
    )

    @field_validator("stability_max")
    @classmethod
    def _scale(cls, stability_max: float, info: ValidationInfo) -> float:
        stability_min = info.data.get("stability_min")
        if stability_min is not None and stability_max <= stability_min:
            raise ValueError("must be greater than stability_min")
        return stability_max


# The shortest walk a campaign's trial may take: the gait's still stand then its amplitude ramp
# (sim_worker.simulation.gait), so that every trial reaches the full gait its parameters describe; a
# shorter walk scores a stand and a partial ramp, in which the parameters act at a fraction.
MIN_WALK_S = STAND_S + RAMP_S


class TaskIn(Task):
    """The simulator's Task, with every number finite (NaN is not refused by a comparison) and a
    walk at least ``MIN_WALK_S`` long."""

    model_config = ConfigDict(allow_inf_nan=False)

    duration_s: StrictFloat = Field(
        default=20.0,
        ge=MIN_WALK_S,
        le=120.0,
        description=f"at least {MIN_WALK_S:g} s: the stand and the gait's amplitude ramp",
    )


class CampaignSpec(BaseModel):
    """Everything a campaign needs. Parameters left out of ``parameters`` stay fixed at their
    default; leaving out ``parameters`` altogether gives the paper's section 6.1 set-up."""

    model_config = ConfigDict(
        extra="forbid", populate_by_name=True, json_schema_serialization_defaults_required=True
    )

    name: str = Field(min_length=1, max_length=200, pattern=LINE_PATTERN)
    algorithm: Literal["pg", "pgpr"]
    parameters: list[ParameterIn] = Field(default_factory=paper_parameters, max_length=64)
    eta: Eta = 0.05
    eta_mode: Literal["absolute", "fraction"] = "fraction"
    Lambda: LambdaCount = DEFAULT_LAMBDA
    n_iter: IterationCount = Field(
        default=DEFAULT_N_ITER, validation_alias=AliasChoices("n_iter", "N_iter")
    )
    # Defaults: the engine's (backend/engine/spec.py; reasoning in docs/engine.md).
    relevance: Relevance = DEFAULT_RELEVANCE
    T_r: Threshold = DEFAULT_T_R
    null_quantile: NullQuantile = DEFAULT_NULL_QUANTILE
    null_draws: NullDraws = DEFAULT_NULL_DRAWS
    PR_start: Annotated[int, Field(ge=1, le=MAX_PR_START), JSON_INTEGER] = DEFAULT_PR_START
    forgetting: StrictFloat = Field(
        default=DEFAULT_FORGETTING,
        gt=0,
        lt=1,
        validation_alias=AliasChoices("forgetting", "lambda"),
    )
    split: StrictBool = False
    one_freeze_per_iteration: StrictBool = Field(
        default=False, description="guard beyond Fig. 5: freeze at most the least relevant one"
    )
    min_policies: Annotated[int, Field(ge=0, le=256), JSON_INTEGER] = Field(
        default=0, description="guard beyond Fig. 5: a floor on p^i (0: none)"
    )
    task: TaskIn = Field(default_factory=lambda: TaskIn(kind="circle", duration_s=20.0))
    weights: FitnessWeights = Field(default_factory=FitnessWeights)
    seed: Seed = 1
    robot_kind: RobotKind = RobotKind.simulated
    robot_name: Line | None = Field(
        default=None, max_length=64, validate_default=True, description="required for a real robot"
    )
    real: RealScoring = Field(
        default_factory=RealScoring, description="a real robot's fitness and stability scale"
    )
    rewalks: Annotated[int, Field(ge=0, le=MAX_REWALKS), JSON_INTEGER] | None = Field(
        default=None,
        description=(
            "walks of each X^i without perturbation on held-out seeds, after each iteration "
            f"(counted apart from the experiments); default {DEFAULT_REWALKS} for a simulated "
            "robot, 0 (the only choice) for a real one"
        ),
    )

    @field_validator("robot_name")
    @classmethod
    def _robot(cls, robot_name: str | None, info: ValidationInfo) -> str | None:
        if info.data.get("robot_kind") == "real" and not robot_name:
            raise ValueError("a real-robot campaign must name its robot")
        return robot_name

    @field_validator("rewalks")
    @classmethod
    def _no_real_rewalks(cls, rewalks: int | None, info: ValidationInfo) -> int | None:
        if info.data.get("robot_kind") == "real" and rewalks:
            raise ValueError("a real-robot campaign re-walks nothing (set 0 or leave it out)")
        return rewalks

    @property
    def rewalk_count(self) -> int:
        return rewalk_count(self.model_dump(include={"rewalks"}), self.robot_kind)

    def on_bound(self, values: dict[str, float]) -> dict[str, Literal["lower", "upper"]]:
        """The learned parameters of ``values`` that sit on their box's edge (within
        BOUND_TOLERANCE of the box), and which edge."""
        found: dict[str, Literal["lower", "upper"]] = {}
        for p in self.complete_parameters():
            if not p.learned or p.name not in values or p.lower is None or p.upper is None:
                continue
            tolerance = BOUND_TOLERANCE * (p.upper - p.lower)
            if values[p.name] <= p.lower + tolerance:
                found[p.name] = "lower"
            elif values[p.name] >= p.upper - tolerance:
                found[p.name] = "upper"
        return found

    def complete_parameters(self) -> list[ParameterIn]:
        """The given parameters, then every other gait parameter fixed at its default."""
        given = {_base(p.name) for p in self.parameters}
        fixed = [ParameterIn(name=p.name, learned=False) for p in GAIT_PARAMETERS]
        return [*self.parameters, *(p for p in fixed if p.name not in given)]

    def engine_spec(self) -> EngineSpec:
        """The engine's spec; a rule it breaks raises SpecError at the field's body path."""
        try:
            return EngineSpec(
                algorithm=self.algorithm,
                parameters=tuple(_engine_parameter(p) for p in self.complete_parameters()),
                eta=self.eta,
                eta_mode=self.eta_mode,
                Lambda=self.Lambda,
                n_iter=self.n_iter,
                T_r=self.T_r,
                PR_start=self.PR_start,
                forgetting=self.forgetting,
                split=self.split,
                relevance=self.relevance,
                null_quantile=self.null_quantile,
                null_draws=self.null_draws,
                one_freeze_per_iteration=self.one_freeze_per_iteration,
                min_policies=self.min_policies,
            )
        except EngineSpecError as error:
            raise SpecError(self._loc(error.field), error.message) from error

    def _loc(self, engine_field: str) -> tuple[str | int, ...]:
        """Map the engine's "parameters.X_tot.eps" to the body path parameters.<index>.eps."""
        head, *rest = engine_field.split(".")
        if head != "parameters" or not rest:
            return (head, *rest)
        names = [p.name for p in self.parameters]
        if rest[0] in names:
            return ("parameters", names.index(rest[0]), *rest[1:])
        return ("parameters", *rest)


def rewalk_count(spec_json: dict[str, object], robot_kind: str) -> int:
    """Re-walks of each X^i of a stored spec: as given, else DEFAULT_REWALKS simulated and none
    real (specs stored before re-walks existed have none given)."""
    given = spec_json.get("rewalks")
    if isinstance(given, int):
        return given
    return DEFAULT_REWALKS if robot_kind == "simulated" else 0


def _base(name: str) -> str:
    table = gait_parameter(name)
    return table.name if table is not None else name


def _engine_parameter(p: ParameterIn) -> ParameterSpec:
    assert p.lower is not None and p.upper is not None
    assert p.initial is not None and p.eps is not None
    return ParameterSpec(p.name, p.lower, p.upper, p.initial, p.eps, p.learned)
