"""`stridelab trial`: one simulated trial from the command line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal

import typer
from pydantic import ValidationError

from sim_worker.simulation.gait import ParameterError
from sim_worker.simulation.tasks import (
    DEFAULT_OMEGA_RAD_PER_S,
    DEFAULT_RADIUS_M,
    DEFAULT_SPEED_M_PER_S,
    NoiseLevel,
    Task,
)

TaskKind = Literal["circle", "line", "turn"]


def read_params(path: Path | None) -> dict[str, float]:
    """The JSON object of parameter values in ``path`` (empty: all defaults)."""
    if path is None:
        return {}
    try:
        loaded = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise typer.BadParameter(f"cannot read a JSON object from {path}: {error}") from None
    if not isinstance(loaded, dict):
        raise typer.BadParameter(f"{path} must hold a JSON object of parameter values")
    return loaded


def trial(
    task: Annotated[TaskKind, typer.Option(help="circle, line or turn (on the spot)")] = "circle",
    radius: Annotated[float, typer.Option(help="circle radius in m (+: counter-clockwise)")] = (
        DEFAULT_RADIUS_M
    ),
    speed: Annotated[float, typer.Option(help="nominal speed in m/s (circle, line)")] = (
        DEFAULT_SPEED_M_PER_S
    ),
    omega: Annotated[float, typer.Option(help="yaw rate in rad/s (turn)")] = (
        DEFAULT_OMEGA_RAD_PER_S
    ),
    command_radius: Annotated[
        float | None,
        typer.Option(help="command the gait for this radius in m (circle, line); scored as asked"),
    ] = None,
    duration: Annotated[float, typer.Option(help="trial duration in s")] = 20.0,
    noise: Annotated[NoiseLevel, typer.Option(help="trial-to-trial variation: none, sim, real")] = (
        "sim"
    ),
    params: Annotated[
        Path | None, typer.Option(help="JSON file of gait parameter values; defaults for the rest")
    ] = None,
    seed: Annotated[int, typer.Option(help="seed of the trial-to-trial variation")] = 0,
    json_output: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Run one simulated trial of the NAO gait and print its metrics."""
    from sim_worker.simulation.trial import run_trial  # MuJoCo: imported by this command alone

    values = read_params(params)
    try:
        chosen = Task(
            kind=task,
            duration_s=duration,
            speed_m_per_s=speed if task != "turn" else None,
            radius_m=radius if task == "circle" else None,
            omega_rad_per_s=omega if task == "turn" else None,
            command_radius_m=command_radius,
            noise=noise,
        )
        outcome = run_trial(values, chosen, seed=seed)
    except ParameterError as error:
        typer.echo(f"error: parameter {error}", err=True)
        raise typer.Exit(2) from None
    except ValidationError as error:
        messages = "; ".join(str(e["msg"]).removeprefix("Value error, ") for e in error.errors())
        typer.echo(f"error: task: {messages}", err=True)
        raise typer.Exit(2) from None
    metrics = outcome.metrics.model_dump()
    if json_output:
        typer.echo(json.dumps(metrics))
        return
    for key, value in metrics.items():
        typer.echo(f"{key:>12}: {value}")
