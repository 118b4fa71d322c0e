"""What workers send and receive."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from backend.db.enums import TrialStatus
from backend.schemas.common import Id, Line, Text
from sim_worker.metrics import TrialMetrics

MAX_RECORDING_B64_CHARS = 64 * 1024 * 1024


class WorkerRegister(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: Line = Field(min_length=1, max_length=128)
    hostname: Line = Field(default="", max_length=255)


class ClaimRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    worker_id: Id
    limit: int = Field(default=1, ge=1, le=64)


class ClaimedTrial(BaseModel):
    trial_id: int
    lease_id: str
    attempt: int
    lease_expires_at: datetime
    lease_s: float
    campaign_id: int
    run_key: int
    iteration: int
    policy_index: int
    seed: int
    values: dict[str, float]
    task: dict[str, Any]
    weights: dict[str, float]


class LeaseRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: Line = Field(min_length=1, max_length=36)


class LeaseOut(BaseModel):
    trial_id: int
    lease_expires_at: datetime | None
    status: TrialStatus


class WorkerMetrics(TrialMetrics):
    """A worker's metrics: exactly sim_worker's TrialMetrics (its fields, whatever they become),
    every one typed strictly (no "1.0" for a number, no "no" for a bool) and every number finite."""

    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="forbid")


class ResultRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: Line = Field(min_length=1, max_length=36)
    metrics: WorkerMetrics
    recording_b64: str | None = Field(
        default=None,
        max_length=MAX_RECORDING_B64_CHARS,
        pattern=r"^[A-Za-z0-9+/]*={0,2}$",
        description="Recording.to_bytes(), base64",
    )
    claim: ClaimRequest | None = Field(
        default=None, description="also lease the worker's next trials, in the same transaction"
    )


class ResultOut(LeaseOut):
    claimed: list[ClaimedTrial] = Field(
        default_factory=list, description="the next trials, when the result asked to claim them"
    )


class FailureRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: Line = Field(min_length=1, max_length=36)
    error: Text = Field(min_length=1, max_length=4000)
