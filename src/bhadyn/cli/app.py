"""The ``bhadyn`` command line: parse, load, call public functions, write files, exit codes.

No physics lives here. Every command takes an optional model file or built-in model name
(default: ``li2020-model``, the calibrated laboratory rig of Li et al. 2020, docs/model.md)
and ``--set dotted.path=value`` overrides; bad input exits with code 2 and a message naming the
field, the value and what is allowed.

This module makes the typer app and registers the commands, in the order ``--help`` lists
them; each command lives in its own module of :mod:`bhadyn.cli`, what they share in
:mod:`bhadyn.cli.common`. The help pages rewrap each paragraph of a docstring at the
terminal's width (typer keeps a docstring's line breaks), and a flag shows no value type
(typer would show ``<bool>``).
"""

from __future__ import annotations

import atexit
import inspect
import os
import sys
import threading
from typing import Any

import typer
from typer.core import TyperCommand, TyperGroup

from bhadyn.cli.buckling import buckling
from bhadyn.cli.calibrate import calibrate
from bhadyn.cli.classify import classify
from bhadyn.cli.common import guarded
from bhadyn.cli.inspection import check, modes, static
from bhadyn.cli.map import map_
from bhadyn.cli.report import report
from bhadyn.cli.run import run
from bhadyn.cli.scale import scale
from bhadyn.cli.study import study

__all__ = ["Command", "Group", "app", "main", "paragraphs"]


def paragraphs(text: str | None) -> str | None:
    """``text`` (a docstring) with each paragraph on one line, paragraphs apart by a blank
    line, so that the help page wraps them at the terminal's width."""
    if text is None:
        return None
    return "\n\n".join(" ".join(p.split()) for p in inspect.cleandoc(text).split("\n\n"))


def _no_flag_type(params: list[Any]) -> None:
    """Show no value type for the flags among ``params`` (an empty metavar)."""
    for param in params:
        if getattr(param, "is_flag", False) and param.metavar is None:
            param.metavar = ""


class Command(TyperCommand):
    """A command whose help rewraps its docstring's paragraphs and shows no type for a
    flag."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.help = paragraphs(self.help)
        _no_flag_type(self.params)

    def get_help_option(self, ctx: Any) -> Any:
        """The ``--help`` flag, without a value type."""
        option = super().get_help_option(ctx)
        _no_flag_type([] if option is None else [option])
        return option


class Group(TyperGroup):
    """The ``bhadyn`` group: its ``--help`` flag shows no value type."""

    def get_help_option(self, ctx: Any) -> Any:
        """The ``--help`` flag, without a value type."""
        option = super().get_help_option(ctx)
        _no_flag_type([] if option is None else [option])
        return option


app = typer.Typer(
    cls=Group,
    help="bhadyn — dynamics of a drill string's bottom hole assembly in horizontal wells.",
    no_args_is_help=False,
    add_completion=False,
    pretty_exceptions_enable=False,
)

for _command in (check, static, modes, buckling, run, classify, scale, study, calibrate):
    app.command(cls=Command)(guarded(_command))  # no traceback reaches the user (guarded)
app.command(name="map", cls=Command)(guarded(map_))
app.command(cls=Command)(guarded(report))


def main() -> None:  # pragma: no cover - exits the process
    """Run the command line and end the process: the ``bhadyn`` console script.

    After the command (its files written and closed, its worker processes joined), the exit
    handlers run and the streams are flushed, then the process ends without the
    interpreter's teardown of its modules (numba's and LLVM's, matplotlib's, xarray's...),
    which cost 0.3-0.4 s of every ``bhadyn run`` on a 2-core machine. The exit code is the
    command's. :data:`app` itself (what tests and ``CliRunner`` call) exits normally."""
    code: int | str | None = 0
    try:
        app()
    except SystemExit as stop:
        code = stop.code
    if code is None:
        code = 0
    elif not isinstance(code, int):
        print(code, file=sys.stderr)
        code = 1
    main_thread = threading.main_thread()
    if any(t is not main_thread and t.is_alive() and not t.daemon for t in threading.enumerate()):
        sys.exit(code)  # a thread still at work: the interpreter's own shutdown joins it
    # what the interpreter does before its teardown: the exit handlers (multiprocessing's
    # among them), then the streams; output that cannot be written fails the command (120,
    # as the interpreter's own exit would)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        if stream is None:
            continue
        try:
            stream.flush()
        except (OSError, ValueError):
            if stream is sys.stdout:
                code = code or 120
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main()
