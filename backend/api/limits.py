"""Request bodies bounded before they are read (pure ASGI middleware).

A body larger than its route class allows is a 413 as soon as that is known: at once from its
``Content-Length``, else (chunked) when the bytes received pass the bound, without reading
further. A body whose next part takes longer than ``body_read_s`` is a 408. Route classes: a
worker's result (the contract's ``recording_b64`` bound and room for the rest), every other
request (``json_body_bytes``)."""

from __future__ import annotations

import asyncio
import json
import re

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from sim_worker.worker.contract import MAX_RECORDING_B64_CHARS

RESULT_PATH = re.compile(r"^/api/queue/trials/[^/]+/result$")
RESULT_BODY_BYTES = MAX_RECORDING_B64_CHARS + 256 * 1024  # the recording, metrics and claim


def body_limit(path: str, json_body_bytes: int) -> int:
    """The largest body a request to ``path`` may send."""
    return RESULT_BODY_BYTES if RESULT_PATH.match(path) else json_body_bytes


async def _answer(send: Send, status: int, message: str) -> None:
    body = json.dumps({"detail": message}).encode()
    headers = [(b"content-type", b"application/json"), (b"connection", b"close")]
    headers.append((b"content-length", str(len(body)).encode()))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class BodyLimit:
    """413 for a body over its route's bound, 408 for one that stalls (see the module)."""

    def __init__(self, app: ASGIApp, json_body_bytes: int, body_read_s: float) -> None:
        self.app = app
        self.json_body_bytes = json_body_bytes
        self.body_read_s = body_read_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = body_limit(str(scope.get("path", "")), self.json_body_bytes)
        too_large = f"the request body is larger than {limit} bytes, this route's limit"
        for name, value in scope.get("headers", []):
            if name == b"content-length" and value.isdigit() and int(value) > limit:
                await _answer(send, 413, too_large)
                return
        received, body_done, answered = 0, False, False

        async def bounded_receive() -> Message:
            nonlocal received, body_done, answered
            if answered:
                return {"type": "http.disconnect"}
            if body_done:  # past the body: waiting for the client to leave (an SSE stream)
                return await receive()
            try:
                message = await asyncio.wait_for(receive(), self.body_read_s)
            except TimeoutError:
                answered = True
                await _answer(send, 408, f"no part of the request body for {self.body_read_s} s")
                return {"type": "http.disconnect"}
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                body_done = not message.get("more_body", False)
                if received > limit:
                    answered = True
                    await _answer(send, 413, too_large)
                    return {"type": "http.disconnect"}
            return message

        async def guarded_send(message: Message) -> None:
            if not answered:
                await send(message)

        try:
            await self.app(scope, bounded_receive, guarded_send)
        except Exception:
            if not answered:
                raise  # else: the app only saw the client "leave" after the answer
