"""Printing campaign progress: a line per iteration, and a progress bar on a terminal."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, TextIO

from rich.console import Console
from rich.progress import Progress

from backend.client import Client
from backend.schemas.spec import CampaignSpec

DONE = ("finished", "cancelled")


def format_line(line: dict[str, Any]) -> str:
    """One iteration: X^i re-walked (mean +- sd) when the campaign re-walks, the best and mean
    walk of its policies; iteration 0 is the start X^0."""
    head = f"run {line['run']} iteration {line['iteration']:>3}:"
    if line.get("x_fitness") is not None:
        head += f" X re-walked {line['x_fitness']:.4f} +- {line['x_fitness_sd']:.4f}"
    if line["iteration"] == 0:
        return f"{head} (the start)"
    relevant = ",".join(line["relevant"])
    return (
        f"{head} best walk {line['best_walk_fitness']:.4f} mean {line['mean_fitness']:.4f} "
        f"experiments {line['experiments']} relevant {relevant}"
    )


class Printer:
    """Lines to ``stream``; a progress bar too when it is a terminal."""

    def __init__(self, total: int, stream: TextIO) -> None:
        self.console = Console(file=stream, highlight=False, soft_wrap=True)
        self.progress = Progress(console=self.console, transient=True, disable=not stream.isatty())
        self.task = self.progress.add_task("iterations", total=total)

    def __enter__(self) -> Printer:
        self.progress.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.progress.stop()

    def line(self, line: dict[str, Any]) -> None:
        self.console.print(format_line(line))
        self.progress.update(self.task, completed=max(line["iteration"], 0))


def local_progress(
    spec: CampaignSpec, folder: Path, workers: int | None, quiet: bool
) -> dict[str, Any]:
    """Run ``spec`` locally; lines go to stdout, or stderr when ``quiet`` (JSON on stdout)."""
    from backend.queue.local_run import LocalRun

    run = LocalRun(spec, folder, workers)
    with Printer(spec.n_iter, sys.stderr if quiet else sys.stdout) as printer:
        return run.run(printer.line)


def about(seconds: float) -> str:
    """A duration in words: "about 40 s", "about 7 min", "about 2 h 05 min"."""
    if seconds < 60:
        return f"about {max(1, round(seconds))} s"
    minutes = round(seconds / 60)
    return (
        f"about {minutes} min"
        if minutes < 60
        else f"about {minutes // 60} h {minutes % 60:02d} min"
    )


def eta_line(eta: dict[str, Any]) -> str | None:
    """The ETA (backend/services/estimate.py's rule) as a line, or None while there is none."""
    if eta["eta_s"] is None:
        return None if eta["workers"] else "ETA: no worker connected"
    return (
        f"ETA {about(eta['eta_s'])}: {eta['remaining_trials']} trials left, "
        f"{eta['seconds_per_trial']:.2f} s a trial, {eta['parallel']} at once"
    )


def watch(server: str, token: str, campaign_id: int) -> None:
    """Print the closed iterations of a campaign, then follow it live until it ends, with its
    ETA after each iteration; each iteration event carries its n_policies, so nothing is
    re-read."""
    with Client(server, token) as client:
        campaign = client.campaign(campaign_id)
        with Printer(campaign["n_iter"], sys.stdout) as printer:
            experiments = 0
            rows, cursor = client.iterations_and_cursor(campaign_id)
            printed = set()
            for row in rows:
                if row["status"] == "closed":
                    experiments += row["n_policies"]
                    printed.add((row["run_key"], row["iteration"]))
                    printer.line(_line(row["run_key"], row, experiments))
            if campaign["status"] in DONE:
                return
            if (eta := eta_line(client.eta(campaign_id))) is not None:
                printer.console.print(eta)
            for event in client.events(campaign_id, after=cursor):
                key = (event.get("run"), event.get("iteration"))
                if (
                    event["kind"] == "iteration"
                    and event["status"] == "closed"
                    and key not in printed
                ):
                    experiments += event["n_policies"]
                    printed.add(key)
                    printer.line(_line(event["run"], event, experiments))
                    if (eta := eta_line(client.eta(campaign_id))) is not None:
                        printer.console.print(eta)
                elif event["kind"] == "campaign" and event["status"] in DONE:
                    printer.console.print(f"campaign {campaign_id} {event['status']}")
                    return


def _line(run_key: int, closed: dict[str, Any], experiments: int) -> dict[str, Any]:
    """A closed iteration (a row of the list, or its event) as a printed line."""
    return {
        "run": run_key,
        "iteration": closed["iteration"],
        "best_walk_fitness": closed["best_walk_fitness"],
        "mean_fitness": closed["mean_fitness"],
        "experiments": experiments,
        "relevant": closed["report"]["relevant"],
    }
