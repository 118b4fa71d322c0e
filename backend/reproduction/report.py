"""The report of `stridelab reproduce`: docs/reproduction.md and its figures, from the study's
campaigns in the database, side by side with the paper's numbers (section 6.1)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from statistics import fmean, pstdev
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.enums import TrialPurpose
from backend.db.models import Campaign, Iteration, Run, Trial
from backend.reproduction.run import ROBOT_SAFE, RULES, Reproduction, group_of
from backend.reproduction.walks import REAL_SEEDS, SessionWalks, walk_sessions
from backend.reproduction.walks import Session as Walked
from backend.schemas.spec import BOUND_TOLERANCE, CampaignSpec, gait_parameter

LEARNED = ("Z_st", "Y_ds", "Y_ss", "Z_sw", "X_tot", "X_sw0", "X_ds", "K_R")  # Table 1's order
PAPER_TABLE1_SD_PCT = (1.8, 3.6, 3.3, 55.9, 3.8, 5.3, 7.9, 18.8, 2.45)
PAPER_TABLE2 = "3 to 5 parameters frozen between iterations 10 and 20; N_PGPR 266-298 (-7 to -17 %)"
PAPER_SAVING_PCT = (7, 17)  # 6.1.1: PGPR's experiments saved against PG's
PAPER_GAP_PCT = 5  # 6.1.1: PGPR's best F within +-5 % of PG's
PAPER_TABLE3 = (
    ("1", 1.607, 2.104, "2.161 (14)", "2.241 (18)"),
    ("2", 1.497, 1.895, "1.986 (13)", "-"),
    ("3", 1.107, 1.814, "1.998 (12)", "-"),
    ("4", 0.698, 1.584, "1.640 (10)", "1.589 (17)"),
)


@dataclass
class RunData:
    """One run: its re-walked curve (iteration -> (mean, sd)), what it froze when, and the
    iterations whose policies left a parameter without a gradient estimate."""

    key: int
    name: str
    parent: int | None
    forked_at: int | None
    curve: dict[int, tuple[float, float]] = field(default_factory=dict)
    frozen: list[tuple[str, float, int]] = field(default_factory=list)  # (name, value, iteration)
    final_values: dict[str, float] = field(default_factory=dict)
    frozen_at_fork: dict[str, float] = field(default_factory=dict)  # what a split run fixed
    first_mean_fitness: float | None = None  # mean F of iteration 1's policies (the paper's F_0)
    experiments: int = 0  # the lineage's, at the run's last iteration
    no_estimate: dict[int, list[str]] = field(default_factory=dict)  # iteration -> parameters

    @property
    def final(self) -> float:
        return self.curve[max(self.curve)][0]

    def at(self, i: int) -> float:
        """F of X^i re-walked; a run that stopped before i (every parameter frozen) kept its X."""
        return self.curve[max(k for k in self.curve if k <= i)][0]

    @property
    def best(self) -> tuple[float, int]:
        best = max(self.curve, key=lambda i: self.curve[i][0])
        return self.curve[best][0], best

    @property
    def missing(self) -> str:
        """Iterations without an estimate for some parameter (parameter-iterations)."""
        pairs = sum(len(v) for v in self.no_estimate.values())
        return f"{len(self.no_estimate)} ({pairs})"


@dataclass
class CampaignData:
    id: int
    label: str
    experiments: int
    runs: dict[int, RunData]
    spec: CampaignSpec
    final_drive_cost: float | None = None  # robot-safe's C, mean over the root's last re-walks

    def walked(self) -> Walked:
        """What the report's own walks need of this session (reproduction_walks.Session)."""
        root = self.root
        return Walked(
            self.label, self.spec, self.spec.seed, max(root.curve), root.final_values,
            root.curve[0][0], root.final,
        )  # fmt: skip

    def on_bound(self) -> Mapping[str, str]:
        """The root's learned parameters that ended on an edge of their box (spec.on_bound)."""
        return self.spec.on_bound(self.root.final_values)

    @property
    def root(self) -> RunData:
        return next(r for r in self.runs.values() if r.parent is None)

    def chain(self) -> list[RunData]:
        """The root, then each run's split (PG, PGPR-1, PGPR-2, ...)."""
        order = [self.root]
        while child := next((r for r in self.runs.values() if r.parent == order[-1].key), None):
            order.append(child)
        return order

    def fixed_by(self, run: RunData) -> str:
        """The parameter(s) a split run fixed at its fork, with the value: "K_R = 0.0512"."""
        if run.parent is None:
            return "-"
        parent = self.runs[run.parent].frozen_at_fork
        new = {j: v for j, v in run.frozen_at_fork.items() if j not in parent}
        return ", ".join(f"{j} = {v:.4f}" for j, v in new.items())


def load(session: Session, campaign_id: int, label: str) -> CampaignData:
    campaign = session.get_one(Campaign, campaign_id)
    runs: dict[int, RunData] = {}
    for row in session.scalars(select(Run).where(Run.campaign_id == campaign_id)):
        run = RunData(row.run_key, row.name, row.parent_key, row.forked_at_iteration)
        run.frozen_at_fork = dict(row.frozen)
        if row.x0_fitness is not None:
            run.curve[0] = (row.x0_fitness, row.x0_fitness_sd or 0.0)
        runs[row.run_key] = run
    iterations = session.scalars(
        select(Iteration)
        .where(Iteration.campaign_id == campaign_id)
        .order_by(Iteration.run_key, Iteration.iteration)
    )
    for it in iterations:
        run = runs[it.run_key]
        report: dict[str, Any] = it.report or {}
        if it.x_fitness is not None:
            run.curve[it.iteration] = (it.x_fitness, it.x_fitness_sd or 0.0)
        if it.iteration == 1:
            run.first_mean_fitness = it.mean_fitness
        after = report.get("x_after", {})
        run.frozen += [(name, after[name], it.iteration) for name in report.get("frozen_now", [])]
        run.final_values = after or run.final_values
        run.experiments = it.experiments or run.experiments
        missing = [j for j, ok in report.get("estimated", {}).items() if not ok]
        if missing:
            run.no_estimate[it.iteration] = missing
    for run in runs.values():  # a child starts where its parent forked
        if run.parent is not None and run.forked_at is not None:
            parent = runs[run.parent]
            if run.forked_at in parent.curve:
                run.curve.setdefault(run.forked_at, parent.curve[run.forked_at])
    data = CampaignData(
        campaign_id, label, campaign.experiments, runs, CampaignSpec.model_validate(campaign.spec)
    )
    root, last = data.root, max(data.root.curve)
    costs = session.scalars(
        select(Trial.metrics).where(
            Trial.campaign_id == campaign_id,
            Trial.purpose == TrialPurpose.rewalk,
            Trial.run_key == root.key,
            Trial.iteration == last,
            Trial.counted.is_(True),
        )
    ).all()
    drive = [m["drive_cost"] for m in costs if m and m.get("drive_cost") is not None]
    data.final_drive_cost = fmean(drive) if drive else None
    return data


def _mean_sd(values: Sequence[float]) -> str:
    return f"{fmean(values):.3f} +- {pstdev(values):.3f}"


def _pct(value: float, reference: float) -> float:
    return 100 * (value - reference) / abs(reference)


def _band(runs: list[RunData]) -> tuple[list[int], list[float], list[float]]:
    xs = sorted(set().union(*(r.curve for r in runs)))
    means = [fmean(r.at(i) for r in runs) for i in xs]
    sds = [pstdev([r.at(i) for r in runs]) for i in xs]
    return xs, means, sds


def figure_8(groups: dict[str, list[CampaignData]], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, group in groups.items():
        xs, means, sds = _band([c.root for c in group])
        line = ax.plot(xs, means, label=f"{label} (mean of {len(group)} sessions)")[0]
        ax.fill_between(
            xs, [m - s for m, s in zip(means, sds, strict=True)],
            [m + s for m, s in zip(means, sds, strict=True)], color=line.get_color(), alpha=0.2,
        )  # fmt: skip
    ax.set_xlabel("iteration i")
    ax.set_ylabel("F of X^i, re-walked (mean +- sd over sessions)")
    ax.set_title("Fig. 8 reproduced: learning curves of the sessions")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_split(trees: list[CampaignData], title: str, path: Path) -> None:
    fig, axes = plt.subplots(1, len(trees), figsize=(3.2 * len(trees), 3.4), sharey=True)
    for ax, tree in zip(list(axes) if len(trees) > 1 else [axes], trees, strict=True):
        for run in tree.chain():
            xs = sorted(run.curve)
            ax.plot(xs, [run.curve[i][0] for i in xs], label=run.name)
        ax.set_title(f"initial set {tree.label}", fontsize=9)
        ax.set_xlabel("iteration")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@dataclass(frozen=True)
class RuleSummary:
    """6.1.1's PGPR sessions under one rule against the PG sessions of the same seeds."""

    savings: list[float]  # % of PG's experiments
    gaps: list[float]  # final re-walked F against the same seed's PG, %
    frozen: list[int]
    first_freeze: list[int]

    @classmethod
    def of(cls, pg: list[CampaignData], pgpr: list[CampaignData]) -> RuleSummary:
        by_seed = {c.label: c for c in pg}
        pairs = [(c, by_seed[c.label]) for c in pgpr]
        return cls(
            savings=[-_pct(c.experiments, p.experiments) for c, p in pairs],
            gaps=[_pct(c.root.final, p.root.final) for c, p in pairs],
            frozen=[len(c.root.frozen) for c in pgpr],
            first_freeze=[min(i for _, _, i in c.root.frozen) for c in pgpr if c.root.frozen],
        )


def _span(values: Sequence[float], unit: str = "") -> str:
    if not values:
        return "none"
    low, high = min(values), max(values)
    return f"{low:.0f}{unit}" if low == high else f"{low:.0f} to {high:.0f}{unit}"


def _share(value: float) -> str:
    return "n/a (no rise)" if value != value else f"{100 * value:.0f} %"


def _sessions_of(labels: Sequence[str], total: int) -> str:
    return f"{len(labels)} of {total} sessions ({', '.join(labels)})"


def bound_findings(sessions: list[CampaignData]) -> list[str]:
    """One line per learned parameter that ended on an edge of its box in some session: in how
    many, the edge's value and the kind of limit that sets it (sim_worker/simulation/gait.py
    BOUND_KINDS)."""
    ended: dict[tuple[str, str], list[str]] = {}
    for c in sessions:
        for name, edge in c.on_bound().items():
            ended.setdefault((name, edge), []).append(c.label)
    if not ended:
        return [
            f"- No learned parameter ended on a bound of its box (within {BOUND_TOLERANCE:.1%} of "
            f"the box) in any of the {len(sessions)} sessions."
        ]
    boxes = {p.name: p for p in sessions[0].spec.engine_spec().parameters}
    lines = []
    for (name, edge), labels in sorted(ended.items(), key=lambda item: (-len(item[1]), item[0])):
        box, table = boxes[name], gait_parameter(name)
        kind = table.bound_kind("upper" if edge == "upper" else "lower") if table else "ours"
        value = box.upper if edge == "upper" else box.lower
        stopped = "our box, not the robot, stopped it" if kind == "ours" else "a sourced limit"
        lines.append(
            f"- {name} ended on its {edge} bound ({value:g}; what sets it: {kind}, {stopped}) in "
            f"{_sessions_of(labels, len(sessions))}."
        )
    return lines


def _section_learned(
    title: str, sessions: list[CampaignData], walks: list[SessionWalks]
) -> list[str]:
    """On-bound parameters, the single most-moved parameter's share of the rise, and the learned
    sets at `real` noise (backend/reproduction/walks.py)."""
    rewalks = sessions[0].spec.rewalk_count
    lines = [
        "",
        f"**What {title} learned.** Learned parameters that ended on a bound of their box (within "
        f"{BOUND_TOLERANCE:.1%} of the box, as the campaign page marks them), with what sets that "
        "bound (docs/gait.md):",
        "",
        *bound_findings(sessions),
        "",
        "The single most-moved parameter (|X^N - X^0| as a share of its box) alone: X^0 with only "
        f"that parameter at the session's learned value, re-walked on X^0's own {rewalks} held-out "
        "re-walk seeds; its share of the rise = (F_single - F(X^0)) / (F(X^N) - F(X^0)).",
        "",
        "| session | most-moved parameter (moved, of its box) | F(X^0) | F_single | F(X^N) "
        "| share of the rise |",
        "|---|---|---|---|---|---|",
    ]
    for c, w in zip(sessions, walks, strict=True):
        lines.append(
            f"| {c.label} | {w.moved} ({100 * w.moved_share_of_box:.0f} %) "
            f"| {c.root.curve[0][0]:.3f} | {w.f_single:.3f} | {c.root.final:.3f} "
            f"| {_share(w.share)} |"
        )
    shares = [w.share for w in walks if w.share == w.share]
    by_name: dict[str, list[str]] = {}
    for c, w in zip(sessions, walks, strict=True):
        by_name.setdefault(w.moved, []).append(c.label)
    moved = "; ".join(
        f"{j} in {_sessions_of(labels, len(sessions))}" for j, labels in by_name.items()
    )
    lines += [
        "",
        f"The most-moved parameter was {moved}. Alone it explains "
        + (
            f"{_share(fmean(shares))} of the rise on average (sessions: "
            f"{_share(min(shares))} to {_share(max(shares))})."
            if shares
            else "nothing measurable: no session rose."
        ),
        "",
        f"At `real` noise (docs/fitness.md), {REAL_SEEDS} walks of each session's learned set X^N "
        "and of X^0 on the same seeds (derived from the session seed):",
        "",
        "| session | X^N: falls | X^N: mean F | X^N: sd / mean F | X^0: falls | X^0: mean F "
        "| X^0: sd / mean F |",
        "|---|---|---|---|---|---|---|",
    ]
    for c, w in zip(sessions, walks, strict=True):
        a, b = w.learned_real, w.x0_real
        lines.append(
            f"| {c.label} | {a.falls} of {a.walks} | {a.mean_f:.3f} | {100 * a.spread:.1f} % "
            f"| {b.falls} of {b.walks} | {b.mean_f:.3f} | {100 * b.spread:.1f} % |"
        )
    walked = sum(w.learned_real.walks for w in walks)
    fell = [c.label for c, w in zip(sessions, walks, strict=True) if w.learned_real.falls]
    where = _sessions_of(fell, len(sessions)) if fell else "no session"
    lines += [
        "",
        f"At `real` noise the learned sets fell in {sum(w.learned_real.falls for w in walks)} of "
        f"{walked} walks (a fall in {where}), X^0 in {sum(w.x0_real.falls for w in walks)} of "
        f"{walked}; the spread of F (sd / mean) was "
        f"{100 * fmean(w.learned_real.spread for w in walks):.1f} % for the learned sets and "
        f"{100 * fmean(w.x0_real.spread for w in walks):.1f} % for X^0 (means over the sessions).",
    ]
    return lines


def _section_robot_safe(
    pg: list[CampaignData],
    pg_walks: list[SessionWalks],
    safe: list[CampaignData],
    safe_walks: list[SessionWalks],
) -> list[str]:
    """PG scored by robot-safe beside PG scored by the paper's F, session by session."""
    by_seed = {c.label: (c, w) for c, w in zip(pg, pg_walks, strict=True)}
    lines = [
        "",
        "## PG scored by robot-safe, beside the paper's fitness",
        "",
        "The same sessions' settings and seeds as 6.1.1's PG, with `weights.fitness: robot-safe` "
        "(docs/fitness.md: a fall scores 0; the drive and foot cost C is subtracted). Each "
        "learned set X^N is also walked under the other fitness on X^N's own re-walk seeds, so "
        "both studies' sets are compared under both; falls at `real` noise as above.",
        "",
        "| session | robot-safe F: X^0 -> X^N re-walked | C of X^N | X^N's paper F: robot-safe's "
        "set, PG's set | X^N's robot-safe F (C): PG's set | falls at `real`: robot-safe's set, "
        "PG's set | X_tot: robot-safe's, PG's |",
        "|---|---|---|---|---|---|---|",
    ]
    for c, w in zip(safe, safe_walks, strict=True):
        p, pw = by_seed[c.label]
        cost = "-" if c.final_drive_cost is None else f"{c.final_drive_cost:.3f}"
        pcost = pw.learned_other_drive_cost
        lines.append(
            f"| {c.label} | {c.root.curve[0][0]:.3f} -> {c.root.final:.3f} | {cost} "
            f"| {w.learned_other_f:.3f}, {p.root.final:.3f} "
            f"| {pw.learned_other_f:.3f} ({'-' if pcost is None else f'{pcost:.3f}'}) "
            f"| {w.learned_real.falls} of {w.learned_real.walks}, {pw.learned_real.falls} of "
            f"{pw.learned_real.walks} | {c.root.final_values.get('X_tot', float('nan')):.4f}, "
            f"{p.root.final_values.get('X_tot', float('nan')):.4f} |"
        )
    paired = [(c, w, *by_seed[c.label]) for c, w in zip(safe, safe_walks, strict=True)]
    gain = fmean(c.root.final for c in safe) / fmean(c.root.curve[0][0] for c in safe)
    paper_gap = fmean(_pct(w.learned_other_f, p.root.final) for _, w, p, _ in paired)
    safe_gap = fmean(_pct(c.root.final, pw.learned_other_f) for c, _, _, pw in paired)
    lines += [
        "",
        f"- Under robot-safe, PG raised the re-walked F by a factor {gain:.2f} "
        f"({_mean_sd([c.root.curve[0][0] for c in safe])} -> "
        f"{_mean_sd([c.root.final for c in safe])}).",
        f"- Scored by the paper's F, robot-safe's learned sets reached {paper_gap:+.1f} % of PG's "
        f"(mean over the sessions); scored by robot-safe, they reached {safe_gap:+.1f} % against "
        "PG's learned sets.",
        f"- At `real` noise robot-safe's learned sets fell in "
        f"{sum(w.learned_real.falls for w in safe_walks)} of "
        f"{sum(w.learned_real.walks for w in safe_walks)} walks, PG's in "
        f"{sum(w.learned_real.falls for w in pg_walks)} of "
        f"{sum(w.learned_real.walks for w in pg_walks)}.",
        *_section_learned("robot-safe's PG", safe, safe_walks),
    ]
    return lines


def _section_611(
    pg: list[CampaignData],
    pg_walks: list[SessionWalks],
    pgpr: dict[str, list[CampaignData]],
    settings: dict[str, Any],
    figures: str,
) -> list[str]:
    last = settings["n_iter"]
    lines = [
        "## 6.1.1: sessions from the same initial set (Fig. 8, Tables 1 and 2)",
        "",
        f"![Fig. 8: re-walked F of X^i, mean +- sd over the sessions]({figures}/fig8.png)",
        "",
        "| iteration | PG: F of X^i re-walked, mean +- sd | "
        + " | ".join(f"PGPR ({rule})" for rule in pgpr)
        + " | paper (Fig. 8) |",
        "|---|---|" + "---|" * len(pgpr) + "---|",
    ]
    for i in sorted({0, last // 4, last // 2, 3 * last // 4, last}):
        row = [_mean_sd([c.root.at(i) for c in group]) for group in (pg, *pgpr.values())]
        fig8 = "1.55 +- 0.05 (first)" if i == 0 else ("2.34 +- 0.06" if i == last else "")
        lines.append(f"| {i} | {' | '.join(row)} | {fig8} |")
    pg_final = [c.root.final for c in pg]
    gain = fmean(pg_final) / fmean(c.root.curve[0][0] for c in pg)
    lines += [
        "",
        f"PG raised the re-walked F by a factor {gain:.2f} (the paper: 2.34 / 1.55 = 1.51).",
        "",
        "**Table 1**: PG's final sets [Z_st Y_ds Y_ss Z_sw X_tot X_sw0 X_ds K_R] and F(X), "
        "re-walked.",
        "",
        "| session | " + " | ".join(LEARNED) + " | F(X) |",
        "|---|" + "---|" * (len(LEARNED) + 1),
    ]
    for c in pg:
        values = " | ".join(f"{c.root.final_values[n]:.4f}" for n in LEARNED)
        lines.append(f"| {c.label} | {values} | {c.root.final:.3f} |")
    columns = [[c.root.final_values[n] for c in pg] for n in LEARNED] + [pg_final]
    lines.append("| average | " + " | ".join(f"{fmean(v):.4f}" for v in columns) + " |")
    lines.append("| sd | " + " | ".join(f"{pstdev(v):.4f}" for v in columns) + " |")
    pct = [100 * pstdev(v) / abs(fmean(v)) for v in columns]
    lines.append("| sd % | " + " | ".join(f"{p:.1f} %" for p in pct) + " |")
    lines.append("| paper sd % | " + " | ".join(f"{p} %" for p in PAPER_TABLE1_SD_PCT) + " |")
    lines += _section_learned("PG", pg, pg_walks)
    by_seed = {c.label: c for c in pg}
    for rule, sessions in pgpr.items():
        lines += [
            "",
            f"**Table 2, rule `{rule}`**: the parameters PGPR froze, in order: value and iteration "
            "of the freeze; experiments and final re-walked F against the PG session of the same "
            "seed; iterations whose policies left a parameter without a gradient estimate "
            "(parameter-iterations in brackets).",
            "",
            "| session | frozen | N_PGPR (against PG's N) | final F (against PG's) | no estimate |",
            "|---|---|---|---|---|",
        ]
        for c in sessions:
            frozen = ", ".join(f"{n} = {v:.4f} ({i})" for n, v, i in c.root.frozen) or "none"
            base = by_seed[c.label]
            lines.append(
                f"| {c.label} | {frozen} | {c.experiments} "
                f"({_pct(c.experiments, base.experiments):+.0f} %) | {c.root.final:.3f} "
                f"({_pct(c.root.final, base.root.final):+.1f} %) | {c.root.missing} |"
            )
        lines.append(f"| paper | {PAPER_TABLE2} | | | |")
    lines += [
        "",
        "**PGPR under each rule beside PG** (means over the sessions; ranges in brackets):",
        "",
        "| run | experiments | saved against PG | final re-walked F | against PG's | frozen "
        "| first freeze at | no-estimate iterations per session |",
        "|---|---|---|---|---|---|---|---|",
        f"| PG | {fmean(c.experiments for c in pg):.0f} | - | {_mean_sd(pg_final)} | - | - | - "
        f"| {fmean(len(c.root.no_estimate) for c in pg):.1f} |",
    ]
    for rule, sessions in pgpr.items():
        summary = RuleSummary.of(pg, sessions)
        lines.append(
            f"| PGPR ({rule}) | {fmean(c.experiments for c in sessions):.0f} "
            f"| {fmean(summary.savings):.0f} % ({_span(summary.savings, ' %')}) "
            f"| {_mean_sd([c.root.final for c in sessions])} "
            f"| {fmean(summary.gaps):+.1f} % "
            f"({min(summary.gaps):+.1f} to {max(summary.gaps):+.1f} %) "
            f"| {_span(summary.frozen)} | {_span(summary.first_freeze)} "
            f"| {fmean(len(c.root.no_estimate) for c in sessions):.1f} |"
        )
    lines.append(
        f"| paper | | {PAPER_SAVING_PCT[0]} to {PAPER_SAVING_PCT[1]} % | 2.34 +- 0.06 (PG) "
        f"| within +-{PAPER_GAP_PCT} % | 3 to 5 | 10 to 20 | |"
    )
    return lines


def _section_612(trees: dict[str, list[CampaignData]], figures: str) -> list[str]:
    lines = [
        "",
        "## 6.1.2: split mode from four initial sets (Table 3)",
        "",
        "Each tree is a chain, as the paper's: PG is the root; when a run's relevance test first "
        "fails for a parameter, the run splits once and its child fixes that one parameter (the "
        "least relevant of those that failed); PGPR-n has n parameters fixed. Experiments count "
        "the run's lineage (the parent's before the split). F_0 is the mean F of iteration 1's "
        "policies, as the paper's.",
    ]
    for rule, group in trees.items():
        lines += [
            "",
            f"### Rule `{rule}`",
            "",
            f"![6.1.2, rule {rule}: each tree's runs]({figures}/split-{rule}.png)",
            "",
            "| initial set | run | split at | fixed | experiments | best re-walked F (iteration) "
            "| final re-walked F | against PG's final | no estimate |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for tree in group:
            pg_final = tree.root.final
            for run in tree.chain():
                best, at = run.best
                lines.append(
                    f"| {tree.label} | {run.name} | {run.forked_at or '-'} | {tree.fixed_by(run)} "
                    f"| {run.experiments} | {best:.3f} ({at}) | {run.final:.3f} "
                    f"| {_pct(run.final, pg_final):+.1f} % | {run.missing} |"
                )
    first = next(iter(trees.values()))
    lines += [
        "",
        "The initial sets beside the paper's Table 3 (the best F of each of its runs, the split "
        "iteration in brackets):",
        "",
        "| initial set | F_0 | X^0 re-walked | paper: F_0, PG, PGPR-1, PGPR-2 |",
        "|---|---|---|---|",
    ]
    for tree, paper in zip(first, PAPER_TABLE3, strict=False):
        f0 = tree.root.first_mean_fitness
        x0 = tree.root.curve.get(0, (float("nan"), 0.0))[0]
        lines.append(
            f"| {tree.label} | {f0:.3f} | {x0:.3f} | {paper[1]}, {paper[2]}, {paper[3]}, "
            f"{paper[4]} |"
        )
    return lines


def _against_paper(
    pg: list[CampaignData],
    pgpr: dict[str, list[CampaignData]],
    trees: dict[str, list[CampaignData]],
) -> list[str]:
    pg_final = [c.root.final for c in pg]
    lines = [
        "",
        "## Against the paper",
        "",
        f"- PG's {len(pg)} sessions end at re-walked F {_mean_sd(pg_final)}: a spread of "
        f"{100 * pstdev(pg_final) / fmean(pg_final):.1f} % (sd / mean; the paper's 2.45 %).",
    ]
    for rule, sessions in pgpr.items():
        summary = RuleSummary.of(pg, sessions)
        in_saving = sum(PAPER_SAVING_PCT[0] <= s <= PAPER_SAVING_PCT[1] for s in summary.savings)
        in_gap = sum(abs(g) <= PAPER_GAP_PCT for g in summary.gaps)
        lines.append(
            f"- 6.1.1, rule `{rule}`: PGPR froze {_span(summary.frozen)} parameters and saved "
            f"{_span(summary.savings, ' %')} of PG's experiments ({in_saving} of {len(sessions)} "
            f"sessions within the paper's {PAPER_SAVING_PCT[0]}-{PAPER_SAVING_PCT[1]} %); its "
            f"final re-walked F was within +-{PAPER_GAP_PCT} % of PG's in {in_gap} of "
            f"{len(sessions)} sessions (mean {fmean(summary.gaps):+.1f} %)."
        )
    for rule, group in trees.items():
        depth = [len(tree.chain()) - 1 for tree in group]
        beat = sum(tree.chain()[-1].best[0] > tree.root.best[0] for tree in group if depth)
        lines.append(
            f"- 6.1.2, rule `{rule}`: the trees split {_span(depth)} times (the paper: 1 or 2); "
            f"the deepest run's best re-walked F was above PG's in {beat} of "
            f"{sum(d > 0 for d in depth)} trees that split."
        )
    f_0x = fmean(c.root.curve[0][0] for c in pg)
    lines += [
        f"- F of 0X re-walked is {f_0x:.2f} here, the paper's first F 1.55 ({f_0x / 1.55:.2f} "
        "times; docs/fitness.md); the `fixed` rule's T_r is in these units, the `null-quantile` "
        "rule's threshold in none.",
        "- The robot is this project's MuJoCo NAO (docs/nao-model.md), not Webots' official "
        "model; what the paper left open is listed in docs/gait.md and docs/fitness.md.",
        "- The re-walked F of X^i measures the learned set itself on seeds the learner never "
        "saw; the paper's curve was the iteration's fitness. The rules, their levels and "
        "PR_start were fixed in docs/engine.md before the runs; each figure is as measured.",
    ]
    return lines


def write(
    session: Session,
    reproduction: Reproduction,
    settings: dict[str, Any],
    out: Path,
    command: str,
) -> str:
    """Write the report to ``out`` (figures beside it, in ``<stem>/``); return its text."""
    groups = {
        group: [load(session, cid, label) for label, cid in members]
        for group, members in reproduction.campaign_ids.items()
    }
    pg, safe = groups["6.1.1 PG"], groups[ROBOT_SAFE]
    walks = walk_sessions([c.walked() for c in (*pg, *safe)], settings["cpus"])
    pg_walks, safe_walks = walks[: len(pg)], walks[len(pg) :]
    pgpr: dict[str, list[CampaignData]] = {r: groups[group_of("6.1.1 PGPR", r)] for r in RULES}
    trees: dict[str, list[CampaignData]] = {r: groups[group_of("6.1.2", r)] for r in RULES}
    figures = out.parent / out.stem
    figures.mkdir(parents=True, exist_ok=True)
    figure_8({"PG": pg, **{f"PGPR ({r})": g for r, g in pgpr.items()}}, figures / "fig8.png")
    for rule, group in trees.items():
        title = f"6.1.2 split mode, rule {rule}: F of X^i re-walked, per run"
        figure_split(group, title, figures / f"split-{rule}.png")
    lines = [
        "# The paper's section 6.1, reproduced",
        "",
        f"Made by `{command}` (study #{reproduction.study_id} in the lab, so every campaign opens",
        f"in the dashboard), in {reproduction.wall_s / 60:.1f} minutes on {settings['cpus']} "
        "cores. Regenerate it with the same command. Settings (examples/paper-pg.yaml and",
        "paper-pgpr.yaml):",
        f"k = 8, Lambda = 2, p = 16, N_iter = {settings['n_iter']}, circle R = 1 m, "
        f"{settings['duration_s']:g} s walks, PR_start = {settings['PR_start']}; PGPR under "
        f"each relevance rule (docs/engine.md, fixed before any run): `fixed` at T_r = "
        f"{settings['T_r']:g}, `null-quantile` at the {settings['null_quantile']:g} quantile of "
        f"a {settings['null_draws']}-draw permutation null; the guards beyond Fig. 5 off.",
        f"X^i re-walked on {settings['rewalks']} held-out seeds after every iteration (noise "
        f"`{settings['noise']}`). Sessions: seeds {', '.join(c.label for c in pg)}; PG also with "
        "`weights.fitness: robot-safe` on the same seeds. The report's own walks (the single "
        f"parameter, {REAL_SEEDS} walks at `real` noise, each set under the other fitness) run "
        "in-process through sim_worker's run_trial on seeds derived from each session's seed "
        "(backend/reproduction/walks.py), so they repeat on a rerun.",
        "",
        *_section_611(pg, pg_walks, pgpr, settings, figures.name),
        *_section_robot_safe(pg, pg_walks, safe, safe_walks),
        *_section_612(trees, figures.name),
        *_against_paper(pg, pgpr, trees),
    ]
    text = "\n".join(lines) + "\n"
    out.write_text(text)
    return text
