"""docs/real-robot-study.md: the report of `stridelab reproduce --section 6.2`, from its data
(backend/reproduction/section62.Study62 as JSON). Every finding is computed from the data.

``render`` is pure: the same data, the same text. The tables hold no ids, dates or timings, so the
same study rerun with the same seeds gives the same tables (``tables`` takes them out)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

HEADER_END = "<!-- tables -->"


def _f(value: float | None, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:.{digits}f}"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return [*lines, ""]


def _rise(arm: dict[str, Any]) -> tuple[float | None, float | None, int | None]:
    """(iteration 1's best policy F, the best of all iterations, the first iteration with it)."""
    points = [p for p in arm["curve"] if p["best_policy_f"] is not None]
    if not points:
        return None, None, None
    first = points[0]["best_policy_f"]
    best = max(points, key=lambda p: p["best_policy_f"])  # the first of equals
    return first, best["best_policy_f"], best["iteration"]


def _entry(values: Sequence[Any]) -> str:
    distance, stability, fell = values
    return f"{distance:.2f} m, {stability:g}" + (", fell" if fell else "")


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.1f} h"


def render(data: dict[str, Any]) -> str:
    rules = data["rules"]
    out = [
        "# Section 6.2 on robot twins",
        "",
        "**A twin's results are simulated.** A twin is the simulated NAO with one unit's servo "
        "responses, calibration offsets, sole friction and link masses drawn and kept "
        "(sim_worker/simulation/twin.py); every trial below was walked on a twin and scored by "
        "the emulated operator (backend/reproduction/emulated_operator.py), whose rules are "
        "stated in docs/real-robot.md. Nothing here was measured on a real NAO.",
        "",
        f"Made by `{data['command']}`: source study #{data['source_study_id']} (section 6.1), "
        f"this study #{data['study_id']}, seed {data['seed']}.",
        "",
        HEADER_END,
        "",
        "## Setting",
        "",
        "Twins: "
        + ", ".join(
            f"{name} (twin seed {t['twin_seed']}, "
            + ("asymmetric" if t["asymmetric"] else "symmetric")
            + ")"
            for name, t in data["twins"].items()
        )
        + f". A straight walk of {data['duration_s']:g} s; PG, "
        + ", ".join(f"{n} iterations on {r}" for r, n in data["iterations"].items())
        + " (the paper: 6 on Nao-34, 3 on Nao-40). "
        f"Learned: {', '.join(data['learned'])}: the parameters 6.1's PGPR sessions kept "
        f"relevant at their last iteration in at least {rules['RELEVANT_SHARE']:.0%} of "
        f"{data['pgpr_sessions']} sessions ("
        + ", ".join(f"{j} {n}" for j, n in sorted(data["relevant_counts"].items()))
        + ").",
        "",
        "## 1. The best sets of 6.1 on each twin: the transfer gap",
        "",
        "Each group's best re-walked set of the source study, walked on each twin on 6.1's own "
        "task and re-walk seeds (F as in simulation, the source's fitness), and on the 6.2 "
        f"straight walk ({rules['LINE_WALKS']} walks) judged by the emulated operator.",
        "",
    ]
    for robot, twin in data["twins"].items():
        out += [f"### {robot}", ""]
        rows = []
        for r in twin["gap"]:
            gap = r["twin_f"] - r["sim_f"]
            rows.append(
                [
                    r["group"],
                    _f(r["sim_f"], 3),
                    _f(r["twin_f"], 3),
                    f"{gap:+.3f} ({gap / r['sim_f']:+.0%})" if r["sim_f"] else f"{gap:+.3f}",
                    f"{r['twin_falls']}/{r['walks']}",
                    _f(r["line_distance_m"]),
                    _f(r["line_stability"], 1),
                    _f(r["line_operator_f"], 1),
                    f"{math.degrees(r['heading_twin_rad']):+.1f} / "
                    f"{math.degrees(r['heading_sim_rad']):+.1f}",
                ]
            )
        out += _table(
            [
                "set (6.1 group)",
                "simulated F",
                "twin F",
                "gap",
                "twin falls",
                "straight: distance (m)",
                "stability",
                "operator F",
                "heading at the end, twin / nominal model (deg)",
            ],
            rows,
        )
        gaps = [r["twin_f"] - r["sim_f"] for r in twin["gap"]]
        worse = sum(g < 0 for g in gaps)
        asym = twin["asymmetry"]
        out += [
            f"On {robot} {worse} of {len(gaps)} sets score below their simulated F (mean gap "
            f"{sum(gaps) / len(gaps):+.3f}). Its straight walks end "
            f"{math.degrees(asym['mean_rad']):+.1f} deg off the nominal model's heading (standard "
            f"error {math.degrees(asym['se_rad']):.1f} deg over {asym['walks']} walks): the "
            "asymmetry "
            + (
                f"shows (beyond {rules['ASYMMETRY_SE']:g} standard errors and "
                f"{rules['ASYMMETRY_MIN_DEG']:g} deg), so the rule splits "
                f"{', '.join(twin['split_rule'])} per leg."
                if asym["shows"]
                else f"does not show (it needs {rules['ASYMMETRY_SE']:g} standard errors and "
                f"{rules['ASYMMETRY_MIN_DEG']:g} deg), so the rule splits nothing."
            ),
            "",
        ]
    out += [
        "## 2. The initial set",
        "",
        "The rule: the set the operator judged most stable on the straight walk, ties to the "
        "longer walk (the paper chose by visual inspection, mostly the walk's stability).",
        "",
    ]
    out += _table(
        ["twin", "initial set", "stability", "distance (m)"],
        [
            [
                robot,
                t["initial"],
                _f(next(r for r in t["gap"] if r["group"] == t["initial"])["line_stability"], 1),
                _f(next(r for r in t["gap"] if r["group"] == t["initial"])["line_distance_m"]),
            ]
            for robot, t in data["twins"].items()
        ],
    )
    scale = "F = 10 x distance (m) + 5 x stability (0 to 10) - 10 x fell"
    out += [
        "## 3-4. PG on the twins, scored by the emulated operator",
        "",
        f"The straight walk scored from the operator's entries ({scale}, the lab's RealScoring "
        "defaults). Per iteration: the best policy's operator-scored F (the paper's figure), the "
        f"iteration's mean, and X^i itself walked again {rules['REWALKS']} times on the twin and "
        "judged by the same rule (iteration 0: the initial set).",
        "",
    ]
    for arm in data["arms"]:
        role = "the rule's choice" if arm["main"] else "the other choice, for comparison"
        out += [f"### {arm['robot']}: {arm['name'].split(': ', 1)[1]} ({role})", ""]
        out += _table(
            ["iteration", "best policy F", "mean F", "X^i re-walked F", "X^i falls"],
            [
                [
                    str(p["iteration"]),
                    _f(p["best_policy_f"], 2),
                    _f(p["mean_f"], 2),
                    _f(p.get("rewalked_f"), 2),
                    f"{p.get('rewalked_falls', 0)}/{rules['REWALKS']}",
                ]
                for p in arm["curve"]
            ],
        )
        first, best, at = _rise(arm)
        if first is not None and best is not None:
            last = arm["curve"][-1]["iteration"]
            if best > first:
                line = (
                    f"PG raised the best policy's F from {first:.2f} (iteration 1) to "
                    f"{best:.2f} (iteration {at} of {last})."
                )
            else:
                line = (
                    f"PG did not raise the best policy's F above iteration 1's {first:.2f} "
                    f"in {last} iterations."
                )
            x0, xn = arm["curve"][0].get("rewalked_f"), arm["curve"][-1].get("rewalked_f")
            if x0 is not None and xn is not None:
                line += f" X^i re-walked: {x0:.2f} at the start, {xn:.2f} at the end."
            out += [line, ""]
    out += ["## Parameters learned, per leg", ""]
    for arm in data["arms"]:
        names = sorted(set(arm["start"]) | set(arm["final"]))
        learned = [
            n for n in names if n.rpartition("_")[0] in arm["learned"] or n in arm["learned"]
        ]
        out += [f"{arm['robot']}, {arm['name'].split(': ', 1)[1]}:", ""]
        out += _table(
            ["parameter", "start", "learned", "change"],
            [
                [
                    n,
                    f"{arm['start'][n]:.4g}",
                    f"{arm['final'][n]:.4g}",
                    f"{arm['final'][n] - arm['start'][n]:+.4g}",
                ]
                for n in learned
                if n in arm["start"] and n in arm["final"]
            ],
        )
    out += ["## Did splitting per leg help?", ""]
    rows = []
    for robot in data["twins"]:
        mine = {bool(a["split"]): a for a in data["arms"] if a["robot"] == robot}
        if len(mine) < 2:
            continue
        split, whole = mine[True], mine[False]
        f_split = split["curve"][-1].get("rewalked_f")
        f_whole = whole["curve"][-1].get("rewalked_f")
        _, b_split, _ = _rise(split)
        _, b_whole, _ = _rise(whole)
        helped = (
            "–"
            if f_split is None or f_whole is None
            else "yes"
            if f_split > f_whole
            else "no"
            if f_split < f_whole
            else "no difference"
        )
        rows.append(
            [
                robot,
                "asymmetric" if data["twins"][robot]["asymmetric"] else "symmetric",
                "yes" if data["twins"][robot]["asymmetry"]["shows"] else "no",
                _f(b_split),
                _f(b_whole),
                _f(f_split),
                _f(f_whole),
                helped,
            ]
        )
    out += _table(
        [
            "twin",
            "drawn",
            "asymmetry shows",
            "best policy F, split",
            "not split",
            "final X re-walked F, split",
            "not split",
            "splitting helped",
        ],
        rows,
    )
    out += [
        "Same twin, same seed, the same operator's draws at the same trial: the two campaigns "
        'differ in the split only. "Helped": the final X^N walked again scored higher split.',
        "",
        "## The operator's entries, from the audit trail",
        "",
    ]
    out += _table(
        [
            "twin",
            "entries sent",
            "in the audit trail",
            "matched",
            "lost",
            "counted twice / unknown",
            "scores",
            "corrections (learned / recorded only)",
            "invalid runs",
            "engine's history",
        ],
        [
            [
                a["robot"],
                str(a["sent"]),
                str(a["in_trail"]),
                str(a["matched"]),
                str(a["lost"]),
                str(a["extra"]),
                str(a["scores"]),
                f"{a['corrections']} ({a['corrections_applied']} / "
                f"{a['corrections_recorded_only']})",
                str(a["invalid"]),
                "agrees" if a["applied_per_trial_ok"] and a["engine_mean_ok"] else "DISAGREES",
            ]
            for a in data["audits"]
        ],
    )
    correction_rows = [
        [
            a["robot"],
            c["campaign"].split(": ", 1)[-1],
            str(c["iteration"]),
            str(c["policy"] + 1),
            _entry(c["typed"]),
            _entry(c["corrected"]),
            "learned from" if c["effect"] == "corrected" else c["effect"].replace("_", " "),
        ]
        for a in data["audits"]
        for c in a["correction_rows"]
    ]
    if correction_rows:
        out += ["Corrections, as the audit trail holds them (the entry, then its correction):", ""]
        out += _table(
            ["twin", "campaign", "iteration", "policy", "typed", "corrected to", "effect"],
            correction_rows,
        )
    labels = {a["campaign_id"]: a["name"].split(": ", 1)[-1] for a in data["arms"]}
    invalid = [
        [
            robot,
            labels.get(s["campaign_id"], ""),
            str(s["iteration"]),
            str(s["policy_index"] + 1),
            s["note"],
        ]
        for robot, rows_ in data["entries"].items()
        for s in rows_
        if s["action"] == "invalidate"
    ]
    if invalid:
        out += ["Invalid runs (each walked again):", ""]
        out += _table(["twin", "campaign", "iteration", "policy", "reason"], invalid)
    out += ["## Operator time", ""]
    rows = []
    total = 0.0
    for arm in data["arms"]:
        seconds = arm["trials_walked"] * (data["duration_s"] + data["reset_s"])
        total += seconds
        rows.append(
            [
                arm["robot"],
                arm["name"].split(": ", 1)[1],
                str(arm["trials_walked"]),
                _hours(seconds),
            ]
        )
    out += _table(["twin", "campaign", "walks (invalid ones too)", "operator time"], rows)
    out += [
        f"Each walk counted as {data['duration_s']:g} s of walking and {data['reset_s']:g} s of "
        f"reset (carry back, check, load the next set): {_hours(total)} of a person's time in "
        "all, before the step 1 walks.",
        "",
    ]
    return "\n".join(out)


def tables(text: str) -> str:
    """The report less its header (the ids, the command): what a rerun must give again."""
    return text.split(HEADER_END, 1)[1]
