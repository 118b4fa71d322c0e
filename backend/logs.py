"""Logging of the server: no token reaches a log line.

``log_config()`` is uvicorn's default logging configuration with ``RedactTokens`` on every
handler: the access log's request path keeps its query parameters but a ``token`` parameter's
value is replaced by ``<redacted>``, and anything that looks like a StrideLab token (``sl_...``,
``slp_...``) in any record is replaced too, after percent-decoding the record (so a viewer URL's
encoded file URL, or an encoded parameter name, hides no token; such a line is logged decoded)."""

from __future__ import annotations

import copy
import logging
import re
from typing import Any
from urllib.parse import unquote

REDACTED = "<redacted>"
_TOKEN_PARAM = re.compile(r"((?:^|[?&;])(?:token|access_token)=)[^&;\s\"']*", re.IGNORECASE)
# No word boundary: a token may follow any character (``...%3Dslp_...`` before decoding).
_TOKEN_TEXT = re.compile(r"slp?_[A-Za-z0-9_\-]{8,}")
DECODE_ROUNDS = 4  # percent-decoding repeated: a URL inside a URL, encoded twice or more


def _decoded(text: str) -> str:
    """``text`` percent-decoded until nothing changes (at most ``DECODE_ROUNDS`` times)."""
    for _ in range(DECODE_ROUNDS):
        if "%" not in text:
            break
        decoded = unquote(text)
        if decoded == text:
            break
        text = decoded
    return text


def redact(text: str) -> str:
    """``text`` percent-decoded, with token query values (the key encoded or not) and
    token-like words replaced by ``<redacted>``: a token hidden by any encoding is found."""
    text = _decoded(text)
    return _TOKEN_TEXT.sub(REDACTED, _TOKEN_PARAM.sub(rf"\g<1>{REDACTED}", text))


class RedactTokens(logging.Filter):
    """Rewrites a record so that it holds no token (never drops one)."""

    def filter(self, record: logging.LogRecord) -> bool:
        args = record.args
        if record.name == "uvicorn.access" and isinstance(args, tuple) and len(args) == 5:
            # uvicorn's AccessFormatter unpacks (client, method, path, http version, status).
            record.args = tuple(redact(a) if isinstance(a, str) else a for a in args)
            return True
        message = record.getMessage()
        cleaned = redact(message)
        if cleaned != message:
            record.msg, record.args = cleaned, None
        if record.exc_info and record.exc_text is None and record.exc_info[0] is not None:
            record.exc_text = redact(logging.Formatter().formatException(record.exc_info))
        return True


def log_config() -> dict[str, Any]:
    """uvicorn's LOGGING_CONFIG, every handler filtered by RedactTokens; the server's own
    loggers (``stridelab.*``) go to the same handler as uvicorn's."""
    from uvicorn.config import LOGGING_CONFIG

    config = copy.deepcopy(LOGGING_CONFIG)
    config["filters"] = {"redact_tokens": {"()": "backend.logs.RedactTokens"}}
    for handler in config["handlers"].values():
        handler["filters"] = ["redact_tokens"]
    config["loggers"]["stridelab"] = {"handlers": ["default"], "level": "INFO", "propagate": False}
    return dict(config)
