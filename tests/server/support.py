"""Helpers of the server tests: small campaign specs, auth headers."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import yaml

from backend.core.config import Settings
from backend.db.enums import Role, TokenKind
from backend.db.session import session_scope
from backend.schemas.spec import CampaignSpec
from backend.services import auth
from sim_worker.simulation.metrics import TrialMetrics

T = TypeVar("T")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"

SHORT_TASK = {"kind": "circle", "duration_s": 2.0, "radius_m": 1.0, "speed_m_per_s": 0.15}


def small_spec(**overrides: Any) -> CampaignSpec:
    """PG on two learned parameters: p = 4 trials per iteration, two iterations, 2 s walks, no
    re-walks of X^i (tests/server/test_rewalks.py has those)."""
    fields: dict[str, Any] = {
        "name": "small",
        "algorithm": "pg",
        "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
        "n_iter": 2,
        "task": SHORT_TASK,
        "seed": 7,
        "rewalks": 0,
    }
    merged = {**fields, **overrides}  # an override of None drops the field: its default applies
    return CampaignSpec.model_validate({k: v for k, v in merged.items() if v is not None})


def metrics(fitness: float = 1.0, **overrides: Any) -> dict[str, Any]:
    """A worker's full, well-typed metrics (sim_worker's TrialMetrics) with ``fitness``."""
    fields: dict[str, Any] = {
        "fell": False,
        "fall_time_s": None,
        "d_re_m": 1.0,
        "e_m": 0.1,
        "mean_path_error_m": 0.05,
        "L": 2.0,
        "P": 0.5,
        "fitness": fitness,
        "turned_rad": 0.0,
        "sim_time_s": 2.0,
        "wall_time_s": 0.5,
        "fitness_name": "paper",
        "drive_cost": None,
    }
    return {**fields, **overrides}


def walked(fitness: float = 1.0) -> TrialMetrics:
    """``metrics(fitness)`` as the queue service takes them."""
    return TrialMetrics.model_validate(metrics(fitness))


def lab_tokens(url: str, admin_password: str | None = None) -> tuple[str, str]:
    """API tokens of a new admin ("admin") and a new worker user ("workers")."""
    with session_scope(url) as session:
        admin = auth.create_user(session, "admin", Role.admin, admin_password)
        worker = auth.create_user(session, "workers", Role.worker, None)
        return (
            auth.issue_token(session, admin, "test", TokenKind.api).token,
            auth.issue_token(session, worker, "test", TokenKind.api).token,
        )


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


# How long a test waits for a state the server reports (a campaign finished, a trial leased): a
# deadline for a state that never comes, not a speed bound, so it is far above what a loaded
# machine takes (pyproject's pytest timeout is above it).
DEADLINE_S = 300.0
# How long a test's HTTP request may take to be answered: a hang guard, as DEADLINE_S is.
REQUEST_TIMEOUT_S = 60.0


def wait_for(condition: Callable[[], T | None], what: str, timeout_s: float = DEADLINE_S) -> T:
    """Poll ``condition`` every 50 ms until it returns something truthy."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise TimeoutError(f"timed out after {timeout_s} s waiting for {what}")


def example_spec(name: str, **overrides: Any) -> dict[str, Any]:
    """An examples/*.yaml spec with some fields replaced (to shorten it)."""
    data: dict[str, Any] = yaml.safe_load((EXAMPLES / name).read_text())
    data.pop("N_iter", None)
    return {**data, **overrides}


def start_lab(
    settings: Settings, var: Path, log: Path, port: int, workers: int, own_group: bool = False
) -> subprocess.Popen[bytes]:
    """`stridelab lab` on ``settings``' database, its output in ``log``; ``own_group``: in a
    process group of its own, as a terminal's foreground job."""
    env = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": settings.database_url,
        "STRIDELAB_VAR_DIR": str(var),
        "STRIDELAB_STATIC_DIR": str(settings.static_dir),
        "STRIDELAB_LAB_WORKER_STOP_S": str(settings.lab_worker_stop_s),
    }
    args = ["lab", "--host", "127.0.0.1", "--port", str(port), "--workers", str(workers)]
    with log.open("wb") as out:
        return subprocess.Popen(
            [str(STRIDELAB), *args],
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=own_group,
        )


def lab_admin(var: Path) -> dict[str, str]:
    """The first admin's credentials that `stridelab lab` saved."""
    lines = (var / "initial-admin.txt").read_text().splitlines()
    return dict(line.split(": ", 1) for line in lines)
