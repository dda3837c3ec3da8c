"""What the commands share: the consoles, the common options, loading a model with ``--set``,
errors and exit codes, JSON on stdout, figures, signals and the progress bar.

Exit codes: 0 success, 1 a failed computation (solver, run or case; what was computed is
kept), 2 bad input (a model value, a file, an option), with a message on stderr naming the
field, the value and what is allowed; 130 and 143 an interruption by SIGINT (Ctrl-C) and
SIGTERM. :func:`guarded` wraps every command so that no exception reaches the user as a
traceback (``BHADYN_DEBUG=1`` shows it for an unexpected one). Messages are printed without
rich markup, so that text such as ``[length]`` is shown as written.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import json
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.measure import Measurement
from rich.progress import (
    BarColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from bhadyn.jsonable import json_ready
from bhadyn.model import DEFAULT_MODEL, BHAModel, ModelError, load_model

if TYPE_CHECKING:
    from bhadyn.studies import StudyEvent

__all__ = [
    "INPUT_ERROR",
    "SOLVER_FAILURE",
    "Interrupted",
    "StopSignals",
    "case_progress",
    "check_executor",
    "check_figure",
    "check_out",
    "capped_workers",
    "escape",
    "fitted_tables",
    "guarded",
    "interrupt_exit_code",
    "signals_interrupt",
    "JsonOpt",
    "ModelArg",
    "QuietOpt",
    "SchedulerOpt",
    "SetOpt",
    "SharedDirOpt",
    "ShortOpt",
    "WorkersOpt",
    "console",
    "err_console",
    "fail",
    "load_or_exit",
    "plural",
    "print_json",
    "print_table",
    "progress_bar",
    "save_figure",
]

INPUT_ERROR = 2
"""Exit code of bad input (a model value, a file, an option); a failed computation exits 1."""
SOLVER_FAILURE = 1
"""Exit code of a failed computation (what was computed is kept)."""

console = Console()
"""Human-readable output (stdout)."""
err_console = Console(stderr=True)
"""Errors, warnings and progress (stderr)."""

ModelArg = Annotated[
    Path | None,
    typer.Argument(
        help=f"Model TOML file, or a built-in model: {DEFAULT_MODEL} (the default), li2020-rig, "
        "lab-rig, field-prototype, directional-8.5in."
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a model value: dotted.path=value (repeatable)."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object to stdout.")]
WorkersOpt = Annotated[
    int | None,
    typer.Option(
        "--workers",
        min=1,
        help="Local processes, at most the cores available: more are capped, with a warning "
        "(default: all cores; 1: serial).",
    ),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", help="Run the cases on a Dask cluster: tcp://HOST:PORT."),
]
SharedDirOpt = Annotated[
    bool,
    typer.Option("--shared-dir", help="Dask workers write straight into --out (shared FS)."),
]
ShortOpt = Annotated[
    bool, typer.Option("--short", help="Coarse mesh, few revolutions (the CI form).")
]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress bar.")]


def load_or_exit(model: Path | str | None, sets: list[str] | None) -> BHAModel:
    """The model (a file, a built-in name, or None for the default) with ``--set`` overrides;
    on bad input, the message on stderr and exit code 2."""
    try:
        return load_model(model, sets or [])
    except ModelError as exc:
        raise fail(str(exc), INPUT_ERROR) from None


def fail(message: str, code: int = 1) -> typer.Exit:
    """Print ``message`` as an error on stderr, as written (no markup); the exit to raise
    (code 1: a failed computation, 2: bad input)."""
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)
    return typer.Exit(code)


def check_out(path: Path, option: str = "--out") -> None:
    """Exit 2 before any work when the output folder ``path`` cannot be written."""
    from bhadyn.io import OutputPathError, check_output_dir

    try:
        check_output_dir(path, option)
    except OutputPathError as exc:
        raise fail(str(exc), INPUT_ERROR) from None


def check_figure(path: Path | None, option: str = "--plot") -> None:
    """Exit 2 before any work when the figure path ``path`` (if any) cannot be written."""
    from bhadyn.io import OutputPathError, check_figure_path

    if path is None:
        return
    try:
        check_figure_path(path, option)
    except OutputPathError as exc:
        raise fail(str(exc), INPUT_ERROR) from None


def check_executor(workers: int | None, scheduler: str | None, shared_dir: bool = False) -> None:
    """Exit 2 for executor options that would be ignored: ``--workers`` (local processes)
    beside ``--scheduler`` (a Dask cluster), or ``--shared-dir`` without ``--scheduler``."""
    if scheduler is not None and workers is not None:
        raise fail(
            f"--workers {workers} and --scheduler {scheduler}: give one, not both (the cases "
            "run on the Dask cluster's workers, or in --workers local processes)",
            INPUT_ERROR,
        )
    if shared_dir and scheduler is None:
        raise fail(
            "--shared-dir applies to Dask workers only; allowed: with --scheduler "
            "tcp://HOST:PORT",
            INPUT_ERROR,
        )


class Interrupted(KeyboardInterrupt):
    """A signal (SIGTERM) turned into an interruption; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def interrupt_exit_code(exc: BaseException) -> int:
    """128 + the signal's number: 130 for SIGINT (Ctrl-C), 143 for SIGTERM."""
    return 128 + int(getattr(exc, "signum", signal.SIGINT))


def _install(handler: Callable[[int, FrameType | None], None]) -> dict[int, Any]:
    """Install ``handler`` for SIGINT and SIGTERM (in the main thread only); the old ones."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


@contextlib.contextmanager
def signals_interrupt() -> Iterator[None]:
    """SIGTERM interrupts the block as Ctrl-C does (an :class:`Interrupted`)."""

    def handler(signum: int, frame: FrameType | None) -> None:
        raise Interrupted(signum)

    old = _install(handler)
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


class StopSignals:
    """While active (a context), SIGINT and SIGTERM ask a run to stop at the end of its step:
    the instance is the run's ``stop`` callable, and ``signum`` the signal received. A second
    signal interrupts at once (:class:`Interrupted`)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, Any] = {}

    def __call__(self) -> bool:
        return self.signum is not None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:
            raise Interrupted(signum)
        self.signum = signum

    def __enter__(self) -> StopSignals:
        self._old = _install(self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, h in self._old.items():
            signal.signal(sig, h)


F = TypeVar("F", bound=Callable[..., Any])


def guarded(command: F) -> F:
    """``command`` with every exception turned into a message and an exit code: 2 for bad
    input (a model, a file, an option, a busy folder), 1 for a failed computation, 130/143 for
    an interruption. ``BHADYN_DEBUG=1`` re-raises an unexpected exception (a bug)."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except (typer.Exit, typer.Abort, typer.TyperException):  # typer's own exits
            raise
        except KeyboardInterrupt as exc:
            name = signal.Signals(interrupt_exit_code(exc) - 128).name
            raise fail(f"interrupted by {name}", interrupt_exit_code(exc)) from None
        except Exception as exc:  # noqa: BLE001 - the one place a command's errors end
            code = _exit_code(exc)
            if code == SOLVER_FAILURE and os.environ.get("BHADYN_DEBUG"):
                raise
            raise fail(_error_text(exc, code), code) from None

    return wrapper  # type: ignore[return-value]


def _exit_code(exc: Exception) -> int:
    """2 for the errors a user causes (bad model, study, file, option, busy folder), else 1."""
    from bhadyn.io import FolderBusyError, OutputPathError, ResultFileError
    from bhadyn.model import UnitError
    from bhadyn.studies import CalibrationError, StudyError

    user = (
        ModelError,
        UnitError,
        StudyError,
        CalibrationError,
        OutputPathError,
        ResultFileError,
        FolderBusyError,
    )
    return INPUT_ERROR if isinstance(exc, user) else SOLVER_FAILURE


def _error_text(exc: Exception, code: int) -> str:
    from bhadyn.solve import SolverError

    if code == INPUT_ERROR:
        return str(exc)
    if isinstance(exc, SolverError):
        return f"the computation failed: {exc}"
    if isinstance(exc, OSError):
        return f"cannot read or write a file: {exc}"
    if isinstance(exc, MemoryError):
        return "out of memory: the model is too large for this machine (fewer elements?)"
    return (
        f"the computation failed: {type(exc).__name__}: {exc} (set BHADYN_DEBUG=1 to see "
        "where)"
    )


def print_json(obj: Any) -> None:
    """Write ``obj`` to stdout as one line of JSON (NaN and infinities as null)."""
    sys.stdout.write(json.dumps(json_ready(obj), indent=None, allow_nan=False) + "\n")


def save_figure(fig: Any, path: Path) -> None:
    """Save a matplotlib figure at 130 dpi, atomically, making the folder if needed."""
    from bhadyn.io import save_figure as save

    save(fig, path, 130)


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


def case_progress(bar: Progress, label: str) -> Callable[[StudyEvent], None]:
    """A study runner's callback that shows its events on ``bar``: one task named ``label``
    (``cases``, ``cells``) added when the cases are planned, then the cases done (and which
    one just ended, done or failed)."""
    task: list[TaskID] = []

    def progress(ev: StudyEvent) -> None:
        if ev.kind == "planned":
            note = f"{ev.skipped} already done" if ev.skipped else ""
            task.append(bar.add_task(label, total=max(ev.total, 1), sim=note))
            if ev.total == 0:
                bar.update(task[0], completed=1)
            return
        mark = "[red]failed[/]" if ev.kind == "failed" else "done"
        bar.update(task[0], completed=ev.done, sim=f"{ev.done}/{ev.total} ({ev.case} {mark})")

    return progress


def capped_workers(workers: int | None) -> int | None:
    """``--workers`` capped at the cores this process may use
    (:func:`bhadyn.studies.capped_workers`), with a warning on stderr where it was more;
    None (the default: all cores) stays None."""
    from bhadyn.studies import available_cores
    from bhadyn.studies import capped_workers as cap

    if workers is None:
        return None
    capped = cap(workers)
    if capped < workers:
        err_console.print(
            f"[bold yellow]warning:[/] --workers {workers}: this machine gives the process "
            f"{plural(available_cores(), 'core')}; running {plural(capped, 'worker')}",
            highlight=False,
        )
    return capped


def plural(count: float, noun: str, many: str | None = None) -> str:
    """``count`` and ``noun``, in the plural (``many``, default ``noun + "s"``) unless the
    count reads 1: ``1 case``, ``2 cases``, ``0 cells``, ``1.5 revolutions``."""
    text = str(count) if isinstance(count, int) else f"{count:g}"
    return f"{text} {noun if text == '1' else (many or noun + 's')}"


def _natural_width(table: Table) -> int:
    """Width of ``table`` in terminal cells with no cell wrapped (its widest form)."""
    return Measurement.get(console, console.options.update_width(10_000), table).maximum


def _columns_of(table: Table, indices: Sequence[int], title: Any, no_wrap: bool) -> Table:
    """A copy of ``table`` with only the columns ``indices`` (same rows, style and box)."""
    part = copy.copy(table)
    part.title = title
    part.columns = [
        dataclasses.replace(
            table.columns[i],
            _cells=list(table.columns[i].cells),
            _index=j,
            no_wrap=no_wrap,
            overflow="fold",
        )
        for j, i in enumerate(indices)
    ]
    return part


def fitted_tables(table: Table, width: int, keys: Sequence[int] = (0,)) -> list[Table]:
    """``table`` laid out in ``width`` terminal columns without cutting a cell: the table
    itself where it fits unwrapped, else as few tables of consecutive columns as fit, each
    repeating the ``keys`` columns (those that name a row: the case, the position), the
    columns shared out so that the parts are of about one width, the first part with the
    title and the others titled "(continued)". A cell is never shortened with an ellipsis;
    only keys and one column wider than ``width`` together would wrap (folding at the
    edge)."""
    n = len(table.columns)
    key = [k for k in keys if 0 <= k < n]
    whole = _columns_of(table, range(n), table.title, no_wrap=True)
    if _natural_width(whole) <= width:
        return [whole]
    rest = [i for i in range(n) if i not in key]
    widths: dict[tuple[int, int], int] = {}

    def part_width(a: int, b: int) -> int:  # the part of rest[a:b] with the keys
        if (a, b) not in widths:
            indices = sorted([*key, *rest[a:b]])
            widths[a, b] = _natural_width(_columns_of(table, indices, None, no_wrap=True))
        return widths[a, b]

    # best[j][k]: the narrowest widest part of rest[:j] cut into k parts, and the cuts
    best: dict[tuple[int, int], tuple[int, tuple[int, ...]]] = {(0, 0): (0, ())}
    for k in range(1, len(rest) + 1):
        for j in range(k, len(rest) + 1):
            options = [
                (max(best[i, k - 1][0], part_width(i, j)), (*best[i, k - 1][1], j))
                for i in range(k - 1, j)
                if (i, k - 1) in best
            ]
            if options:
                best[j, k] = min(options)
        if best[len(rest), k][0] <= width:
            break
    cuts = best[len(rest), k][1]
    title = table.title
    parts = []
    for g, (a, b) in enumerate(zip((0, *cuts[:-1]), cuts, strict=True)):
        head = title if g == 0 else (f"{title} (continued)" if title else "(continued)")
        indices = sorted([*key, *rest[a:b]])
        part = _columns_of(table, indices, head, no_wrap=True)
        if _natural_width(part) > width:
            part = _columns_of(table, indices, head, no_wrap=False)
        parts.append(part)
    return parts


def print_table(table: Table, keys: Sequence[int] = (0,)) -> None:
    """Print ``table`` on stdout at the console's width, split by :func:`fitted_tables`
    (``keys``: the columns that name a row, repeated in each part) rather than cut."""
    for part in fitted_tables(table, console.width, keys):
        console.print(part)
