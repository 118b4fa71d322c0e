"""The worker's side of the trial queue over HTTP, in the contract's types."""

from __future__ import annotations

from sim_worker.worker.contract import (
    ClaimedTrial,
    ClaimRequest,
    FailureRequest,
    LeaseRequest,
    ResultAnswer,
    ResultRequest,
    WorkerRegister,
)
from sim_worker.worker.http_api import HttpApi


class QueueClient(HttpApi):
    """``QueueClient(server, worker_token)``."""

    def register_worker(self, name: str, hostname: str) -> int:
        body = WorkerRegister(name=name, hostname=hostname)
        return int(self._call("POST", "/api/workers", json=body.model_dump())["id"])

    def claim(self, request: ClaimRequest) -> list[ClaimedTrial]:
        answer = self._call("POST", "/api/queue/claim", json=request.model_dump())
        return [ClaimedTrial.model_validate(trial) for trial in answer]

    def heartbeat(self, trial_id: int, lease_id: str) -> None:
        self._lease_call(trial_id, "heartbeat", LeaseRequest(lease_id=lease_id))

    def submit_result(self, trial_id: int, result: ResultRequest) -> ResultAnswer:
        """Upload a result; with ``result.claim``, the answer's ``claimed`` holds the worker's
        next trials (leased right after the result is taken), if there are any."""
        path = f"/api/queue/trials/{trial_id}/result"
        return ResultAnswer.model_validate(self._call("POST", path, json=result.model_dump()))

    def report_failure(self, trial_id: int, lease_id: str, error: str) -> None:
        self._lease_call(trial_id, "failure", FailureRequest(lease_id=lease_id, error=error[:4000]))

    def release(self, trial_id: int, lease_id: str) -> None:
        self._lease_call(trial_id, "release", LeaseRequest(lease_id=lease_id))

    def _lease_call(self, trial_id: int, action: str, body: LeaseRequest | FailureRequest) -> None:
        self._call("POST", f"/api/queue/trials/{trial_id}/{action}", json=body.model_dump())
