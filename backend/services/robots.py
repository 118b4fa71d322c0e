"""The registry of robots: registering one (a real robot, or a simulated twin whose profile the
server draws), and the twin's profile for the operator who emulates it (docs/real-robot.md)."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.core.errors import Conflict
from backend.db.models import Robot
from backend.schemas.campaigns import RobotIn
from sim_worker.simulation.twin import TwinProfile, draw_twin


def register(session: Session, body: RobotIn) -> Robot:
    """A new robot; with ``body.twin`` its twin's profile is drawn here and stored with it."""
    if session.scalar(select(Robot.id).where(Robot.name == body.name)) is not None:
        raise Conflict(f"a robot named {body.name!r} exists")
    twin = None
    if body.twin is not None:
        profile = draw_twin(body.twin.seed, asymmetric=body.twin.asymmetric)
        twin = profile.model_dump(mode="json")
    robot = Robot(name=body.name, notes=body.notes, twin=twin)
    session.add(robot)
    session.flush()
    return robot


class NotATwin(LookupError):
    """The robot is a real one: it has no twin profile (404)."""


def twin_profile(robot: Robot) -> TwinProfile:
    """The robot's twin profile, as stored (it never changes once drawn)."""
    if robot.twin is None:
        raise NotATwin(f"robot {robot.id} is a real robot, not a twin")
    return TwinProfile.model_validate(robot.twin)
