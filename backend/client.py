"""The Python client of the StrideLab REST API (used by the CLI and the simulation worker)."""

from __future__ import annotations

import base64
import json
from collections.abc import Iterator
from types import TracebackType
from typing import Any, Literal, Self

import httpx

DEFAULT_TIMEOUT_S = 30.0


class ApiError(Exception):
    """A 4xx/5xx answer; ``detail`` is the server's explanation."""

    def __init__(self, status_code: int, detail: Any) -> None:
        super().__init__(f"HTTP {status_code}: {detail}")
        self.status_code = status_code
        self.detail = detail


class Client:
    """``Client(server, token)``; ``Client.login(server, user, password)`` for a password."""

    def __init__(self, server: str, token: str | None = None, timeout_s: float = DEFAULT_TIMEOUT_S):
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.http = httpx.Client(base_url=server.rstrip("/"), headers=headers, timeout=timeout_s)

    @classmethod
    def login(cls, server: str, username: str, password: str) -> Client:
        client = cls(server)
        answer = client._call(
            "POST", "/api/auth/login", json={"username": username, "password": password}
        )
        client.http.headers["Authorization"] = f"Bearer {answer['access_token']}"
        return client

    def close(self) -> None:
        self.http.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _call(self, method: str, path: str, **kwargs: Any) -> Any:
        return self._answer(self.http.request(method, path, **kwargs))

    @staticmethod
    def _answer(response: httpx.Response) -> Any:
        if response.status_code >= 400:
            try:
                detail = response.json().get("detail", response.text)
            except ValueError:
                detail = response.text
            raise ApiError(response.status_code, detail)
        if response.headers.get("content-type", "").startswith("application/json"):
            return response.json()
        return response.content

    # -- campaigns -----------------------------------------------------------------------------

    def create_campaign(self, spec: dict[str, Any], *, start: bool = False) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST", "/api/campaigns", json=spec, params={"start": str(start).lower()}
        )
        return result

    def campaigns(self) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", "/api/campaigns")
        return result

    def campaign(self, campaign_id: int) -> dict[str, Any]:
        result: dict[str, Any] = self._call("GET", f"/api/campaigns/{campaign_id}")
        return result

    def control(
        self, campaign_id: int, action: Literal["start", "pause", "resume", "cancel"]
    ) -> dict[str, Any]:
        result: dict[str, Any] = self._call("POST", f"/api/campaigns/{campaign_id}/{action}")
        return result

    def iterations(self, campaign_id: int) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", f"/api/campaigns/{campaign_id}/iterations")
        return result

    def iterations_and_cursor(self, campaign_id: int) -> tuple[list[dict[str, Any]], int]:
        """The iterations and the last event id before they were read (X-Last-Event-Id)."""
        response = self.http.get(f"/api/campaigns/{campaign_id}/iterations")
        rows: list[dict[str, Any]] = self._answer(response)
        return rows, int(response.headers["X-Last-Event-Id"])

    def runs(self, campaign_id: int) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call("GET", f"/api/campaigns/{campaign_id}/runs")
        return result

    def trials(self, campaign_id: int, **filters: Any) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call(
            "GET", f"/api/campaigns/{campaign_id}/trials", params=filters
        )
        return result

    def export(self, campaign_id: int, kind: Literal["csv", "json"]) -> bytes:
        response = self.http.get(f"/api/campaigns/{campaign_id}/export.{kind}")
        if response.status_code >= 400:
            raise ApiError(response.status_code, response.text)
        return response.content

    def recording(self, trial_id: int) -> bytes:
        data: bytes = self._call("GET", f"/api/trials/{trial_id}/recording")
        return data

    def events(
        self, campaign_id: int | None = None, after: int | None = None
    ) -> Iterator[dict[str, Any]]:
        """Server-sent events as dicts (``kind``, ``campaign_id``, ...), until the caller stops."""
        path = "/api/events" if campaign_id is None else f"/api/campaigns/{campaign_id}/events"
        params = {} if after is None else {"after": after}
        with self.http.stream("GET", path, params=params, timeout=None) as response:
            if response.status_code >= 400:
                raise ApiError(response.status_code, response.read().decode())
            for line in response.iter_lines():
                if line.startswith("data: "):
                    yield json.loads(line[len("data: ") :])

    # -- the worker side of the queue ----------------------------------------------------------

    def register_worker(self, name: str, hostname: str) -> int:
        answer = self._call("POST", "/api/workers", json={"name": name, "hostname": hostname})
        return int(answer["id"])

    def claim(self, worker_id: int, limit: int = 1) -> list[dict[str, Any]]:
        result: list[dict[str, Any]] = self._call(
            "POST", "/api/queue/claim", json={"worker_id": worker_id, "limit": limit}
        )
        return result

    def heartbeat(self, trial_id: int, lease_id: str) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST", f"/api/queue/trials/{trial_id}/heartbeat", json={"lease_id": lease_id}
        )
        return result

    def submit_result(
        self,
        trial_id: int,
        lease_id: str,
        metrics: dict[str, Any],
        recording: bytes | None,
        claim_for_worker: int | None = None,
    ) -> dict[str, Any]:
        """Upload a result; with ``claim_for_worker``, its answer's ``claimed`` holds the
        worker's next trial (leased in the same transaction), if there is one."""
        body: dict[str, Any] = {
            "lease_id": lease_id,
            "metrics": metrics,
            "recording_b64": base64.b64encode(recording).decode() if recording else None,
        }
        if claim_for_worker is not None:
            body["claim"] = {"worker_id": claim_for_worker, "limit": 1}
        result: dict[str, Any] = self._call(
            "POST", f"/api/queue/trials/{trial_id}/result", json=body
        )
        return result

    def report_failure(self, trial_id: int, lease_id: str, error: str) -> dict[str, Any]:
        body = {"lease_id": lease_id, "error": error[:4000]}
        result: dict[str, Any] = self._call(
            "POST", f"/api/queue/trials/{trial_id}/failure", json=body
        )
        return result

    def release(self, trial_id: int, lease_id: str) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST", f"/api/queue/trials/{trial_id}/release", json={"lease_id": lease_id}
        )
        return result
