"""The registry of real robots, and the sim-to-real hand-off that makes a robot's campaign."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, status
from sqlalchemy import select

from backend.api.deps import Operator, RobotId, Scientist, SessionDep, Viewer
from backend.db.models import Robot
from backend.db.types import utcnow
from backend.schemas.campaigns import CampaignOut, RobotIn, RobotOut
from backend.schemas.robots import HandoffIn, RobotPatch
from backend.schemas.spec import CampaignSpec
from backend.services import handoff, robots
from sim_worker.simulation.twin import TwinProfile

router = APIRouter(prefix="/api/robots", tags=["robots"])


def get_robot(session: SessionDep, robot_id: int) -> Robot:
    robot = session.get(Robot, robot_id)
    if robot is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"robot {robot_id} not found")
    return robot


@router.get("")
def list_robots(session: SessionDep, _: Viewer) -> list[RobotOut]:
    return [RobotOut.model_validate(r) for r in session.scalars(select(Robot).order_by(Robot.id))]


@router.post("", status_code=status.HTTP_201_CREATED)
def create_robot(body: RobotIn, session: SessionDep, _: Scientist) -> RobotOut:
    """Register a robot; with ``twin`` a simulated twin, whose profile the server draws."""
    return RobotOut.model_validate(robots.register(session, body))


@router.get("/{robot_id}")
def read_robot(robot_id: RobotId, session: SessionDep, _: Viewer) -> RobotOut:
    return RobotOut.model_validate(get_robot(session, robot_id))


@router.get("/{robot_id}/twin")
def read_twin(robot_id: RobotId, session: SessionDep, _: Operator) -> TwinProfile:
    """A twin's drawn profile, for the operator who walks it (404 for a real robot)."""
    return robots.twin_profile(get_robot(session, robot_id))


@router.patch("/{robot_id}")
def update_robot(
    robot_id: RobotId, body: RobotPatch, session: SessionDep, _: Scientist
) -> RobotOut:
    """Edit the notes; retire the robot (its campaigns stay, no new one names it) or restore it."""
    robot = get_robot(session, robot_id)
    if body.notes is not None:
        robot.notes = body.notes
    if body.retired is not None:
        robot.retired_at = (robot.retired_at or utcnow()) if body.retired else None
    session.flush()
    return RobotOut.model_validate(robot)


@router.post("/{robot_id}/handoff/preview")
def preview_hand_off(
    robot_id: RobotId, body: HandoffIn, session: SessionDep, _: Scientist
) -> CampaignSpec:
    """The real campaign's spec the hand-off would create; nothing is stored."""
    return handoff.handoff_spec(session, get_robot(session, robot_id), body)


@router.post("/{robot_id}/handoff", status_code=status.HTTP_201_CREATED)
def hand_off(
    robot_id: RobotId, body: HandoffIn, session: SessionDep, user: Scientist
) -> CampaignOut:
    """A real campaign for this robot from a finished simulated campaign (paper section 6.2)."""
    robot = get_robot(session, robot_id)
    return CampaignOut.model_validate(handoff.create_real_campaign(session, robot, body, user.id))
