"""Single trials: details, attempts and the recording."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Response, status
from sqlalchemy import select

from backend.api.deps import SessionDep, TrialId, Viewer
from backend.db.models import Recording, Trial, TrialAttempt
from backend.schemas.campaigns import AttemptOut, TrialOut, TrialPathOut
from backend.schemas.operator import ScoreOut
from backend.services import scoring
from sim_worker.simulation.recording import Recording as WalkRecording

router = APIRouter(prefix="/api/trials", tags=["trials"])


def get_trial(session: SessionDep, trial_id: int) -> Trial:
    trial = session.get(Trial, trial_id)
    if trial is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} not found")
    return trial


@router.get("/{trial_id}")
def read_trial(trial_id: TrialId, session: SessionDep, _: Viewer) -> TrialOut:
    return TrialOut.model_validate(get_trial(session, trial_id))


@router.get("/{trial_id}/attempts")
def list_attempts(trial_id: TrialId, session: SessionDep, _: Viewer) -> list[AttemptOut]:
    get_trial(session, trial_id)
    rows = session.scalars(
        select(TrialAttempt).where(TrialAttempt.trial_id == trial_id).order_by(TrialAttempt.attempt)
    )
    return [AttemptOut.model_validate(a) for a in rows]


@router.get("/{trial_id}/scores")
def list_scores(trial_id: TrialId, session: SessionDep, _: Viewer) -> list[ScoreOut]:
    """A real trial's audit trail: every entry, oldest first (none for a simulated one)."""
    get_trial(session, trial_id)
    return [
        ScoreOut.model_validate({**_score_columns(score), "operator": username})
        for score, username in scoring.scores_of(session, trial_id)
    ]


def _score_columns(row: object) -> dict[str, object]:
    return {name: getattr(row, name) for name in ScoreOut.model_fields if name != "operator"}


@router.get("/{trial_id}/path")
def read_path(trial_id: TrialId, session: SessionDep, _: Viewer) -> TrialPathOut:
    """The walk seen from above: the intended path and the centre of mass's ground track."""
    trial = get_trial(session, trial_id)
    data = session.scalar(select(Recording.data).where(Recording.trial_id == trial_id))
    if data is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} has no recording")
    walk = WalkRecording.from_bytes(data)
    e_m = (trial.metrics or {}).get("e_m")
    return TrialPathOut(
        trial_id=trial_id,
        kind=walk.kind,
        com_xy_m=[(float(x), float(y)) for x, y in walk.com_xy_m],
        intended_path_xy_m=[(float(x), float(y)) for x, y in walk.intended_path_xy_m],
        e_m=float(e_m) if isinstance(e_m, int | float) else None,
    )


@router.get(
    "/{trial_id}/recording",
    response_class=Response,
    responses={200: {"content": {"application/octet-stream": {}}}},
)
def read_recording(trial_id: TrialId, session: SessionDep, _: Viewer) -> Response:
    """The compact recording (``sim_worker.simulation.recording.Recording.from_bytes`` reads it)."""
    get_trial(session, trial_id)
    recording = session.scalar(select(Recording).where(Recording.trial_id == trial_id))
    if recording is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"trial {trial_id} has no recording")
    return Response(
        recording.data,
        media_type="application/octet-stream",
        headers={
            "Content-Disposition": f'attachment; filename="trial-{trial_id}.recording"',
            "X-Recording-Duration-S": repr(recording.duration_s),
            "X-Recording-Frames": str(recording.n_frames),
        },
    )
