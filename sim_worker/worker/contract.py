"""The messages between the server's trial queue and a worker, defined once.

The server (backend.api.routes.queue, backend.queue.leases), the HTTP worker
(sim_worker.worker.runner) and the local runner (backend.queue.local_run) all speak these models,
and ``run_claimed`` is the one function that runs a claimed trial. They live here, below the server,
so that a worker needs nothing of backend; the server's OpenAPI schema publishes them.
"""

from __future__ import annotations

import base64
from datetime import datetime
from typing import TYPE_CHECKING, Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, StrictFloat

from sim_worker.simulation.metrics import FitnessWeights, TrialMetrics
from sim_worker.simulation.tasks import Task

if (
    TYPE_CHECKING
):  # sim_worker.simulation.trial imports MuJoCo: only the processes that walk need it
    from sim_worker.simulation.trial import TrialOutcome


def _json_integer(value: object) -> object:
    """A JSON integer, as JSON Schema counts them (804.0 is one), never a boolean or a string."""
    if isinstance(value, bool | str | bytes):
        raise ValueError("must be a JSON integer, not a boolean or a string")
    return value


# An integer in a request body (pydantic alone would take true for 1 and "7" for 7). It goes
# after the field's bounds in Annotated[int, Field(...), JSON_INTEGER]: bounds after a validator
# fall out of the JSON schema.
JSON_INTEGER = BeforeValidator(_json_integer)
# Every id is below 2^53: the largest integers a double holds exactly (JavaScript's
# Number.MAX_SAFE_INTEGER is 2^53 - 1), so the dashboard and any client that reads JSON numbers
# as doubles reads every id, and the bound itself, exactly (a BIGINT would hold 2^63 - 1, but the
# OpenAPI schema writes bounds as doubles, and 2^63 - 1 as a double is 2^63).
ID_BOUND = 2**53
# A database id in a request body: a JSON integer (no boolean, no string), 1 .. 2^53 - 1.
Id = Annotated[int, Field(ge=1, lt=ID_BOUND), JSON_INTEGER]
# One line of text: no control characters (NUL included).
LINE_PATTERN = r"^[^\x00-\x1f\x7f]*$"
Line = Annotated[str, Field(pattern=LINE_PATTERN)]
# Free text: tabs and line breaks, but no other control characters (NUL included).
TEXT_PATTERN = r"^[^\x00-\x08\x0b\x0c\x0e-\x1f\x7f]*$"
Text = Annotated[str, Field(pattern=TEXT_PATTERN)]
LeaseId = Annotated[str, Field(min_length=1, max_length=36, pattern=LINE_PATTERN)]

MAX_RECORDING_B64_CHARS = 64 * 1024 * 1024
# Exactly what base64.b64decode(validate=True) takes: groups of four, padded at the end.
BASE64_PATTERN = r"^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/]{2}==|[A-Za-z0-9+/]{3}=)?$"
MAX_CLAIM_WAIT_S = 25.0  # below the clients' 30 s read timeout


class WorkerRegister(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: Line = Field(min_length=1, max_length=128)
    hostname: Line = Field(default="", max_length=255)


class ClaimRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    worker_id: Id
    limit: Annotated[int, Field(ge=1, le=64), JSON_INTEGER] = 1
    wait_s: StrictFloat = Field(
        default=0.0,
        ge=0.0,
        le=MAX_CLAIM_WAIT_S,
        allow_inf_nan=False,
        description="when nothing is queued, wait on the server up to this long for a trial",
    )


class ClaimedTrial(BaseModel):
    """One leased trial: what to walk, and the lease to report it under."""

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
    task: Task
    weights: FitnessWeights


class LeaseRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: LeaseId


class LeaseAnswer(BaseModel):
    trial_id: int
    lease_expires_at: datetime | None


class WorkerMetrics(TrialMetrics):
    """A worker's metrics: exactly TrialMetrics (its fields, whatever they become), every one
    typed strictly (no "1.0" for a number, no "no" for a bool) and every number finite."""

    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="forbid")


class ResultRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: LeaseId
    metrics: WorkerMetrics
    recording_b64: str | None = Field(
        default=None,
        max_length=MAX_RECORDING_B64_CHARS,
        pattern=BASE64_PATTERN,
        description="Recording.to_bytes(), base64",
    )
    claim: ClaimRequest | None = Field(
        default=None,
        description="also lease the worker's next trials, in the same request (after the result)",
    )


class ResultAnswer(LeaseAnswer):
    claimed: list[ClaimedTrial] = Field(
        default_factory=list, description="the next trials, when the result asked to claim them"
    )


class FailureRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lease_id: LeaseId
    error: Text = Field(min_length=1, max_length=4000)


def run_claimed(claimed: ClaimedTrial) -> TrialOutcome:
    """Run one claimed trial exactly as the server described it."""
    from sim_worker.simulation.trial import run_trial

    return run_trial(claimed.values, claimed.task, seed=claimed.seed, weights=claimed.weights)


def result_request(
    lease_id: str, outcome: TrialOutcome, claim: ClaimRequest | None = None
) -> ResultRequest:
    """The upload of a walked trial (``claim``: lease the next trials in the same request)."""
    recording = base64.b64encode(outcome.recording.to_bytes()).decode()
    metrics = WorkerMetrics.model_validate(outcome.metrics.model_dump())
    return ResultRequest(lease_id=lease_id, metrics=metrics, recording_b64=recording, claim=claim)
