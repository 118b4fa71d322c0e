"""What workers send and receive: the contract of sim_worker.worker.contract, and the trial's status
in the server's answers."""

from __future__ import annotations

from backend.db.enums import TrialStatus
from sim_worker.worker.contract import (
    ClaimedTrial,
    ClaimRequest,
    FailureRequest,
    LeaseAnswer,
    LeaseRequest,
    ResultAnswer,
    ResultRequest,
    WorkerMetrics,
    WorkerRegister,
)

__all__ = [
    "ClaimRequest",
    "ClaimedTrial",
    "FailureRequest",
    "LeaseOut",
    "LeaseRequest",
    "ResultOut",
    "ResultRequest",
    "WorkerMetrics",
    "WorkerRegister",
]


class LeaseOut(LeaseAnswer):
    status: TrialStatus


class ResultOut(ResultAnswer, LeaseOut):
    pass
