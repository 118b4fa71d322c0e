"""The Python client of the StrideLab REST API for the CLI and scripts (the worker has its own,
sim_worker.worker.queue_client, on the same HTTP base)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any, Literal

from sim_worker.worker.http_api import ApiError, HttpApi

__all__ = ["ApiError", "Client"]


class Client(HttpApi):
    """``Client(server, token)``; ``Client.login(server, user, password)`` for a password."""

    @classmethod
    def login(cls, server: str, username: str, password: str) -> Client:
        client = cls(server)
        answer = client._call(
            "POST", "/api/auth/login", json={"username": username, "password": password}
        )
        client.http.headers["Authorization"] = f"Bearer {answer['access_token']}"
        return client

    # -- your account --------------------------------------------------------------------------

    def change_password(self, current: str, new: str) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST",
            "/api/auth/password",
            json={"current_password": current, "new_password": new},
        )
        return result

    def logout(self) -> dict[str, Any]:
        result: dict[str, Any] = self._call("POST", "/api/auth/logout")
        return result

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

    def eta(self, campaign_id: int) -> dict[str, Any]:
        result: dict[str, Any] = self._call("GET", f"/api/campaigns/{campaign_id}/eta")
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
