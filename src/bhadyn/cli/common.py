"""What the commands share: the consoles, the common options, loading a model with ``--set``,
errors and exit codes, JSON on stdout, figures and the progress bar.

Exit codes: 0 success, 1 a failed computation (solver, run or case), 2 bad input (a model
value, a file, an option), with a message on stderr naming the field, the value and what is
allowed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from bhadyn.jsonable import json_ready
from bhadyn.model import BHAModel, ModelError, load_model

__all__ = [
    "INPUT_ERROR",
    "JsonOpt",
    "ModelArg",
    "SchedulerOpt",
    "SetOpt",
    "WorkersOpt",
    "console",
    "err_console",
    "fail",
    "load_or_exit",
    "print_json",
    "progress_bar",
    "save_figure",
]

INPUT_ERROR = 2
"""Exit code of bad input (a model value, a file, an option); a failed computation exits 1."""

console = Console()
"""Human-readable output (stdout)."""
err_console = Console(stderr=True)
"""Errors, warnings and progress (stderr)."""

ModelArg = Annotated[
    Path | None,
    typer.Argument(
        help="Model TOML file, or a built-in model: li2020-model (the default), li2020-rig, "
        "lab-rig, field-prototype."
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a model value: dotted.path=value (repeatable)."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object to stdout.")]
WorkersOpt = Annotated[
    int | None,
    typer.Option("--workers", min=1, help="Local processes (default: all cores; 1: serial)."),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", help="Run the cases on a Dask cluster: tcp://HOST:PORT."),
]


def load_or_exit(model: Path | str | None, sets: list[str] | None) -> BHAModel:
    """The model (a file, a built-in name, or None for the default) with ``--set`` overrides;
    on bad input, the message on stderr and exit code 2."""
    try:
        return load_model(model, sets or [])
    except ModelError as exc:
        err_console.print(f"[bold red]error:[/] {exc}", highlight=False)
        raise typer.Exit(INPUT_ERROR) from None


def fail(message: str, code: int = 1) -> typer.Exit:
    """Print ``message`` as an error on stderr; the exit to raise (code 1: a failed
    computation, 2: bad input)."""
    err_console.print(f"[bold red]error:[/] {message}", highlight=False)
    return typer.Exit(code)


def print_json(obj: Any) -> None:
    """Write ``obj`` to stdout as one line of JSON (NaN and infinities as null)."""
    sys.stdout.write(json.dumps(json_ready(obj), indent=None, allow_nan=False) + "\n")


def save_figure(fig: Any, path: Path) -> None:
    """Save a matplotlib figure at 130 dpi, making the folder if needed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)


def progress_bar(quiet: bool) -> Progress:
    """A progress bar on stderr (disabled when ``quiet``) whose tasks carry a ``sim`` field:
    the simulated time or the cases done, printed beside the bar and the wall time."""
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[sim]}"),
        TextColumn("wall"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=err_console,
        disable=quiet,
        transient=False,
    )
