"""Settings of the lab server: one pydantic-settings class, read from STRIDELAB_* variables."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

VAR_DIR = Path(__file__).resolve().parents[2] / "var"


class Settings(BaseSettings):
    """Every tunable of the server, worker and CLI (environment prefix ``STRIDELAB_``)."""

    model_config = SettingsConfigDict(env_prefix="STRIDELAB_", extra="ignore")

    database_url: str = Field(
        default=f"sqlite:///{VAR_DIR / 'stridelab.db'}",
        description="SQLAlchemy URL; SQLite (WAL) by default, postgresql+psycopg://... to deploy.",
    )
    var_dir: Path = VAR_DIR
    lease_s: float = Field(default=30.0, gt=0, description="How long a claimed trial stays leased.")
    max_attempts: int = Field(default=3, ge=1, description="Attempts before a trial is failed.")
    max_proposals: int = Field(
        default=2, ge=1, description="Fresh trials of one policy before its campaign is paused."
    )
    expiry_sweep_s: float = Field(default=2.0, gt=0, description="Period of the lease sweeper.")
    session_hours: float = Field(default=12.0, gt=0, description="Lifetime of a login token.")
    playback_link_s: float = Field(
        default=600.0, gt=0, description="Lifetime of a playback link's one-file token."
    )
    login_failures_per_user: int = Field(
        default=10, ge=1, description="Failed log-ins for one user name per window before 429."
    )
    login_failures_per_client: int = Field(
        default=30, ge=1, description="Failed log-ins from one client address per window."
    )
    login_window_s: float = Field(
        default=300.0, gt=0, description="The sliding window of the log-in throttle."
    )
    argon2_time_cost: int = Field(
        default=3, ge=1, description="argon2id passes of a new password hash (RFC 9106 low-memory)."
    )
    argon2_memory_kib: int = Field(
        default=65536, ge=8, description="argon2id memory of a new password hash, in KiB."
    )
    argon2_parallelism: int = Field(default=4, ge=1, description="argon2id lanes of a new hash.")
    events_poll_s: float = Field(
        default=0.5, gt=0, description="SSE poll period of the events table."
    )
    operator_stale_s: float = Field(
        default=900.0, gt=0, description="A real-robot trial waiting longer is flagged stale."
    )
    static_dir: Path = Path(__file__).resolve().parents[1] / "static"
    examples_dir: Path = Field(
        default=Path(__file__).resolve().parents[2] / "examples",
        description="The example campaign specs (*.yaml) the create form offers.",
    )
    playback_cache_bytes: int = Field(
        default=512 * 1024 * 1024,
        ge=0,
        description="Bytes of built playback files kept under var/playback (oldest read first "
        "out).",
    )
    json_body_bytes: int = Field(
        default=1024 * 1024, ge=1024, description="The largest request body, except results."
    )
    body_read_s: float = Field(
        default=30.0, gt=0, description="The longest wait for the next part of a request body."
    )
    header_read_s: float = Field(
        default=10.0, gt=0, description="The longest wait for a request's headers to complete."
    )
    keep_alive_s: int = Field(
        default=10,
        ge=1,
        description="How long an idle keep-alive connection stays open: longer than httpx's "
        "default keepalive_expiry (5 s), so that a client never sends on a connection the "
        "server is closing.",
    )
    max_connections: int = Field(
        default=4096,
        ge=1,
        description="Connections and requests of one server process before it answers 503.",
    )
    forwarded_allow_ips: str = Field(
        default="",
        description="Comma-separated proxy addresses whose X-Forwarded-For / -Proto are "
        "believed; empty (the default): none, the client is the socket's peer.",
    )
    migrate_on_start: bool = True
    prepare_on_start: bool = Field(
        default=True,
        description="Migrate and recover at start-up; `serve --processes N` does it once, "
        "before its processes start, and turns it off in them.",
    )
    lab_worker_stop_s: float = Field(
        default=8.0,
        gt=0,
        description="`stridelab lab`'s stop: how long a worker may take to hand its trial back "
        "(it finishes the request in flight; a claim waits up to 5 s) before it is killed.",
    )
    host: str = "127.0.0.1"
    port: int = 8000


@lru_cache
def get_settings() -> Settings:
    """The process-wide settings (cached; tests build their own ``Settings``)."""
    return Settings()
