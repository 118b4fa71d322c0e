"""A campaign's best set and its outcome: the parameter set to put on the robot.

"Best" is the best re-walked X^i: the X^i (X^0 included) whose re-walks on held-out seeds have
the highest mean F. The best single walk (a perturbed policy that walked well once) is only
ever called the best walk. A campaign without re-walks (every real-robot campaign, a simulated
one with ``rewalks: 0``) has no measured X^i, so its outcome is its **final X^i**: the X^i after
the last closed iteration, of the run whose last iteration's policies scored the best mean F
(a campaign of one run: its X^N).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.core.errors import Conflict
from backend.db.enums import CampaignStatus, IterationStatus
from backend.db.models import Campaign, Iteration, Robot, Run
from backend.schemas.campaigns import BestSetOut, OutcomeOut, RunOut
from sim_worker.simulation.tasks import Task

Rule = Literal["best_rewalked", "final"]


@dataclass(frozen=True)
class BestSet:
    """One X^i of a run and how it is known: its re-walks' mean F (rule best_rewalked), or as
    the run's last X^i, with the mean F of that iteration's policies (rule final)."""

    rule: Rule
    run_key: int
    run_name: str
    iteration: int
    parameters: dict[str, float]
    fitness: float | None
    fitness_sd: float | None
    policies_mean_fitness: float | None


def run_best_sets(session: Session, campaign: Campaign) -> dict[int, BestSet]:
    """Each run's best set: its best re-walked X^i, or its final X^i where none is re-walked."""
    assert campaign.engine_state is not None
    start = {p["name"]: float(p["initial"]) for p in campaign.engine_state["spec"]["parameters"]}
    runs = session.scalars(
        select(Run).where(Run.campaign_id == campaign.id).order_by(Run.run_key)
    ).all()
    forked = {run.parent_key for run in runs}
    closed = session.scalars(
        select(Iteration)
        .where(Iteration.campaign_id == campaign.id, Iteration.status == IterationStatus.closed)
        .order_by(Iteration.run_key, Iteration.iteration)
    ).all()
    out: dict[int, BestSet] = {}
    for run in runs:
        own = [row for row in closed if row.run_key == run.run_key and row.report is not None]
        walked: list[BestSet] = []
        if run.x0_fitness is not None:
            walked.append(
                BestSet(
                    "best_rewalked",
                    run.run_key,
                    run.name,
                    0,
                    start,
                    run.x0_fitness,
                    run.x0_fitness_sd,
                    None,
                )
            )
        walked += [
            BestSet(
                "best_rewalked",
                run.run_key,
                run.name,
                row.iteration,
                _x_after(row),
                row.x_fitness,
                row.x_fitness_sd,
                row.mean_fitness,
            )
            for row in own
            if row.x_fitness is not None
        ]
        if walked:  # the first of the best (the earliest X^i on a tie)
            out[run.run_key] = max(walked, key=_walked_rank)
        elif run.run_key in forked:  # split: its branches carry on from where it stopped
            continue
        elif own:
            last = own[-1]
            out[run.run_key] = BestSet(
                "final",
                run.run_key,
                run.name,
                last.iteration,
                _x_after(last),
                None,
                None,
                last.mean_fitness,
            )
        elif run.parent_key is None:  # nothing closed yet: the start X^0
            out[run.run_key] = BestSet("final", run.run_key, run.name, 0, start, None, None, None)
    return out


def campaign_best_set(
    session: Session, campaign: Campaign, run_key: int | None = None
) -> BestSet | None:
    """The best set of run ``run_key``, or of the campaign: the best re-walked X^i of all its
    runs (``campaign.best_x_*``) or, without re-walks, the final X^i (module docstring)."""
    sets = run_best_sets(session, campaign)
    if run_key is not None:
        return sets.get(run_key)
    if campaign.best_x_run is not None and campaign.best_x_run in sets:
        return sets[campaign.best_x_run]
    finals = [s for s in sets.values() if s.rule == "final"]
    return max(finals, key=_final_rank, default=None)


def _walked_rank(best: BestSet) -> tuple[float, int]:
    assert best.fitness is not None
    return best.fitness, -best.iteration


def _final_rank(best: BestSet) -> tuple[bool, float, int]:
    """Runs with a closed iteration first, then by their last policies' mean F, then depth."""
    mean = best.policies_mean_fitness
    return (mean is not None, mean if mean is not None else 0.0, best.iteration)


def _x_after(row: Iteration) -> dict[str, float]:
    assert row.report is not None
    return {name: float(v) for name, v in row.report["x_after"].items()}


def outcome_of(session: Session, campaign: Campaign) -> OutcomeOut:
    """The campaign's outcome (its best set, with what it is for); Conflict before it has one."""
    best = campaign_best_set(session, campaign)
    if best is None:
        raise Conflict(f"campaign {campaign.id} has no outcome yet")
    robot = session.get(Robot, campaign.robot_id) if campaign.robot_id is not None else None
    return OutcomeOut.model_validate(
        {
            **asdict(best),
            "campaign_id": campaign.id,
            "campaign_name": campaign.name,
            "finished": campaign.status == CampaignStatus.finished,
            "robot": robot.name if robot is not None else None,
            "task": Task.model_validate(campaign.spec["task"]),
        }
    )


def run_out(run: Run, best: BestSet | None) -> RunOut:
    """A run as the API gives it, with its best set (``run_best_sets``)."""
    out = RunOut.model_validate(run)
    if best is None:
        return out
    return out.model_copy(update={"best": BestSetOut.model_validate(best, from_attributes=True)})
