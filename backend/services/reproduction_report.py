"""The report of `stridelab reproduce`: docs/reproduction.md and its figures, from the study's
campaigns in the database, side by side with the paper's numbers (section 6.1)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from statistics import fmean, pstdev
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.models import Campaign, Iteration, Run
from backend.services.reproduce import RULES, Reproduction, group_of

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
    return CampaignData(campaign_id, label, campaign.experiments, runs)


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


def _section_611(
    pg: list[CampaignData],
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
    lines += [
        f"- The fitness scale differs: here F of 0X is {fmean(c.root.curve[0][0] for c in pg):.2f} "
        "against the paper's 1.55 (docs/fitness.md); the `fixed` rule's T_r is in these units, "
        "the `null-quantile` rule's threshold in none.",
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
    pg = groups["6.1.1 PG"]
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
        f"`{settings['noise']}`). Sessions: seeds {', '.join(c.label for c in pg)}.",
        "",
        *_section_611(pg, pgpr, settings, figures.name),
        *_section_612(trees, figures.name),
        *_against_paper(pg, pgpr, trees),
    ]
    text = "\n".join(lines) + "\n"
    out.write_text(text)
    return text
