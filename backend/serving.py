"""How uvicorn runs the server: its connection limits and timeouts, in one place.

``stridelab serve`` and ``stridelab lab`` pass ``uvicorn_options(settings)`` to ``uvicorn.run``
(docs/server.md, Limits): a header-read timeout (uvicorn has none: a client that never finishes
its headers would hold its connection forever), keep-alive, the header size, the connections of
one process, which proxies are believed, and the logging (tokens redacted).
"""

from __future__ import annotations

import asyncio
import resource
from typing import Any

from uvicorn.protocols.http.h11_impl import H11Protocol

from backend.core.config import Settings, get_settings
from backend.logs import log_config

MAX_HEADER_BYTES = 16 * 1024  # request line and headers together (h11's incomplete event size)
FD_HEADROOM = 256  # descriptors beyond the connections: the database pools, files, the listener


class HeaderTimedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol, closing a connection whose request line and headers are not all
    in within ``header_read_s`` (from the connection's start, or the end of its last answer)."""

    _header_timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm_header_timer()

    def handle_events(self) -> None:
        super().handle_events()
        if self.cycle is not None and not self.cycle.response_complete:
            self._cancel_header_timer()  # a request is in: the body has its own timeout

    def on_response_complete(self) -> None:
        super().on_response_complete()
        self._arm_header_timer()

    def connection_lost(self, exc: Exception | None) -> None:
        self._cancel_header_timer()
        super().connection_lost(exc)

    def _arm_header_timer(self) -> None:
        self._cancel_header_timer()
        if not self.transport.is_closing():
            timeout_s = get_settings().header_read_s
            self._header_timer = self.loop.call_later(timeout_s, self._headers_too_slow)

    def _cancel_header_timer(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def _headers_too_slow(self) -> None:
        self._header_timer = None
        if self.cycle is None or self.cycle.response_complete:
            self.transport.close()


def raise_fd_limit(connections: int) -> None:
    """Raise this process's open-file limit (inherited by its server processes) to hold
    ``connections`` plus headroom, as far as the hard limit allows."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    wanted = connections + FD_HEADROOM
    if hard != resource.RLIM_INFINITY:
        wanted = min(wanted, hard)
    if wanted > soft:
        resource.setrlimit(resource.RLIMIT_NOFILE, (wanted, hard))


def uvicorn_options(settings: Settings) -> dict[str, Any]:
    """``uvicorn.run``'s keyword arguments for the limits and timeouts of ``settings``."""
    raise_fd_limit(settings.max_connections)
    proxies = [ip.strip() for ip in settings.forwarded_allow_ips.split(",") if ip.strip()]
    return {
        "http": HeaderTimedH11Protocol,
        "limit_concurrency": settings.max_connections,
        "timeout_keep_alive": settings.keep_alive_s,
        "h11_max_incomplete_event_size": MAX_HEADER_BYTES,
        "proxy_headers": bool(proxies),
        "forwarded_allow_ips": proxies or None,
        "log_config": log_config(),
    }
