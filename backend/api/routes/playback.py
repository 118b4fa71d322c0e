"""3D playback: a trial's walk (or several, on one timeline) as a ``.viser`` file.

viser's shipped client, mounted at ``/viser/``, plays the file at
``/viser/?playbackPath=<url-encoded file URL>``. Files are made lazily from the stored compact
recordings (a real-robot trial's is its commanded gait, replayed kinematically) and kept under
``<var_dir>/playback``, keyed by the recordings' hashes, the options and the playback format
and viser versions: after the first request a file is served from disk, with an ETag. The
cache holds at most ``playback_cache_bytes``: a file built deletes the least recently used ones
past that; ``offset_m`` is rounded to 5 cm steps, so that nearby offsets share one file.

The client fetches the file without an Authorization header, so besides the usual bearer token
these routes accept a ``token`` query parameter: never a session or API token, only the
short-lived token of a link made by ``POST /api/playback/links``, which opens that one file
(``scope``: one trial, or one set of compared trials, with its camera and offset) for
``playback_link_s`` seconds.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path
from typing import Annotated, Literal
from urllib.parse import quote, urlencode

from fastapi import APIRouter, Depends, HTTPException, Query, Request, Response, status
from fastapi.responses import FileResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import BaseModel, ConfigDict, Field
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.api.deps import MAX_ID, SessionDep, SettingsDep, TrialId, Viewer
from backend.api.openapi import answers
from backend.db.enums import RobotKind, Role, TokenKind
from backend.db.models import Campaign, Trial
from backend.db.models import Recording as RecordingRow
from backend.schemas.common import Id
from backend.services import auth
from sim_worker.playback.scene import (
    PLAYBACK_FORMAT_VERSION,
    VISER_VERSION,
    CameraMode,
    PlaybackTrack,
    build_playback,
)
from sim_worker.simulation.model import load_model, model_hash
from sim_worker.simulation.recording import Recording, recording_model_name
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import commanded_recording

router = APIRouter(tags=["playback"])

MAX_COMPARED_TRIALS = 4
MAX_OFFSET_M = 50.0
MEDIA_TYPE = "application/octet-stream"

_bearer = HTTPBearer(auto_error=False, description="a login token or an API token")
_key_locks: dict[str, threading.Lock] = {}
_key_locks_guard = threading.Lock()
_evict_lock = threading.Lock()


OFFSET_STEP_M = 0.05  # side-by-side spacing is kept to 5 cm steps: one cache file per step


def offset_key(offset_m: float) -> str:
    """``offset_m`` on the 5 cm grid, as the cache key and the link's scope write it."""
    return f"{round(offset_m / OFFSET_STEP_M) * OFFSET_STEP_M:.2f}"


def trial_scope(trial_id: int, camera: CameraMode) -> str:
    """What a link's token opens: one trial's file, with that camera only."""
    return f"trial:{trial_id}|camera={camera}"


def compare_scope(trial_ids: list[int], camera: CameraMode, offset_m: str) -> str:
    """One set of compared trials, with that camera and (normalised) offset only."""
    return "compare:" + ",".join(map(str, trial_ids)) + f"|camera={camera}|offset_m={offset_m}"


def check_viewer(
    session: Session,
    credentials: HTTPAuthorizationCredentials | None,
    token: str | None,
    scope: str,
) -> None:
    """Let through a viewer (or higher) named by the Authorization header or by ``token``, a
    playback link's token for ``scope``."""
    secret = credentials.credentials if credentials is not None else token
    if not secret:
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            "missing token (Authorization: Bearer <token>, or a link from /api/playback/links)",
            headers={"WWW-Authenticate": "Bearer"},
        )
    try:
        user, row = auth.authenticate(session, secret, scope)
    except auth.AuthError as error:
        raise HTTPException(status.HTTP_401_UNAUTHORIZED, str(error)) from error
    if credentials is None and row.kind != TokenKind.playback:
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            "the token query parameter takes a playback link's token only "
            "(POST /api/playback/links); send other tokens in the Authorization header",
        )
    if not auth.has_role(user, Role.viewer):
        raise HTTPException(
            status.HTTP_403_FORBIDDEN, f"this needs the viewer role; you are {user.role}"
        )


Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]
LinkToken = Annotated[
    str | None,
    Query(
        max_length=128,
        description="a playback link's token (POST /api/playback/links), for viser's client, "
        "which cannot send headers",
    ),
]


CameraQuery = Annotated[
    CameraMode,
    Query(description="follow: a chase camera on the robot; free: an overview you steer"),
]


@answers(401, 403)
def trial_viewer(
    trial_id: TrialId,
    session: SessionDep,
    credentials: Credentials,
    camera: CameraQuery = "follow",
    token: LinkToken = None,
) -> CameraMode:
    """The camera asked for, once the caller may see it (a link: only its own camera)."""
    check_viewer(session, credentials, token, trial_scope(trial_id, camera))
    return camera


def parse_trial_ids(raw: str) -> list[int]:
    """``"3,7"`` -> ``[3, 7]``; a 422 naming the ``trial_ids`` rule otherwise."""
    parts = raw.split(",")
    ids = [int(p) for p in parts if p.isascii() and p.isdigit() and 1 <= int(p) <= MAX_ID]
    if (
        len(ids) != len(parts)
        or not 2 <= len(ids) <= MAX_COMPARED_TRIALS
        or len(set(ids)) != len(ids)
    ):
        raise HTTPException(
            status.HTTP_422_UNPROCESSABLE_CONTENT,
            [
                {
                    "loc": ["query", "trial_ids"],
                    "msg": f"give 2 to {MAX_COMPARED_TRIALS} distinct comma-separated trial ids "
                    f"(1 to {MAX_ID})",
                    "type": "value_error",
                }
            ],
        )
    return ids


TrialIds = Annotated[
    str,
    Query(
        max_length=MAX_COMPARED_TRIALS * 20,
        pattern=rf"^[1-9][0-9]{{0,17}}(,[1-9][0-9]{{0,17}}){{1,{MAX_COMPARED_TRIALS - 1}}}$",
        description="2 to 4 distinct comma-separated trial ids",
    ),
]


@dataclass(frozen=True)
class Compared:
    """The trials, camera and normalised offset of a comparison the caller may see."""

    ids: list[int]
    camera: CameraMode
    offset_m: str


@answers(401, 403)
def compare_viewer(
    trial_ids: TrialIds,
    session: SessionDep,
    credentials: Credentials,
    offset_m: Annotated[
        float,
        Query(
            ge=0.0,
            le=MAX_OFFSET_M,
            description="side-by-side spacing along y, in 5 cm steps (rounded); 0 overlays",
        ),
    ] = 0.0,
    camera: CameraQuery = "free",
    token: LinkToken = None,
) -> Compared:
    """A link opens only the trials, camera and offset it was made for."""
    ids = parse_trial_ids(trial_ids)
    compared = Compared(ids, camera, offset_key(offset_m))
    check_viewer(session, credentials, token, compare_scope(ids, camera, compared.offset_m))
    return compared


TrialViewer = Annotated[CameraMode, Depends(trial_viewer, scope="function")]
CompareViewer = Annotated[Compared, Depends(compare_viewer, scope="function")]


def trial_recording(session: Session, trial_id: int) -> bytes:
    """The stored recording of a trial; for a real-robot trial without one, its commanded gait."""
    trial = session.get(Trial, trial_id)
    if trial is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} not found")
    stored = session.scalar(select(RecordingRow.data).where(RecordingRow.trial_id == trial_id))
    if stored is not None:
        return bytes(stored)
    campaign = session.get(Campaign, trial.campaign_id)
    if campaign is None or campaign.robot_kind != RobotKind.real:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} has no recording yet")
    task = Task.model_validate(campaign.spec["task"])
    return commanded_recording(trial.values, task).to_bytes()


def playback_key(parts: list[tuple[str, bytes]], options: str) -> str:
    """The cache key of a playback of ``(label, recording bytes)`` parts with ``options``."""
    digest = hashlib.sha256(f"{PLAYBACK_FORMAT_VERSION}|{VISER_VERSION}|{options}".encode())
    for label, data in parts:
        digest.update(f"|{label}|{hashlib.sha256(data).hexdigest()}".encode())
    return digest.hexdigest()


def cached_playback(
    cache_dir: Path, key: str, build: Callable[[], bytes], budget_bytes: int
) -> Path:
    """The file for ``key``, built (once, even under concurrent requests) if not cached; a
    file built makes room for itself (``evict``)."""
    path = cache_dir / f"{key}.viser"
    with _key_locks_guard:
        lock = _key_locks.setdefault(key, threading.Lock())
    try:
        with lock:
            if path.exists():
                os.utime(path)  # recently used: evicted last
                return path
            cache_dir.mkdir(parents=True, exist_ok=True)
            data = build()
            with tempfile.NamedTemporaryFile(dir=cache_dir, suffix=".part", delete=False) as part:
                part.write(data)
            os.replace(part.name, path)
    finally:
        with _key_locks_guard:
            _key_locks.pop(key, None)
    evict(cache_dir, budget_bytes, keep=path)
    return path


def evict(cache_dir: Path, budget_bytes: int, keep: Path) -> None:
    """Delete the least recently used files until the cache holds at most ``budget_bytes``
    (never ``keep``, the file just built)."""
    with _evict_lock:
        files = []
        for path in cache_dir.glob("*.viser"):
            with contextlib.suppress(FileNotFoundError):  # another process evicted it
                stat = path.stat()
                files.append((stat.st_mtime, stat.st_size, path))
        total = sum(size for _, size, _ in files)
        for _, size, path in sorted(files):
            if total <= budget_bytes:
                break
            if path != keep:
                path.unlink(missing_ok=True)
                total -= size


def serve_playback(
    request: Request,
    cache_dir: Path,
    parts: list[tuple[str, bytes]],
    camera: CameraMode,
    offset_m: str,
    filename: str,
    budget_bytes: int,
) -> Response:
    models = {recording_model_name(data) for _, data in parts}
    if len(models) != 1:
        raise HTTPException(
            status.HTTP_422_UNPROCESSABLE_CONTENT,
            f"one playback shows recordings of one robot model, got {sorted(models)}",
        )
    model_name = models.pop()
    try:
        model_key = model_hash(model_name)
    except ValueError as error:  # a recording of a robot this server does not have
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from error
    options = f"camera={camera}|offset_m={offset_m}|model={model_name}:{model_key}"
    key = playback_key(parts, options)
    etag = f'"{key}"'
    # The dashboard frames viser's client sandboxed (an opaque origin), so the client's fetch
    # of this file is cross-origin; the link's token is what opens the file, not the origin.
    headers = {
        "ETag": etag,
        "Cache-Control": "private, max-age=86400",
        "Access-Control-Allow-Origin": "*",
    }
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=status.HTTP_304_NOT_MODIFIED, headers=headers)

    def build() -> bytes:
        tracks = [
            PlaybackTrack(
                Recording.from_bytes(data), label, offset_xy_m=(0.0, index * float(offset_m))
            )
            for index, (label, data) in enumerate(parts)
        ]
        return build_playback(tracks, load_model(model_name), camera=camera)

    try:
        path = cached_playback(cache_dir, key, build, budget_bytes)
    except ValueError as error:  # a recording that does not fit the model
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from error
    headers["Content-Disposition"] = f'inline; filename="{filename}"'
    return FileResponse(path, media_type=MEDIA_TYPE, headers=headers)


@router.get(
    "/api/trials/{trial_id}/playback.viser",
    response_class=Response,
    responses={200: {"content": {MEDIA_TYPE: {}}}, 304: {"description": "not modified"}},
)
def trial_playback(
    trial_id: TrialId,
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    camera: TrialViewer,
) -> Response:
    """The 3D playback of one trial, for ``/viser/?playbackPath=...``."""
    parts = [(f"trial {trial_id}", trial_recording(session, trial_id))]
    return serve_playback(
        request,
        settings.var_dir / "playback",
        parts,
        camera,
        offset_key(0.0),
        f"trial-{trial_id}.viser",
        settings.playback_cache_bytes,
    )


@router.get(
    "/api/playback/compare.viser",
    response_class=Response,
    responses={200: {"content": {MEDIA_TYPE: {}}}, 304: {"description": "not modified"}},
)
def compare_playback(
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    compared: CompareViewer,
) -> Response:
    """Several trials on one timeline: overlaid, or side by side ``offset_m`` apart."""
    ids = compared.ids
    parts = [(f"trial {i}", trial_recording(session, i)) for i in ids]
    name = "compare-" + "-".join(map(str, ids)) + ".viser"
    return serve_playback(
        request,
        settings.var_dir / "playback",
        parts,
        compared.camera,
        compared.offset_m,
        name,
        settings.playback_cache_bytes,
    )


class PlaybackLinkIn(BaseModel):
    """One trial, or 2 to 4 trials on one timeline (overlaid, or ``offset_m`` apart)."""

    model_config = ConfigDict(extra="forbid")

    trial_ids: list[Id] = Field(min_length=1, max_length=MAX_COMPARED_TRIALS)
    camera: CameraMode | None = Field(
        default=None, description="default: follow for one trial, free for a comparison"
    )
    offset_m: float = Field(
        default=0.0,
        ge=0.0,
        le=MAX_OFFSET_M,
        allow_inf_nan=False,
        description="side-by-side spacing, rounded to 5 cm steps; the link opens that one",
    )


class PlaybackLinkOut(BaseModel):
    file_url: str = Field(description="the .viser file, with its one-file token")
    viewer_url: str = Field(description="viser's client playing file_url")
    expires_at: str = Field(description="the token's end (ISO 8601); the link is useless after")
    kind: Literal["trial", "compare"]


@router.post("/api/playback/links", status_code=status.HTTP_201_CREATED)
def create_playback_link(
    body: PlaybackLinkIn, session: SessionDep, settings: SettingsDep, user: Viewer
) -> PlaybackLinkOut:
    """A link for viser's client: the file's URL with a token that opens that one file only,
    for ``playback_link_s`` seconds (the dashboard asks for one per playback it shows)."""
    ids = list(body.trial_ids)
    if len(set(ids)) != len(ids):
        raise HTTPException(
            status.HTTP_422_UNPROCESSABLE_CONTENT,
            [
                {
                    "loc": ["body", "trial_ids"],
                    "msg": "give distinct trial ids",
                    "type": "value_error",
                }
            ],
        )
    for trial_id in ids:
        if session.get(Trial, trial_id) is None:
            raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} not found")
    lifetime = timedelta(seconds=settings.playback_link_s)
    if len(ids) == 1:
        camera: CameraMode = body.camera or "follow"
        scope, path = trial_scope(ids[0], camera), f"/api/trials/{ids[0]}/playback.viser"
        query: dict[str, str] = {"camera": camera}
    else:
        camera, offset_m = body.camera or "free", offset_key(body.offset_m)
        scope, path = compare_scope(ids, camera, offset_m), "/api/playback/compare.viser"
        query = {"trial_ids": ",".join(map(str, ids)), "offset_m": offset_m, "camera": camera}
    link = auth.issue_playback_token(session, user, scope, lifetime)
    file_url = f"{path}?{urlencode({**query, 'token': link.token})}"
    return PlaybackLinkOut(
        file_url=file_url,
        viewer_url=f"/viser/?playbackPath={quote(file_url, safe='')}",
        expires_at=link.expires_at.isoformat(),
        kind="trial" if len(ids) == 1 else "compare",
    )
