"""The `stridelab` command: the lab, the server, workers, campaigns, users and tokens."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Annotated, Any, Literal

import typer
import yaml
from pydantic import ValidationError

import sim_worker.simulation.cli
from backend.core.config import get_settings
from sim_worker.worker.contract import MAX_CLAIM_WAIT_S

app = typer.Typer(
    help="StrideLab: learn a NAO walking gait with PG and PGPR.", no_args_is_help=True
)
campaign_app = typer.Typer(help="Create, watch, export and run campaigns.", no_args_is_help=True)
user_app = typer.Typer(help="Users (straight in the database).", no_args_is_help=True)
token_app = typer.Typer(help="API tokens (straight in the database).", no_args_is_help=True)
account_app = typer.Typer(
    help="Your own account on a lab's server: log in, change your password, log out.",
    no_args_is_help=True,
)
app.add_typer(campaign_app, name="campaign")
app.add_typer(user_app, name="user")
app.add_typer(token_app, name="token")
app.add_typer(account_app, name="account")
operator_app = typer.Typer(
    help="The operator's side of real-robot campaigns (twins: an emulated operator).",
    no_args_is_help=True,
)
app.add_typer(operator_app, name="operator")

Server = Annotated[str, typer.Option(envvar="STRIDELAB_SERVER", help="the lab's URL")]
Token = Annotated[
    str, typer.Option(envvar="STRIDELAB_TOKEN", help="an API or login token", show_default=False)
]
RoleName = Literal["admin", "scientist", "operator", "viewer", "worker"]


@app.callback()
def main() -> None:
    """StrideLab command line."""


app.command("trial")(sim_worker.simulation.cli.trial)


def fail(message: str) -> typer.Exit:
    typer.secho(message, err=True, fg=typer.colors.RED)
    return typer.Exit(2)


@contextmanager
def remote(server: str, token: str | None) -> Iterator[None]:
    """A call to the lab's server: any failure becomes one line that says what to do.
    ``token`` None: a call that needs none (the log-in)."""
    import httpx

    from backend.client import ApiError

    if token is not None and not token:
        raise fail(
            "no token: set STRIDELAB_TOKEN or --token (`stridelab token create --user NAME`)"
        )
    try:
        yield
    except httpx.TransportError:
        raise fail(
            f"cannot reach the lab at {server}: is it running (`make run`)? "
            "Set STRIDELAB_SERVER or --server to its URL"
        ) from None
    except ApiError as error:
        if error.status_code == 401 and token is not None:
            raise fail(
                f"the server refused the token ({error.detail}): make a new one with "
                "`stridelab token create --user NAME` and set STRIDELAB_TOKEN"
            ) from None
        detail = error.detail if isinstance(error.detail, str) else json.dumps(error.detail)
        raise fail(f"the server refused (HTTP {error.status_code}): {detail}") from None


def load_spec(path: Path, iterations: int | None = None) -> Any:
    """A CampaignSpec from a YAML or JSON file; a bad field exits with its path and rule."""
    from backend.schemas.spec import CampaignSpec

    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise fail(f"cannot read {path}: {error}") from None
    if not isinstance(data, dict):
        raise fail(f"{path} must hold a mapping of spec fields")
    if iterations is not None:
        data.pop("N_iter", None)
        data["n_iter"] = iterations
    try:
        return CampaignSpec.model_validate(data)
    except ValidationError as error:
        lines = [f"  {'.'.join(map(str, e['loc']))}: {e['msg']}" for e in error.errors()]
        raise fail(f"{path} is not a valid campaign spec:\n" + "\n".join(lines)) from None


# -- database administration -------------------------------------------------------------------


@app.command()
def migrate() -> None:
    """Bring the database (STRIDELAB_DATABASE_URL) to the newest schema."""
    from backend.db.migrate import upgrade

    upgrade(get_settings().database_url)
    typer.echo("database is up to date")


@user_app.command("create")
def user_create(
    username: str,
    role: Annotated[RoleName, typer.Option(help="the user's role")] = "scientist",
    password: Annotated[
        str | None, typer.Option(help="omit to be asked; use --no-password for token-only")
    ] = None,
    no_password: Annotated[
        bool, typer.Option("--no-password", help="a token-only user (no password)")
    ] = False,
) -> None:
    """Create a user (a password has at least 8 characters, as the API asks)."""
    from pydantic import TypeAdapter, ValidationError

    from backend.db.enums import Role
    from backend.db.session import session_scope
    from backend.schemas.auth import UserCreate
    from backend.services import auth

    if password is not None and no_password:
        raise fail("give --password or --no-password, not both")
    if password is None and not no_password:
        password = typer.prompt("password", hide_input=True, confirmation_prompt=True)
    try:
        TypeAdapter(UserCreate).validate_python(
            {"username": username, "password": password, "role": role}
        )
    except ValidationError as error:
        problems = "; ".join(
            f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in error.errors(include_input=False)
        )
        raise fail(problems) from None
    try:
        with session_scope(get_settings().database_url) as session:
            auth.create_user(session, username, Role(role), password)
    except auth.AuthError as error:
        raise fail(str(error)) from None
    typer.echo(f"created {role} {username}")


def check_password(password: str, field: str = "password") -> None:
    """The API's password rule (PasswordChange.new_password), checked before anything is sent."""
    from pydantic import TypeAdapter

    from backend.schemas.auth import PasswordReset

    try:
        TypeAdapter(PasswordReset).validate_python({"new_password": password})
    except ValidationError as error:
        raise fail(f"{field}: {error.errors(include_input=False)[0]['msg']}") from None


@user_app.command("password")
def user_password(
    username: str,
    password: Annotated[str | None, typer.Option(help="omit to be asked; see --generate")] = None,
    generate: Annotated[
        bool, typer.Option("--generate", help="a random password, printed once")
    ] = False,
) -> None:
    """Reset a user's password (an admin's reset): their log-in sessions end."""
    from sqlalchemy import select

    from backend.db.models import User
    from backend.db.session import session_scope
    from backend.services import auth

    if password is not None and generate:
        raise fail("give --password or --generate, not both")
    if generate:
        password = auth.new_password()
    elif password is None:
        password = typer.prompt("new password", hide_input=True, confirmation_prompt=True)
    check_password(password)
    with session_scope(get_settings().database_url) as session:
        user = session.scalar(select(User).where(User.username == username))
        if user is None:
            raise fail(f"no user {username!r}")
        ended = auth.set_password(session, user, password)
    typer.echo(f"password of {username} set; {ended} log-in session(s) ended")
    if generate:
        typer.echo(f"new password: {password}")


@account_app.command("login")
def account_login(
    username: Annotated[str, typer.Option("--user", help="your user name")],
    server: Server = "http://127.0.0.1:8000",
) -> None:
    """Log in (asks the password) and print a session token for STRIDELAB_TOKEN (it expires
    after STRIDELAB_SESSION_HOURS; `stridelab account logout` ends it)."""
    from backend.client import Client

    password = typer.prompt("password", hide_input=True, err=True)  # stdout: the token alone
    with remote(server, None), Client.login(server, username, password) as client:
        typer.echo(client.http.headers["Authorization"].removeprefix("Bearer "))


@account_app.command("password")
def account_password(server: Server = "http://127.0.0.1:8000", token: Token = "") -> None:
    """Change your own password (asks the current one and the new one, twice); your other
    log-in sessions end."""
    from backend.client import Client

    current = typer.prompt("current password", hide_input=True, err=True)
    new = typer.prompt("new password", hide_input=True, confirmation_prompt=True, err=True)
    check_password(new, "new password")
    with remote(server, token), Client(server, token) as client:
        answer = client.change_password(current, new)
    typer.echo(f"password changed; {answer['sessions_ended']} other log-in session(s) ended")


@account_app.command("logout")
def account_logout(server: Server = "http://127.0.0.1:8000", token: Token = "") -> None:
    """End the log-in session of STRIDELAB_TOKEN on the server (it is refused from now on)."""
    from backend.client import Client

    with remote(server, token), Client(server, token) as client:
        ended = client.logout()
    typer.echo(f"logged out: session {ended['prefix']}... of {ended['username']} ended")


@token_app.command("create")
def token_create(
    username: Annotated[str, typer.Option("--user", help="the token's owner")],
    name: Annotated[str, typer.Option(help="a label for the token")] = "cli",
    new_worker: Annotated[bool, typer.Option(help="create --user as a worker first")] = False,
) -> None:
    """Print a new API token (shown once)."""
    from sqlalchemy import select

    from backend.db.enums import Role, TokenKind
    from backend.db.models import User
    from backend.db.session import session_scope
    from backend.services import auth

    with session_scope(get_settings().database_url) as session:
        if new_worker:
            user = auth.create_user(session, username, Role.worker, None)
        else:
            found = session.scalar(select(User).where(User.username == username))
            if found is None:
                raise fail(f"no user {username!r}")
            user = found
        typer.echo(auth.issue_token(session, user, name, TokenKind.api).token)


@app.command()
def bootstrap() -> None:
    """Migrate, create the first admin, register STRIDELAB_WORKER_TOKEN (docker-compose init)."""
    from backend.db.migrate import upgrade
    from backend.lab import first_admin, register_worker_token

    settings = get_settings()
    upgrade(settings.database_url)
    username, password = first_admin(settings)
    if password is not None:
        typer.echo(f"first admin: {username} / {password}")
    token = os.environ.get("STRIDELAB_WORKER_TOKEN", "")
    try:
        register_worker_token(settings, token)
    except ValueError as error:
        raise fail(str(error)) from None
    typer.echo("worker token registered")


@app.command()
def openapi() -> None:
    """Print the OpenAPI schema (JSON) of the REST API."""
    from backend.main import create_app

    typer.echo(json.dumps(create_app().openapi(), indent=2))


# -- running -------------------------------------------------------------------------------------


@app.command()
def serve(
    host: Annotated[str | None, typer.Option(help="bind address")] = None,
    port: Annotated[int | None, typer.Option(help="port")] = None,
    processes: Annotated[
        int, typer.Option(min=1, help="server processes on one PostgreSQL database")
    ] = 1,
) -> None:
    """Run the API server (migrates and recovers on start, once for all its processes)."""
    import uvicorn

    from backend.db.session import is_sqlite
    from backend.main import create_app, prepare_database
    from backend.serving import uvicorn_options

    settings = get_settings()
    host, port = host or settings.host, port or settings.port
    if processes == 1:
        uvicorn.run(create_app(settings), host=host, port=port, **uvicorn_options(settings))
        return
    if is_sqlite(settings.database_url):
        raise fail(
            "--processes > 1 needs PostgreSQL: SQLite takes one writer at a time, so more "
            "processes only queue on its lock; set STRIDELAB_DATABASE_URL=postgresql+psycopg://..."
        )
    prepare_database(settings)  # once, before the processes start: they skip it
    os.environ["STRIDELAB_PREPARE_ON_START"] = "false"
    uvicorn.run(
        "backend.main:create_app",
        factory=True,
        workers=processes,
        host=host,
        port=port,
        **uvicorn_options(settings),
    )


@app.command()
def lab(
    host: Annotated[str | None, typer.Option(help="bind address")] = None,
    port: Annotated[int | None, typer.Option(help="port")] = None,
    workers: Annotated[
        int | None, typer.Option(help="simulation workers (default: one per core)")
    ] = None,
) -> None:
    """The whole lab: migrate, first admin, the server and one simulation worker per core."""
    from backend.lab import PortTaken, run_lab

    try:
        run_lab(get_settings(), host, port, workers)
    except PortTaken as error:
        raise fail(str(error)) from None


@app.command()
def worker(
    server: Server,
    token: Annotated[
        str,
        typer.Option(envvar="STRIDELAB_WORKER_TOKEN", help="a worker token", show_default=False),
    ],
    name: Annotated[str | None, typer.Option(help="default: host-pid")] = None,
    max_trials: Annotated[int | None, typer.Option(help="stop after this many results")] = None,
    exit_when_idle: Annotated[
        bool, typer.Option(help="stop once the queue has stayed empty for --idle-s")
    ] = False,
    idle_s: Annotated[float, typer.Option(min=0.0, max=MAX_CLAIM_WAIT_S)] = 2.0,
) -> None:
    """Claim trials from SERVER over HTTP, run them, upload the results (until SIGTERM)."""
    from sim_worker.worker.runner import WorkerOptions, default_name
    from sim_worker.worker.runner import main as run_worker

    idle = idle_s if exit_when_idle else None
    run_worker(WorkerOptions(server, token, name or default_name(), max_trials, idle_s=idle))


# -- campaigns -------------------------------------------------------------------------------------


@campaign_app.command("create")
def campaign_create(
    spec: Annotated[Path, typer.Argument(help="a YAML or JSON campaign spec")],
    server: Server = "http://127.0.0.1:8000",
    token: Token = "",
    start: Annotated[bool, typer.Option(help="start it at once")] = True,
) -> None:
    """Create a campaign on the server; prints its id."""
    from backend.client import Client

    loaded = load_spec(spec)
    with remote(server, token), Client(server, token) as client:
        campaign = client.create_campaign(loaded.model_dump(mode="json"), start=start)
    typer.echo(campaign["id"])


@campaign_app.command("watch")
def campaign_watch(
    campaign_id: int, server: Server = "http://127.0.0.1:8000", token: Token = ""
) -> None:
    """Follow a campaign live: a line per iteration, a progress bar on a terminal."""
    from backend.watch import watch

    with remote(server, token):
        watch(server, token, campaign_id)


@campaign_app.command("export")
def campaign_export(
    campaign_id: int,
    server: Server = "http://127.0.0.1:8000",
    token: Token = "",
    format: Annotated[Literal["csv", "json"], typer.Option(help="csv or json")] = "json",
    output: Annotated[Path | None, typer.Option("-o", help="file (default: stdout)")] = None,
) -> None:
    """Export a campaign as CSV (a row per trial) or JSON (everything)."""
    from backend.client import Client

    with remote(server, token), Client(server, token) as client:
        data = client.export(campaign_id, format)
    if output is None:
        sys.stdout.buffer.write(data)
    else:
        output.write_bytes(data)
        typer.echo(f"wrote {output} ({len(data)} bytes, campaign {campaign_id} {format})", err=True)


@campaign_app.command("run")
def campaign_run(
    spec: Annotated[Path, typer.Argument(help="a YAML or JSON campaign spec")],
    local: Annotated[bool, typer.Option(help="run here, on a temporary SQLite database")] = False,
    iterations: Annotated[int | None, typer.Option(help="override N_iter")] = None,
    workers: Annotated[int | None, typer.Option(help="local worker processes")] = None,
    json_output: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Run a whole campaign in one command and print a line per iteration."""
    if not local:
        raise fail("only --local is supported; use `campaign create` for a server")
    from backend.watch import local_progress

    loaded = load_spec(spec, iterations)
    with tempfile.TemporaryDirectory(prefix="stridelab-local-") as folder:
        summary = local_progress(loaded, Path(folder), workers, quiet=json_output)
    if json_output:
        typer.echo(json.dumps(summary))
    if summary["status"] != "finished":
        raise fail(f"campaign ended {summary['status']}: {summary['status_reason']}")


@operator_app.command("emulate")
def operator_emulate(
    robot: Annotated[str, typer.Option(help="the twin's name, e.g. Nao-34")],
    server: Server = "http://127.0.0.1:8000",
    token: Token = "",
    seed: Annotated[int, typer.Option(help="the emulated operator's draws")] = 1,
) -> None:
    """An emulated operator for a robot twin, until Ctrl-C: takes the head of the robot's queue,
    walks it on the twin, enters the distance, stability and fall (rules: docs/real-robot.md).
    A twin's results are simulated."""
    import signal
    import threading

    from backend.client import Client
    from backend.reproduction.emulated_operator import Emulator

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with remote(server, token), Client(server, token) as client:
        try:
            emulator = Emulator(client, robot, seed)
        except LookupError as error:
            raise fail(str(error)) from None
        typer.echo(f"emulating the operator of {robot} (a twin: its results are simulated)")

        def said() -> None:
            last = emulator.sent[-1]
            typer.echo(
                f"trial {last.trial_id}: {last.action} -> {last.effect}"
                + (f" ({last.distance_m:.2f} m, {last.stability:g})" if last.distance_m else "")
            )

        with suppress(KeyboardInterrupt):
            emulator.run(stop, said)
    typer.echo(f"stopped after {len(emulator.sent)} entries")


@app.command()
def reproduce(
    section: Annotated[
        Literal["6.1", "6.2"], typer.Option(help="6.1: simulation; 6.2: robot twins")
    ] = "6.1",
    source: Annotated[
        int | None,
        typer.Option(
            help="6.2: the finished section 6.1 study to start from (default: the latest)"
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="6.2: the campaigns' and the operator's seed")] = 62,
    sessions: Annotated[int, typer.Option(min=2, max=5, help="6.1.1 sessions per algorithm")] = 5,
    iterations: Annotated[int | None, typer.Option(min=1, help="override N_iter (20)")] = None,
    duration: Annotated[float | None, typer.Option(help="override the walk's 20 s")] = None,
    workers: Annotated[int | None, typer.Option(help="local worker processes")] = None,
    out: Annotated[Path, typer.Option(help="the report; figures go beside it")] = Path(
        "docs/reproduction.md"
    ),
    from_study: Annotated[
        int | None, typer.Option(help="write the report of this finished study again, run nothing")
    ] = None,
) -> None:
    """Run the paper's section 6.1 (6.1.1 and 6.1.2) or 6.2 (robot twins) through the lab and
    write its report."""
    if section == "6.2":
        reproduce_62(source, seed, iterations, duration, workers, out, from_study)
        return
    from rich.progress import Progress

    from backend.db.session import session_scope
    from backend.reproduction import run as reproduction
    from backend.reproduction.report import write

    settings = get_settings()
    planned = reproduction.plan(sessions, iterations, duration)
    if from_study is not None:
        try:
            done = reproduction.load(settings.database_url, from_study, planned)
        except LookupError as error:
            raise fail(str(error)) from None
    else:
        with Progress(transient=True) as progress:
            bar = progress.add_task("trials", total=None)
            done = reproduction.run(
                settings.database_url,
                planned,
                workers,
                lambda count, total: progress.update(bar, completed=count, total=total),
            )
    first = planned[0].spec
    facts = {
        "cpus": workers or os.cpu_count() or 1,
        "n_iter": first.n_iter,
        "duration_s": first.task.duration_s,
        "T_r": first.T_r,
        "null_quantile": first.null_quantile,
        "null_draws": first.null_draws,
        "PR_start": first.PR_start,
        "rewalks": first.rewalk_count,
        "noise": first.task.noise,
    }
    chosen: dict[str, float | None] = {
        "--sessions": sessions if sessions != 5 else None,
        "--iterations": iterations,
        "--duration": duration,
    }
    command = " ".join(
        ["stridelab reproduce", *(f"{k} {v:g}" for k, v in chosen.items() if v is not None)]
    )
    with session_scope(settings.database_url) as session:
        write(session, done, facts, out, command)
    typer.echo(f"wrote {out} (study {done.study_id}, {done.wall_s / 60:.1f} min)")


def reproduce_62(
    source: int | None,
    seed: int,
    iterations: int | None,
    duration: float | None,
    workers: int | None,
    out: Path,
    from_study: int | None,
) -> None:
    """Section 6.2 on two twins: the report (docs/real-robot-study.md), its data beside it."""
    from backend.reproduction import section62
    from backend.reproduction.section62_report import render

    if from_study is not None:
        raise fail("--from-study is section 6.1's; for 6.2 name the source with --source ID")
    if out == Path("docs/reproduction.md"):
        out = Path("docs/real-robot-study.md")
    chosen: dict[str, float | None] = {
        "--source": source,
        "--seed": seed if seed != 62 else None,
        "--iterations": iterations,
        "--duration": duration,
    }
    command = " ".join(
        [
            "stridelab reproduce --section 6.2",
            *(f"{k} {v:g}" for k, v in chosen.items() if v is not None),
        ]
    )
    try:
        study = section62.run(
            get_settings(),
            source=source,
            seed=seed,
            iterations=iterations,
            duration_s=duration,
            workers=workers or os.cpu_count() or 1,
            command=command,
            progress=lambda line: typer.echo(line, err=True),
        )
    except section62.NoSource as error:
        raise fail(str(error)) from None
    data = study.to_json()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(render(data))
    out.with_suffix(".json").write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    typer.echo(f"wrote {out} and {out.with_suffix('.json')} (study {study.study_id})")
