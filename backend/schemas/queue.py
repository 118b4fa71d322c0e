"""What workers send and receive."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

MAX_RECORDING_B64_CHARS = 64 * 1024 * 1024


class WorkerRegister(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=128)
    hostname: str = Field(default="", max_length=255)


class ClaimRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    worker_id: int = Field(ge=1, le=2**63 - 1)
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
    lease_id: str = Field(min_length=1, max_length=36)


class LeaseOut(BaseModel):
    trial_id: int
    lease_expires_at: datetime | None
    status: str


class ResultRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: str = Field(min_length=1, max_length=36)
    metrics: dict[str, float | bool | None] = Field(description="must hold a finite fitness")
    recording_b64: str | None = Field(
        default=None, max_length=MAX_RECORDING_B64_CHARS, description="Recording.to_bytes()"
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
    lease_id: str = Field(min_length=1, max_length=36)
    error: str = Field(min_length=1, max_length=4000)
