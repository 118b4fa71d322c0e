"""The HTTP base of StrideLab's Python clients: a bearer token, JSON in and out, 4xx/5xx as
ApiError. The worker's queue client (sim_worker.worker.queue_client) and the CLI's client
(backend.client) build on it."""

from __future__ import annotations

from types import TracebackType
from typing import Any, Self

import httpx

DEFAULT_TIMEOUT_S = 30.0


class ApiError(Exception):
    """A 4xx/5xx answer; ``detail`` is the server's explanation."""

    def __init__(self, status_code: int, detail: Any) -> None:
        super().__init__(f"HTTP {status_code}: {detail}")
        self.status_code = status_code
        self.detail = detail


class HttpApi:
    """``HttpApi(server, token)``: one keep-alive connection pool to the server."""

    def __init__(self, server: str, token: str | None = None, timeout_s: float = DEFAULT_TIMEOUT_S):
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.http = httpx.Client(base_url=server.rstrip("/"), headers=headers, timeout=timeout_s)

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
        """The answer's JSON (or bytes); ApiError for a 4xx or 5xx."""
        if response.status_code >= 400:
            try:
                detail = response.json().get("detail", response.text)
            except ValueError:
                detail = response.text
            raise ApiError(response.status_code, detail)
        if response.headers.get("content-type", "").startswith("application/json"):
            return response.json()
        return response.content
