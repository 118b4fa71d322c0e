"""The sim-to-real hand-off: a real campaign made from a finished simulated one."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool

from backend.schemas.common import Id, Index, Line, Text
from backend.schemas.spec import (
    Eta,
    IterationCount,
    LambdaCount,
    NullQuantile,
    RealScoring,
    Relevance,
    Seed,
    TaskIn,
    Threshold,
)


class TwinIn(BaseModel):
    """A twin to register the robot as: the server draws its profile from ``seed``
    (sim_worker.simulation.twin.draw_twin; docs/real-robot.md, "Twins")."""

    model_config = ConfigDict(extra="forbid")

    seed: Seed = Field(description="the twin's unit: the same seed, the same twin")
    asymmetric: StrictBool = Field(
        description="draw the two legs' servo responses apart (the paper's section 6.2); "
        "false: both legs share one response per joint"
    )


def _straight_walk() -> TaskIn:
    return TaskIn(kind="line", duration_s=20.0)


class HandoffIn(BaseModel):
    """Section 6.2: start from a simulated run's best parameters, learn its relevant ones on the
    robot, with chosen parameters split into ``<name>_left`` / ``<name>_right``."""

    model_config = ConfigDict(extra="forbid")

    source_campaign_id: Id = Field(description="a finished simulated campaign")
    run_key: Index | None = Field(
        default=None,
        description="the run whose best set to start from; default: the campaign's best set "
        "(its best re-walked X^i)",
    )
    name: Line | None = Field(default=None, min_length=1, max_length=200)
    learn: list[Annotated[Line, Field(max_length=64)]] | None = Field(
        default=None,
        min_length=1,
        max_length=64,
        description="parameters to learn; default: those the run kept relevant at its end",
    )
    split: list[Annotated[Line, Field(max_length=64)]] = Field(
        default_factory=list,
        max_length=64,
        description="parameters to split into _left / _right copies",
    )
    algorithm: Literal["pg", "pgpr"] = "pg"
    eta: Eta = 0.05
    Lambda: LambdaCount = 2
    n_iter: IterationCount = 6
    task: TaskIn = Field(default_factory=_straight_walk)
    real: RealScoring = Field(default_factory=RealScoring)
    seed: Seed = 1
    # Left out: the lab's defaults (the campaign spec's), not the source's: a fixed T_r of the
    # simulated fitness means nothing on the real robot's scale.
    relevance: Relevance | None = Field(default=None, description="default: the lab's rule")
    T_r: Threshold | None = Field(
        default=None, description="rule 'fixed', the real fitness's units"
    )
    null_quantile: NullQuantile | None = None
    start: StrictBool = Field(default=False, description="start the real campaign at once")


class RobotPatch(BaseModel):
    """Edit a robot's notes, retire it (no new campaign names it) or bring it back."""

    model_config = ConfigDict(extra="forbid")

    notes: Text | None = Field(default=None, max_length=4000)
    retired: StrictBool | None = None
