"""The reproduction report's own walks, beyond the campaigns' (sim_worker/simulation/batch.py, in a
process pool): per 6.1.1 PG session, X^0 with only its most-moved parameter at the learned value,
re-walked on X^0's own held-out re-walk seeds; the learned set X^N and X^0 at `real` noise over
REAL_SEEDS seeds; and X^N under the other fitness on X^N's re-walk seeds. Every seed is derived from
the session's seed (backend/services/campaigns.trial_seed, streams of their own), so a rerun, or the
report written again from the study, gives the same tables."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from statistics import fmean

from backend.db.enums import TrialPurpose
from backend.schemas.spec import CampaignSpec
from backend.services.campaigns import trial_seed
from sim_worker.simulation.batch import Walk, spread, walk_all
from sim_worker.simulation.metrics import FitnessWeights, TrialMetrics

REAL_SEEDS = 8  # walks at `real` noise per set (docs/fitness.md's noise levels)
REAL_STREAM = "report-real"  # trial_seed's stream of those walks
OTHER_FITNESS = {"paper": "robot-safe", "robot-safe": "paper"}


@dataclass(frozen=True)
class Session:
    """What the walks need of one PG session: its spec and seed, X^0, the learned set X^N (the
    root run's last iteration N) and the re-walked F of X^0 and X^N."""

    label: str
    spec: CampaignSpec
    seed: int
    last_iteration: int
    learned: dict[str, float]
    f_x0: float
    f_final: float

    @property
    def x0(self) -> dict[str, float]:
        return {p.name: p.initial for p in self.spec.engine_spec().parameters}

    def most_moved(self) -> tuple[str, float]:
        """The learned parameter that moved most from X^0, as a share of its box."""
        moved = {
            p.name: abs(self.learned[p.name] - p.initial) / (p.upper - p.lower)
            for p in self.spec.engine_spec().parameters
            if p.learned and p.name in self.learned
        }
        name = max(moved, key=lambda j: moved[j])
        return name, moved[name]


@dataclass(frozen=True)
class AtNoise:
    falls: int
    walks: int
    mean_f: float
    spread: float  # sd / mean of F

    @classmethod
    def of(cls, rows: Sequence[TrialMetrics]) -> AtNoise:
        fitness = [r.fitness for r in rows]
        return cls(sum(r.fell for r in rows), len(rows), fmean(fitness), spread(fitness))


@dataclass(frozen=True)
class SessionWalks:
    moved: str  # the most-moved parameter
    moved_share_of_box: float
    f_single: float  # X^0 with only ``moved`` at its learned value, re-walked
    share: float  # (f_single - F(X^0)) / (F(X^N) - F(X^0)): of PG's rise, what it alone explains
    learned_real: AtNoise
    x0_real: AtNoise
    other_fitness: str
    learned_other_f: float  # X^N under the other fitness, on X^N's re-walk seeds
    learned_other_drive_cost: float | None  # robot-safe's C over those walks (when it scored)


def _weights(spec: CampaignSpec, fitness: str | None = None) -> FitnessWeights:
    data = spec.weights.model_dump()
    return FitnessWeights(**{**data, "fitness": fitness or data["fitness"]})


def _plan(s: Session) -> dict[str, list[Walk]]:
    spec, count = s.spec, s.spec.rewalk_count
    moved, _ = s.most_moved()
    single = {**s.x0, moved: s.learned[moved]}
    real_task = spec.task.model_copy(update={"noise": "real"})
    rewalk_seeds = [trial_seed(s.seed, 0, 0, k, TrialPurpose.rewalk) for k in range(count)]
    final_seeds = [
        trial_seed(s.seed, 0, s.last_iteration, k, TrialPurpose.rewalk) for k in range(count)
    ]
    real_seeds = [trial_seed(s.seed, 0, 0, k, REAL_STREAM) for k in range(REAL_SEEDS)]
    own, other = _weights(spec), _weights(spec, OTHER_FITNESS[spec.weights.fitness])
    learned = {**s.x0, **s.learned}
    return {
        "single": [Walk(single, spec.task, seed, own) for seed in rewalk_seeds],
        "learned_real": [Walk(learned, real_task, seed, own) for seed in real_seeds],
        "x0_real": [Walk(s.x0, real_task, seed, own) for seed in real_seeds],
        "other": [Walk(learned, spec.task, seed, other) for seed in final_seeds],
    }


def walk_sessions(sessions: Sequence[Session], workers: int) -> list[SessionWalks]:
    """Every session's walks, in one pool."""
    plans = [_plan(s) for s in sessions]
    flat = [walk for plan in plans for group in plan.values() for walk in group]
    results = iter(walk_all(flat, workers))
    out = []
    for s, plan in zip(sessions, plans, strict=True):
        rows = {key: [next(results) for _ in group] for key, group in plan.items()}
        moved, share_of_box = s.most_moved()
        f_single = fmean(r.fitness for r in rows["single"])
        rise = s.f_final - s.f_x0
        costs = [r.drive_cost for r in rows["other"] if r.drive_cost is not None]
        out.append(
            SessionWalks(
                moved=moved,
                moved_share_of_box=share_of_box,
                f_single=f_single,
                share=(f_single - s.f_x0) / rise if rise else float("nan"),
                learned_real=AtNoise.of(rows["learned_real"]),
                x0_real=AtNoise.of(rows["x0_real"]),
                other_fitness=OTHER_FITNESS[s.spec.weights.fitness],
                learned_other_f=fmean(r.fitness for r in rows["other"]),
                learned_other_drive_cost=fmean(costs) if costs else None,
            )
        )
    return out
