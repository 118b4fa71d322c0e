"""The paper's section 6.1 on the real simulator: examples/paper-pg.yaml and paper-pgpr.yaml.

    .venv/bin/python bench/paper_campaigns.py --seeds 3 --json
    .venv/bin/python bench/paper_campaigns.py --seeds 1 --split      # 6.1.2's run tree as well

Each seed (campaign seed 2009, 2010, ...) runs every algorithm through the local campaign runner
(`stridelab campaign run --local`: SQLite queue, worker processes, real MuJoCo walks) and reports
F_0 (mean fitness of iteration 1's policies, the paper's "fitness at the first iteration"), the
best fitness (best single walk), the check fitness of the final X (mean F over 8 fixed walk
seeds), the final parameter set (Table 1), the parameters PGPR froze and when (Table 2), the
experiments (eqs. 3 and 4) and the measured relevance R^i(j) at every iteration.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml
from sqlalchemy import select

from backend.db.models import Iteration, Run
from backend.db.session import session_scope
from backend.queue.local_run import LocalRun
from backend.schemas.spec import CampaignSpec
from sim_worker.simulation.metrics import FitnessWeights
from sim_worker.simulation.trial import run_trial

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FIRST_SEED = 2009
CHECK_SEEDS = range(1000, 1008)


def load_spec(example: str, seed: int, overrides: dict[str, Any]) -> CampaignSpec:
    data = {**yaml.safe_load((EXAMPLES / example).read_text()), "seed": seed, **overrides}
    if "n_iter" in overrides:
        data.pop("N_iter", None)
    return CampaignSpec.model_validate(data)


def check_fitness(spec: CampaignSpec, values: dict[str, float]) -> list[float]:
    """F of ``values`` over CHECK_SEEDS fixed walk seeds (no perturbation): the set's own worth."""
    weights = FitnessWeights(**spec.weights.model_dump())
    walks = [run_trial(values, spec.task, seed=s, weights=weights) for s in CHECK_SEEDS]
    return mean_sd([walk.metrics.fitness for walk in walks])


def run_campaign(spec: CampaignSpec, workers: int) -> dict[str, Any]:
    """One campaign to the end; its summary and every closed iteration's engine report."""
    with tempfile.TemporaryDirectory(prefix="paper-campaign-") as folder:
        local = LocalRun(spec, Path(folder), workers)
        summary = local.run(lambda line: None)
        with session_scope(local.url) as session:
            rows = session.scalars(
                select(Iteration)
                .where(Iteration.campaign_id == local.campaign_id)
                .order_by(Iteration.run_key, Iteration.iteration)
            )
            reports = [(row.run_key, row.report) for row in rows if row.report is not None]
            runs = session.scalars(select(Run).where(Run.campaign_id == local.campaign_id))
            names = {run.run_key: run.name for run in runs}
    return {"summary": summary, "reports": reports, "run_names": names}


def root_result(spec: CampaignSpec, done: dict[str, Any]) -> dict[str, Any]:
    """The root run's figures (the whole campaign without splitting)."""
    reports = [r for key, r in done["reports"] if key == 0]
    learned = {p.name for p in spec.complete_parameters() if p.learned}
    frozen = [
        {"name": name, "value": r["x_after"][name], "iteration": r["iteration"]}
        for r in reports
        for name in r["frozen_now"]
    ]
    relevance: dict[str, list[float]] = {}
    for r in reports:
        if r["iteration"] >= spec.PR_start:
            for name, value in r["relevance"].items():
                if value is not None:
                    relevance.setdefault(name, []).append(value)
    return {
        "seed": spec.seed,
        "F_0": reports[0]["mean_fitness"],
        "best_fitness": reports[-1]["best_fitness"],
        "best_by_iteration": [r["best_fitness"] for r in reports],
        "mean_by_iteration": [r["mean_fitness"] for r in reports],
        "experiments": reports[-1]["experiments"],
        "iterations": len(reports),
        "final_values": {n: v for n, v in reports[-1]["x_after"].items() if n in learned},
        "final_check_fitness": check_fitness(spec, reports[-1]["x_after"]),
        "frozen": frozen,
        "relevance_by_iteration": [r["relevance"] for r in reports],
        "relevance_from_PR_start": {
            n: [min(v), statistics.median(v), max(v)] for n, v in relevance.items()
        },
    }


def split_result(done: dict[str, Any]) -> list[dict[str, Any]]:
    """Table 3 style: each run of the split tree, its best fitness and where it forked."""
    runs: dict[int, list[dict[str, Any]]] = {}
    for key, report in done["reports"]:
        runs.setdefault(key, []).append(report)
    return [
        {
            "run": done["run_names"][key],
            "first_iteration": reports[0]["iteration"],
            "best_fitness": reports[-1]["best_fitness"],
            "experiments": reports[-1]["experiments"],
        }
        for key, reports in sorted(runs.items())
    ]


def mean_sd(values: list[float]) -> list[float]:
    return [statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0]


def aggregate(results: list[dict[str, Any]], pg_experiments: float | None) -> dict[str, Any]:
    finals: dict[str, list[float]] = {}
    for result in results:
        for name, value in result["final_values"].items():
            finals.setdefault(name, []).append(value)
    table1 = {}
    for name, values in finals.items():
        mean, sd = mean_sd(values)
        table1[name] = {"mean": mean, "sd": sd, "sd_pct": 100 * sd / abs(mean) if mean else None}
    experiments = statistics.fmean(r["experiments"] for r in results)
    saved = None if pg_experiments is None else 100 * (1 - experiments / pg_experiments)
    return {
        "F_0": mean_sd([r["F_0"] for r in results]),
        "best_fitness": mean_sd([r["best_fitness"] for r in results]),
        "final_check_fitness": mean_sd([r["final_check_fitness"][0] for r in results]),
        "experiments": experiments,
        "saved_vs_pg_pct": saved,
        "n_frozen": [len(r["frozen"]) for r in results],
        "final_values": table1,
    }


def tables(out: dict[str, Any]) -> str:
    """Per algorithm: F_0, best, experiments, Table 1 (final values) and Table 2 (freezes)."""
    lines = []
    for algorithm, result in out["algorithms"].items():
        summary = result["summary"]
        saved = summary["saved_vs_pg_pct"]
        lines.append(
            f"{algorithm}: F_0 {summary['F_0'][0]:.3f} ± {summary['F_0'][1]:.3f}, best "
            f"{summary['best_fitness'][0]:.3f} ± {summary['best_fitness'][1]:.3f}, final X "
            f"{summary['final_check_fitness'][0]:.3f} ± {summary['final_check_fitness'][1]:.3f}"
            f" (X^0 {out['initial_check_fitness'][0]:.3f}), experiments "
            f"{summary['experiments']:.1f}" + ("" if saved is None else f" ({saved:+.1f} % saved)")
        )
        lines += [
            f"  {name:8} {v['mean']:.4f} ± {v['sd']:.4f} ({v['sd_pct'] or 0:.1f} %)"
            for name, v in summary["final_values"].items()
        ]
        for seed in result["seeds"]:
            frozen = ", ".join(
                f"{f['name']} = {f['value']:.4f} ({f['iteration']})" for f in seed["frozen"]
            )
            lines.append(
                f"  seed {seed['seed']}: best {seed['best_fitness']:.3f}, "
                f"N {seed['experiments']}; frozen: {frozen or 'none'}"
            )
    lines += [
        f"split run {r['run']} from iteration {r['first_iteration']}: best {r['best_fitness']:.3f}"
        for r in out.get("split", [])
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=FIRST_SEED)
    parser.add_argument("--iterations", type=int, help="override N_iter")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--algorithms", default="pg,pgpr", help="comma list of pg, pgpr")
    parser.add_argument("--split", action="store_true", help="also the split mode (6.1.2)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=YAML",
        help="override a spec field, e.g. --set T_r=0.02 (calibration)",
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    overrides: dict[str, Any] = {
        k: yaml.safe_load(v) for k, v in (s.split("=", 1) for s in args.set)
    }
    if args.iterations is not None:
        overrides["n_iter"] = args.iterations
    started = time.perf_counter()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    out: dict[str, Any] = {"seeds": list(seeds), "overrides": overrides, "algorithms": {}}
    pg_experiments = None
    spec = load_spec("paper-pg.yaml", args.first_seed, overrides)
    initial = {p.name: p.initial for p in spec.complete_parameters() if p.initial is not None}
    out["initial_check_fitness"] = check_fitness(spec, initial)
    for algorithm in args.algorithms.split(","):
        results = []
        for seed in seeds:
            spec = load_spec(f"paper-{algorithm}.yaml", seed, overrides)
            results.append(root_result(spec, run_campaign(spec, args.workers)))
            print(
                f"{algorithm} seed {seed}: {time.perf_counter() - started:.0f} s", file=sys.stderr
            )
        summary = aggregate(results, pg_experiments if algorithm != "pg" else None)
        pg_experiments = summary["experiments"] if algorithm == "pg" else pg_experiments
        out["algorithms"][algorithm] = {"summary": summary, "seeds": results}
    if args.split:
        spec = load_spec("paper-pgpr.yaml", args.first_seed, {**overrides, "split": True})
        out["split"] = split_result(run_campaign(spec, args.workers))
    out["wall_s"] = time.perf_counter() - started
    print(json.dumps(out, indent=1) if args.json else tables(out))


if __name__ == "__main__":
    main()
