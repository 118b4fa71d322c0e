"""3D playback as a service: a trial's walk (or several, on one timeline) as a ``.viser`` file.

One small interface, `Playbacks`: `authorise` (a bearer token, or a playback link's one-file
token), `file` (build or fetch the file of a `Shown`: which trials, camera and offset) and
`link` (a link for viser's client). The routes (backend/api/routes/playback.py) only parse the
request and turn the answers into HTTP.

viser's shipped client, mounted at ``/viser/``, plays the file at
``/viser/?playbackPath=<url-encoded file URL>``. Files are made lazily from the stored compact
recordings (a real-robot trial's is its commanded gait, replayed kinematically) and kept under
``<var_dir>/playback``, keyed by the recordings' hashes, the options and the playback format
and viser versions: after the first request a file is served from disk, with an ETag. The
cache holds at most ``playback_cache_bytes``: a file built deletes the least recently used ones
past that; ``offset_m`` is rounded to 5 cm steps, so that nearby offsets share one file.

viser's client fetches the file without an Authorization header, so besides the usual bearer
token the file accepts a ``token`` query parameter: never a session or API token, only the
short-lived token of a link (`Playbacks.link`), which opens that one file (its scope: one
trial, or one set of compared trials, with its camera and offset) for ``playback_link_s``
seconds.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Literal
from urllib.parse import quote, urlencode

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.core.config import Settings
from backend.db.enums import RobotKind, Role, TokenKind
from backend.db.models import Campaign, Trial, User
from backend.db.models import Recording as RecordingRow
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

MAX_COMPARED_TRIALS = 4
MAX_OFFSET_M = 50.0
OFFSET_STEP_M = 0.05  # side-by-side spacing is kept to 5 cm steps: one cache file per step

_key_locks: dict[str, threading.Lock] = {}
_key_locks_guard = threading.Lock()
_evict_lock = threading.Lock()


class PlaybackError(Exception):
    """Why a playback cannot be had; the route maps each kind to its status."""


class Unauthenticated(PlaybackError):
    """No token, or one that does not open this file (401)."""


class MissingToken(Unauthenticated):
    """No token at all (401, naming the scheme to use)."""


class Forbidden(PlaybackError):
    """A token of a user without the viewer role (403)."""


class NotFound(PlaybackError):
    """No such trial, or no recording of it yet (404)."""


class Unplayable(PlaybackError):
    """Recordings that cannot make one playback: several robot models, an unknown one, or one
    that does not fit its model (422)."""


def offset_key(offset_m: float) -> str:
    """``offset_m`` on the 5 cm grid, as the cache key and the link's scope write it."""
    return f"{round(offset_m / OFFSET_STEP_M) * OFFSET_STEP_M:.2f}"


def trial_scope(trial_id: int, camera: CameraMode) -> str:
    """What a link's token opens: one trial's file, with that camera only."""
    return f"trial:{trial_id}|camera={camera}"


def compare_scope(trial_ids: list[int], camera: CameraMode, offset_m: str) -> str:
    """One set of compared trials, with that camera and (normalised) offset only."""
    return "compare:" + ",".join(map(str, trial_ids)) + f"|camera={camera}|offset_m={offset_m}"


@dataclass(frozen=True)
class Shown:
    """What one playback file shows: one trial (followed by default), or 2 to 4 on one timeline
    ``offset_m`` apart (normalised, `offset_key`; an overview by default)."""

    trial_ids: tuple[int, ...]
    camera: CameraMode
    offset_m: str = "0.00"

    @classmethod
    def trial(cls, trial_id: int, camera: CameraMode = "follow") -> Shown:
        return cls((trial_id,), camera, offset_key(0.0))

    @classmethod
    def compare(cls, trial_ids: list[int], camera: CameraMode, offset_m: float) -> Shown:
        return cls(tuple(trial_ids), camera, offset_key(offset_m))

    @property
    def kind(self) -> Literal["trial", "compare"]:
        return "trial" if len(self.trial_ids) == 1 else "compare"

    @property
    def scope(self) -> str:
        """What a link's token for this file opens."""
        if self.kind == "trial":
            return trial_scope(self.trial_ids[0], self.camera)
        return compare_scope(list(self.trial_ids), self.camera, self.offset_m)

    @property
    def file_path(self) -> str:
        """The file's URL path and query (without a token)."""
        if self.kind == "trial":
            query: dict[str, str] = {"camera": self.camera}
            return f"/api/trials/{self.trial_ids[0]}/playback.viser?{urlencode(query)}"
        ids = ",".join(map(str, self.trial_ids))
        query = {"trial_ids": ids, "offset_m": self.offset_m, "camera": self.camera}
        return f"/api/playback/compare.viser?{urlencode(query)}"

    @property
    def filename(self) -> str:
        if self.kind == "trial":
            return f"trial-{self.trial_ids[0]}.viser"
        return "compare-" + "-".join(map(str, self.trial_ids)) + ".viser"


@dataclass(frozen=True)
class PlaybackFile:
    """The file of a `Shown`: its ETag and name, and its path (None: the caller's copy, named
    by ``If-None-Match``, is current)."""

    path: Path | None
    etag: str
    filename: str


@dataclass(frozen=True)
class PlaybackLink:
    file_url: str  # the file, with its one-file token
    viewer_url: str  # viser's client playing file_url
    expires_at: datetime
    kind: Literal["trial", "compare"]


class Playbacks:
    """Build or fetch a recording's playback (a bounded cache on disk), and open it to a viewer
    (a bearer token, or a link's one-file token)."""

    def __init__(self, cache_dir: Path, budget_bytes: int, link_s: float) -> None:
        self.cache_dir = cache_dir
        self.budget_bytes = budget_bytes
        self.link_s = link_s

    @classmethod
    def of(cls, settings: Settings) -> Playbacks:
        return cls(
            settings.var_dir / "playback", settings.playback_cache_bytes, settings.playback_link_s
        )

    def authorise(
        self, session: Session, shown: Shown, bearer: str | None, link_token: str | None
    ) -> None:
        """Let through a viewer (or higher) named by the Authorization header's ``bearer``, or
        by ``link_token``, a playback link's token for this very file."""
        secret = bearer if bearer is not None else link_token
        if not secret:
            raise MissingToken(
                "missing token (Authorization: Bearer <token>, or a link from /api/playback/links)"
            )
        try:
            user, row = auth.authenticate(session, secret, shown.scope)
        except auth.AuthError as error:
            raise Unauthenticated(str(error)) from error
        if bearer is None and row.kind != TokenKind.playback:
            raise Unauthenticated(
                "the token query parameter takes a playback link's token only "
                "(POST /api/playback/links); send other tokens in the Authorization header"
            )
        if not auth.has_role(user, Role.viewer):
            raise Forbidden(f"this needs the viewer role; you are {user.role}")

    def file(self, session: Session, shown: Shown, if_none_match: str | None) -> PlaybackFile:
        """The file of ``shown``, from the cache or built into it (once, even under concurrent
        requests); no path when ``if_none_match`` names it already."""
        parts = [(f"trial {i}", trial_recording(session, i)) for i in shown.trial_ids]
        models = {recording_model_name(data) for _, data in parts}
        if len(models) != 1:
            raise Unplayable(
                f"one playback shows recordings of one robot model, got {sorted(models)}"
            )
        model_name = models.pop()
        try:
            model_key = model_hash(model_name)
        except ValueError as error:  # a recording of a robot this server does not have
            raise Unplayable(str(error)) from error
        options = f"camera={shown.camera}|offset_m={shown.offset_m}|model={model_name}:{model_key}"
        key = playback_key(parts, options)
        etag = f'"{key}"'
        if if_none_match == etag:
            return PlaybackFile(None, etag, shown.filename)

        def build() -> bytes:
            tracks = [
                PlaybackTrack(
                    Recording.from_bytes(data),
                    label,
                    offset_xy_m=(0.0, index * float(shown.offset_m)),
                )
                for index, (label, data) in enumerate(parts)
            ]
            return build_playback(tracks, load_model(model_name), camera=shown.camera)

        try:
            path = cached_playback(self.cache_dir, key, build, self.budget_bytes)
        except ValueError as error:  # a recording that does not fit the model
            raise Unplayable(str(error)) from error
        return PlaybackFile(path, etag, shown.filename)

    def link(self, session: Session, user: User, shown: Shown) -> PlaybackLink:
        """A link for viser's client: the file's URL with a token that opens that one file only,
        for ``link_s`` seconds."""
        for trial_id in shown.trial_ids:
            if session.get(Trial, trial_id) is None:
                raise NotFound(f"trial {trial_id} not found")
        lifetime = timedelta(seconds=self.link_s)
        issued = auth.issue_playback_token(session, user, shown.scope, lifetime)
        file_url = f"{shown.file_path}&{urlencode({'token': issued.token})}"
        return PlaybackLink(
            file_url=file_url,
            viewer_url=f"/viser/?playbackPath={quote(file_url, safe='')}",
            expires_at=issued.expires_at,
            kind=shown.kind,
        )


def trial_recording(session: Session, trial_id: int) -> bytes:
    """The stored recording of a trial; for a real-robot trial without one, its commanded gait."""
    trial = session.get(Trial, trial_id)
    if trial is None:
        raise NotFound(f"trial {trial_id} not found")
    stored = session.scalar(select(RecordingRow.data).where(RecordingRow.trial_id == trial_id))
    if stored is not None:
        return bytes(stored)
    campaign = session.get(Campaign, trial.campaign_id)
    if campaign is None or campaign.robot_kind != RobotKind.real:
        raise NotFound(f"trial {trial_id} has no recording yet")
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
