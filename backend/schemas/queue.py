"""What workers send and receive: the contract of sim_worker.contract, and the trial's status in
the server's answers."""

from __future__ import annotations

from sim_worker.contract import (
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
    status: str


class ResultOut(ResultAnswer, LeaseOut):
    pass
