"""Helpers of the real-robot browser tests: the admin's API, a finished simulated campaign (to hand
off), an operator with a robot, and a started real campaign on it (prepared over the REST API)."""

from __future__ import annotations

import secrets
import time
from typing import Any

import httpx

from .lab import Lab

OPERATOR_PASSWORD = "operator-password"
SHORT_TASK = {"kind": "circle", "duration_s": 2.0, "radius_m": 1.0, "speed_m_per_s": 0.15}


def admin_api(lab: Lab) -> httpx.Client:
    return httpx.Client(
        base_url=lab.url, headers={"Authorization": f"Bearer {lab.api_token()}"}, timeout=30
    )


def start_real_campaign(lab: Lab, robot_name: str, **overrides: Any) -> dict[str, Any]:
    """A started real campaign on the robot: PG on X_tot, Lambda 2 (p = 2), 2 iterations of a
    20 s straight walk, unless ``overrides`` say otherwise."""
    spec = {
        "name": f"real walk {secrets.token_hex(3)}",
        "algorithm": "pg",
        "parameters": [{"name": "X_tot"}],
        "Lambda": 2,
        "n_iter": 2,
        "task": {"kind": "line", "duration_s": 20},
        "robot_kind": "real",
        "robot_name": robot_name,
        **overrides,
    }
    with admin_api(lab) as admin:
        campaign = admin.post("/api/campaigns", params={"start": True}, json=spec)
        campaign.raise_for_status()
        made: dict[str, Any] = campaign.json()
        return made


def prepare(lab: Lab, **overrides: Any) -> dict[str, Any]:
    """An operator (password OPERATOR_PASSWORD), a robot and a started real campaign on it."""
    suffix = secrets.token_hex(3)
    with admin_api(lab) as admin:
        user = {"username": f"op-{suffix}", "password": OPERATOR_PASSWORD, "role": "operator"}
        admin.post("/api/users", json=user).raise_for_status()
        robot = admin.post("/api/robots", json={"name": f"Nao-{suffix}"}).json()
    campaign = start_real_campaign(lab, robot["name"], **overrides)
    return {"user": user, "robot": robot, "campaign": campaign}


def finished_simulated_campaign(lab: Lab) -> dict[str, Any]:
    """A finished simulated campaign to hand off: X_tot learned, 1 iteration of 2 s walks."""
    spec = {
        "name": f"PG sim {secrets.token_hex(2)}",
        "algorithm": "pg",
        "parameters": [{"name": "X_tot"}],
        "n_iter": 1,
        "task": SHORT_TASK,
    }
    with admin_api(lab) as api:
        made = api.post("/api/campaigns", params={"start": True}, json=spec)
        made.raise_for_status()
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            campaign: dict[str, Any] = api.get(f"/api/campaigns/{made.json()['id']}").json()
            if campaign["status"] == "finished":
                return campaign
            time.sleep(0.5)
    raise AssertionError(f"the simulated campaign did not finish: {campaign['status']}")
