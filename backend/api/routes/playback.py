"""3D playback routes: a trial's walk (or several, on one timeline) as a ``.viser`` file, and
links for viser's client. Thin: the work (tokens, the bounded cache, building the file, the
viewer's URL) is backend.services.playback's `Playbacks`; these parse the request and answer.

The file routes take the usual bearer token or a ``token`` query parameter, a playback link's
one-file token (viser's client cannot send headers).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Depends, HTTPException, Query, Request, Response, status
from fastapi.responses import FileResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import BaseModel, ConfigDict, Field, StrictFloat

from backend.api.deps import ID_BOUND, SessionDep, SettingsDep, TrialId, Viewer
from backend.api.openapi import answers
from backend.api.url_values import URL_NUMBER
from backend.schemas.common import Id
from backend.services.playback import (
    MAX_COMPARED_TRIALS,
    MAX_OFFSET_M,
    Forbidden,
    MissingToken,
    NotFound,
    PlaybackError,
    PlaybackFile,
    Playbacks,
    Shown,
    Unauthenticated,
    Unplayable,
)
from sim_worker.playback.scene import CameraMode

router = APIRouter(tags=["playback"])

MEDIA_TYPE = "application/octet-stream"
STATUS: dict[type[PlaybackError], int] = {
    Unauthenticated: status.HTTP_401_UNAUTHORIZED,
    Forbidden: status.HTTP_403_FORBIDDEN,
    NotFound: status.HTTP_404_NOT_FOUND,
    Unplayable: status.HTTP_422_UNPROCESSABLE_CONTENT,
}

_bearer = HTTPBearer(auto_error=False, description="a login token or an API token")


@contextmanager
def answered() -> Iterator[None]:
    """The service's errors as HTTP (a missing token also names the scheme to use)."""
    try:
        yield
    except PlaybackError as error:
        code = next(c for kind, c in STATUS.items() if isinstance(error, kind))
        headers = {"WWW-Authenticate": "Bearer"} if isinstance(error, MissingToken) else None
        raise HTTPException(code, str(error), headers=headers) from error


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


def authorised(
    session: SessionDep,
    settings: SettingsDep,
    shown: Shown,
    credentials: HTTPAuthorizationCredentials | None,
    token: str | None,
) -> Shown:
    bearer = credentials.credentials if credentials is not None else None
    with answered():
        Playbacks.of(settings).authorise(session, shown, bearer, token)
    return shown


@answers(401, 403)
def trial_viewer(
    trial_id: TrialId,
    session: SessionDep,
    settings: SettingsDep,
    credentials: Credentials,
    camera: CameraQuery = "follow",
    token: LinkToken = None,
) -> Shown:
    """The trial and camera asked for, once the caller may see them (a link: only its own
    camera)."""
    return authorised(session, settings, Shown.trial(trial_id, camera), credentials, token)


def parse_trial_ids(raw: str) -> list[int]:
    """``"3,7"`` -> ``[3, 7]``; a 422 naming the ``trial_ids`` rule otherwise."""
    parts = raw.split(",")
    ids = [int(p) for p in parts if p.isascii() and p.isdigit() and 1 <= int(p) < ID_BOUND]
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
                    f"(1 to {ID_BOUND - 1})",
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


@answers(401, 403)
def compare_viewer(
    trial_ids: TrialIds,
    session: SessionDep,
    settings: SettingsDep,
    credentials: Credentials,
    offset_m: Annotated[
        float,
        Query(
            ge=0.0,
            le=MAX_OFFSET_M,
            description="side-by-side spacing along y, in 5 cm steps (rounded); 0 overlays",
        ),
        URL_NUMBER,
    ] = 0.0,
    camera: CameraQuery = "free",
    token: LinkToken = None,
) -> Shown:
    """A link opens only the trials, camera and offset it was made for."""
    shown = Shown.compare(parse_trial_ids(trial_ids), camera, offset_m)
    return authorised(session, settings, shown, credentials, token)


TrialViewer = Annotated[Shown, Depends(trial_viewer, scope="function")]
CompareViewer = Annotated[Shown, Depends(compare_viewer, scope="function")]


def file_response(played: PlaybackFile) -> Response:
    # The dashboard frames viser's client sandboxed (an opaque origin), so the client's fetch
    # of this file is cross-origin; the link's token is what opens the file, not the origin.
    headers = {
        "ETag": played.etag,
        "Cache-Control": "private, max-age=86400",
        "Access-Control-Allow-Origin": "*",
    }
    if played.path is None:
        return Response(status_code=status.HTTP_304_NOT_MODIFIED, headers=headers)
    headers["Content-Disposition"] = f'inline; filename="{played.filename}"'
    return FileResponse(played.path, media_type=MEDIA_TYPE, headers=headers)


FILE_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {"content": {MEDIA_TYPE: {}}},
    304: {"description": "not modified"},
}


@router.get(
    "/api/trials/{trial_id}/playback.viser", response_class=Response, responses=FILE_RESPONSES
)
def trial_playback(
    request: Request, session: SessionDep, settings: SettingsDep, shown: TrialViewer
) -> Response:
    """The 3D playback of one trial, for ``/viser/?playbackPath=...``."""
    with answered():
        played = Playbacks.of(settings).file(session, shown, request.headers.get("if-none-match"))
    return file_response(played)


@router.get("/api/playback/compare.viser", response_class=Response, responses=FILE_RESPONSES)
def compare_playback(
    request: Request, session: SessionDep, settings: SettingsDep, shown: CompareViewer
) -> Response:
    """Several trials on one timeline: overlaid, or side by side ``offset_m`` apart."""
    with answered():
        played = Playbacks.of(settings).file(session, shown, request.headers.get("if-none-match"))
    return file_response(played)


class PlaybackLinkIn(BaseModel):
    """One trial, or 2 to 4 trials on one timeline (overlaid, or ``offset_m`` apart)."""

    model_config = ConfigDict(extra="forbid")

    trial_ids: list[Id] = Field(min_length=1, max_length=MAX_COMPARED_TRIALS)
    camera: CameraMode | None = Field(
        default=None, description="default: follow for one trial, free for a comparison"
    )
    offset_m: StrictFloat = Field(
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
    if len(ids) == 1:
        shown = Shown.trial(ids[0], body.camera or "follow")
    else:
        shown = Shown.compare(ids, body.camera or "free", body.offset_m)
    with answered():
        link = Playbacks.of(settings).link(session, user, shown)
    return PlaybackLinkOut(
        file_url=link.file_url,
        viewer_url=link.viewer_url,
        expires_at=link.expires_at.isoformat(),
        kind=link.kind,
    )
