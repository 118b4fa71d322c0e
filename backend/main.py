"""The FastAPI application: routers, error handlers, the dashboard and viser's client."""

from __future__ import annotations

import asyncio
import contextlib
import importlib.util
import logging
import re
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import Depends, FastAPI, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.middleware.gzip import GZipMiddleware
from fastapi.responses import JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from sqlalchemy.exc import DataError, DBAPIError
from sqlalchemy.exc import TimeoutError as SQLAlchemyTimeoutError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import compile_path
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from backend.api.deps import known_query_only
from backend.api.docs import install_docs
from backend.api.limits import BodyLimit
from backend.api.openapi import UNAVAILABLE_DOC, document_errors
from backend.api.routes import (
    auth,
    campaigns,
    events,
    examples,
    operator,
    queue,
    robots,
    studies,
    trials,
    users,
    workers,
)
from backend.core.config import Settings, get_settings
from backend.core.errors import BodyError, Conflict
from backend.db.migrate import upgrade
from backend.db.session import (
    SESSION_SLOTS,
    check_writable,
    database_unavailable,
    session_scope,
)
from backend.engine import EngineError
from backend.queue import leases as queue_service
from backend.queue.wake import start_listener
from backend.services import auth as auth_service
from backend.services import campaigns as campaign_service

log = logging.getLogger("stridelab.server")
NUMERIC_OUT_OF_RANGE = "22003"  # PostgreSQL's numeric_value_out_of_range

ROUTERS = (
    auth,
    users,
    campaigns,
    studies,
    examples,
    events,
    trials,
    queue,
    workers,
    robots,
    operator,
)
PLAYBACK_MODULE = "backend.api.routes.playback"


def viser_client_dir() -> Path | None:
    """viser's prebuilt web client, shipped inside the installed package."""
    spec = importlib.util.find_spec("viser")
    if spec is None or spec.origin is None:
        return None
    build = Path(spec.origin).parent / "client" / "build"
    return build if build.is_dir() else None


def is_api_path(path: str) -> bool:
    return path == "/api" or path.startswith("/api/")


def allowed_methods(scope: Scope) -> set[str]:
    """The methods of the API's operations on ``scope``'s path (read off the OpenAPI schema
    once per app)."""
    app = scope["app"]
    operations: list[tuple[re.Pattern[str], set[str]]] | None = getattr(
        app.state, "api_operations", None
    )
    if operations is None:
        paths = app.openapi()["paths"]
        operations = [(compile_path(p)[0], {m.upper() for m in ops}) for p, ops in paths.items()]
        app.state.api_operations = operations
    path = str(scope.get("path", ""))
    return {method for regex, methods in operations if regex.match(path) for method in methods}


class SpaStaticFiles(StaticFiles):
    """The built dashboard; an unknown non-API path gets index.html (client-side routing).
    Any path under /api that no route answers is a JSON 404, never the dashboard."""

    async def get_response(self, path: str, scope: Scope) -> Any:
        if is_api_path(str(scope.get("path", ""))):
            if allowed_methods(scope):  # a route of another method: 405, as without a mount
                raise StarletteHTTPException(status.HTTP_405_METHOD_NOT_ALLOWED)
            raise StarletteHTTPException(status.HTTP_404_NOT_FOUND)
        try:
            return await super().get_response(path, scope)
        except StarletteHTTPException as error:
            if error.status_code != 404 or path.startswith("api/"):
                raise
            return await super().get_response("index.html", scope)


# Content-Security-Policy of every answer: the dashboard is a same-origin bundle (React sets
# inline style attributes). viser's shipped client (/viser/) is one self-extracting page: an
# inline script unpacks and evaluates its bundle, compiles WebAssembly and starts workers from
# blob: URLs, so its pages get a policy that allows that, still same-origin only.
_COMMON_CSP = (
    "default-src 'self'",
    "img-src 'self' data: blob:",
    "font-src 'self' data: blob:",
    "frame-ancestors 'self'",
    "object-src 'none'",
    "base-uri 'self'",
    "form-action 'self'",
)
CONTENT_SECURITY_POLICY = "; ".join(
    (
        *_COMMON_CSP,
        "script-src 'self'",
        "style-src 'self' 'unsafe-inline'",
        "connect-src 'self'",
        "frame-src 'self'",
        "worker-src 'self'",
    )
)
VISER_CONTENT_SECURITY_POLICY = "; ".join(
    (
        *_COMMON_CSP,
        "script-src 'self' 'unsafe-inline' 'unsafe-eval' 'wasm-unsafe-eval' blob: data:",
        "style-src 'self' 'unsafe-inline' blob: data:",
        "connect-src 'self' data: blob:",
        "worker-src 'self' blob: data:",
        # An opaque origin wherever it opens (the dashboard's frame, a full-screen tab): the
        # client never reads the dashboard's storage (the log-in token).
        "sandbox allow-scripts",
    )
)
SECURITY_HEADERS: tuple[tuple[bytes, bytes], ...] = (
    (b"content-security-policy", CONTENT_SECURITY_POLICY.encode()),
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"SAMEORIGIN"),  # the dashboard frames /viser/ (same origin)
    (b"referrer-policy", b"no-referrer"),
)


def security_headers(path: str) -> tuple[tuple[bytes, bytes], ...]:
    """SECURITY_HEADERS, with viser's policy for its client's pages."""
    if path == "/viser" or path.startswith("/viser/"):
        csp = (b"content-security-policy", VISER_CONTENT_SECURITY_POLICY.encode())
        return (csp, *SECURITY_HEADERS[1:])
    return SECURITY_HEADERS


class SecurityHeaders:
    """Adds the security headers to every HTTP answer (pure ASGI: streams are not buffered)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                names = {name.lower() for name, _ in message.get("headers", [])}
                wanted = security_headers(str(scope.get("path", "")))
                extra = [(n, v) for n, v in wanted if n not in names]
                message["headers"] = [*message.get("headers", []), *extra]
            await send(message)

        await self.app(scope, receive, send_with_headers)


# A rule that spans fields names its field first ("radius_m: must be at least 0.2 m", the
# convention of sim_worker's Task and gait): the error is located at that field.
_NAMED_FIELD = re.compile(r"^(?:Value error, )?([A-Za-z_]\w*): (.+)$", re.DOTALL)


def _located(error: Any) -> dict[str, Any]:
    loc, msg = list(error["loc"]), str(error["msg"])
    if error["type"] == "value_error":
        named = _NAMED_FIELD.match(msg)
        if named is not None:
            loc.append(named.group(1))
            msg = f"Value error, {named.group(2)}"
    return {"loc": loc, "msg": msg, "type": error["type"]}


def _errors(loc: tuple[Any, ...], message: str, kind: str) -> dict[str, Any]:
    return {"detail": [{"loc": list(loc), "msg": message, "type": kind}]}


def _install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, error: RequestValidationError) -> JSONResponse:
        """FastAPI's loc / msg / type, without echoing the input (it may hold a password)."""
        detail = [_located(e) for e in error.errors()]
        return JSONResponse({"detail": detail}, status.HTTP_422_UNPROCESSABLE_CONTENT)

    @app.exception_handler(BodyError)
    async def _body(_: Request, error: BodyError) -> JSONResponse:
        body = _errors(("body", *error.loc), error.message, "value_error")
        return JSONResponse(body, status.HTTP_422_UNPROCESSABLE_CONTENT)

    @app.exception_handler(DataError)
    async def _data(_: Request, error: DataError) -> JSONResponse:
        """A value the database cannot hold. A number out of a column's range is an id (every
        other number a request carries is bounded below its column's range): no row has it, a
        404 (PostgreSQL's INTEGER ids end at 2^31 - 1, the API's at 2^63 - 1). Else a 422."""
        if getattr(error.orig, "sqlstate", None) == NUMERIC_OUT_OF_RANGE:
            body: dict[str, Any] = {"detail": "not found: no row has an id that large"}
            return JSONResponse(body, status.HTTP_404_NOT_FOUND)
        body = _errors(("body",), "a value cannot be stored (NUL byte or out of range)", "data")
        return JSONResponse(body, status.HTTP_422_UNPROCESSABLE_CONTENT)

    @app.exception_handler(DBAPIError)
    @app.exception_handler(SQLAlchemyTimeoutError)
    async def _database(_: Request, error: Exception) -> JSONResponse:
        """A lost, unreachable, read-only or full database: 503, try again (one log line, no
        traceback); anything else is a server error, raised on."""
        unavailable = database_unavailable(error)
        if unavailable is None:
            raise error
        log.warning("%s", unavailable)
        retry_s = 1 if isinstance(error, DBAPIError) and error.connection_invalidated else 5
        body = {"detail": f"{unavailable}; try again in {retry_s} s"}
        headers = {"Retry-After": str(retry_s)}
        return JSONResponse(body, status.HTTP_503_SERVICE_UNAVAILABLE, headers)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, error: StarletteHTTPException) -> Response:
        """FastAPI's answer; a 405 names every method of the path (Starlette's names one
        route's only)."""
        if error.status_code == status.HTTP_405_METHOD_NOT_ALLOWED:
            allow = ", ".join(sorted(allowed_methods(request.scope)))
            error = StarletteHTTPException(error.status_code, error.detail, {"Allow": allow})
        return await http_exception_handler(request, error)

    @app.exception_handler(Conflict)
    async def _conflict(_: Request, error: Conflict) -> JSONResponse:
        return JSONResponse({"detail": str(error)}, status.HTTP_409_CONFLICT)

    @app.exception_handler(EngineError)
    async def _engine(_: Request, error: EngineError) -> JSONResponse:
        return JSONResponse({"detail": str(error)}, status.HTTP_409_CONFLICT)

    @app.exception_handler(LookupError)
    async def _missing(_: Request, error: LookupError) -> JSONResponse:
        return JSONResponse({"detail": str(error.args[0])}, status.HTTP_404_NOT_FOUND)


def _sweep_once(settings: Settings) -> None:
    policy = queue_service.QueuePolicy(
        settings.lease_s, settings.max_attempts, settings.max_proposals
    )
    with session_scope(settings.database_url) as session:
        queue_service.expire_leases(session, policy)


async def _sweep_forever(settings: Settings) -> None:
    """Expire leases every ``expiry_sweep_s`` (claims also expire first)."""
    while True:
        await asyncio.sleep(settings.expiry_sweep_s)
        try:
            await run_in_threadpool(_sweep_once, settings)
        except Exception as error:  # logged, and tried again next period
            again = f"the lease sweep runs again in {settings.expiry_sweep_s} s"
            unavailable = database_unavailable(error)
            if unavailable is not None:
                log.warning("%s; %s", unavailable, again)
            else:
                log.exception("the lease sweep failed; %s", again)


def prepare_database(settings: Settings) -> None:
    """Migrate (if ``migrate_on_start``) and finish what a crash interrupted (recovery)."""
    if settings.migrate_on_start:
        upgrade(settings.database_url)
    with session_scope(settings.database_url) as session:
        campaign_service.recover(session)


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        app.state.session_slots = asyncio.Semaphore(SESSION_SLOTS)  # of this event loop
        if settings.prepare_on_start:
            await run_in_threadpool(prepare_database, settings)
        sweeper = asyncio.create_task(_sweep_forever(settings))
        listener = start_listener(settings.database_url)
        try:
            yield
        finally:
            if listener is not None:
                await run_in_threadpool(listener.stop)
            sweeper.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await sweeper

    app = FastAPI(
        title="StrideLab",
        summary="Learn a humanoid walking gait with PG and PGPR (Cherubini et al., 2009).",
        version="0.1.0",
        openapi_url="/api/openapi.json",
        docs_url=None,  # backend.api.docs: served from the lab's own files
        redoc_url=None,
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.session_slots = asyncio.Semaphore(SESSION_SLOTS)
    app.state.login_throttle = auth_service.LoginThrottle(
        settings.login_failures_per_user,
        settings.login_failures_per_client,
        settings.login_window_s,
    )
    _install_error_handlers(app)
    # The dashboard's and viser's bundles (~0.8 MB each) and large JSON go compressed; SSE is not.
    app.add_middleware(GZipMiddleware, minimum_size=1024)

    @app.get("/api/health", tags=["meta"])
    async def health() -> dict[str, str]:
        """Liveness: the process answers (it touches no database)."""
        return {"status": "ok"}

    @app.get("/api/health/ready", tags=["meta"], responses=UNAVAILABLE_DOC)
    def ready() -> dict[str, str]:
        """Readiness: the database is reachable and takes a write (503 when it does not)."""
        check_writable(settings.database_url)
        return {"status": "ready"}

    routers = [module.router for module in ROUTERS]
    if importlib.util.find_spec(PLAYBACK_MODULE) is not None:
        routers.append(importlib.import_module(PLAYBACK_MODULE).router)
    for router in routers:
        document_errors(router)  # idempotent: the routers are module-level
        app.include_router(router, dependencies=[Depends(known_query_only)])
    install_docs(app)
    app.add_middleware(BodyLimit, settings.json_body_bytes, settings.body_read_s)
    app.add_middleware(SecurityHeaders)
    viser_dir = viser_client_dir()
    if viser_dir is not None:
        app.mount("/viser", StaticFiles(directory=viser_dir, html=True), name="viser")
    if (settings.static_dir / "index.html").is_file():
        app.mount("/", SpaStaticFiles(directory=settings.static_dir, html=True), name="dashboard")
    return app
