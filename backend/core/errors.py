"""Errors the services raise; backend.main maps each to an HTTP status."""

from __future__ import annotations


class BodyError(ValueError):
    """A request-body field breaks a rule (422); ``loc`` is its path in the body."""

    def __init__(self, loc: tuple[str | int, ...], message: str) -> None:
        super().__init__(f"{'.'.join(map(str, loc))}: {message}")
        self.loc = loc
        self.message = message


class Conflict(Exception):
    """The state of a resource does not allow the request (409)."""
