"""``bhadyn report``: one self-contained HTML page of a results folder (a run, a study, a
``study all`` folder, a calibration or a motion-state map), and what ``--report`` of the other
commands shares: the command line that made the results and writing the page beside them."""

from __future__ import annotations

import shlex
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated

import typer

from bhadyn.cli.common import INPUT_ERROR, JsonOpt, console, err_console, fail, print_json

__all__ = ["ReportOpt", "command_line", "record_beside", "report", "report_beside"]

ReportOpt = Annotated[
    bool,
    typer.Option(
        "--report",
        help="Also write report.html beside the results: one self-contained HTML page "
        "(model, summary, interactive orbits and time series).",
    ),
]


def command_line() -> str:
    """The command as typed (``bhadyn ...``), for the footer of a report."""
    args = sys.argv[1:]
    name = Path(sys.argv[0]).name if sys.argv else ""
    if name.startswith("bhadyn") or name == "__main__.py":
        return shlex.join(["bhadyn", *args])
    return "bhadyn (called from Python)"


def record_beside(
    directory: Path, *, model: str | Path | None = None, overrides: Iterable[str] = ()
) -> None:
    """Record how the results in ``directory`` were made (``provenance.json``), so that a
    later ``bhadyn report`` shows the model as given; a failure to write it is reported on
    stderr and does not fail the command (the results are written)."""
    from bhadyn.studies import record_provenance

    try:
        record_provenance(directory, command=command_line(), model=model, overrides=overrides)
    except OSError as exc:
        err_console.print(f"provenance.json not written: {exc}", highlight=False, markup=False)


def report_beside(
    directory: Path,
    *,
    model: str | Path | None = None,
    overrides: Iterable[str] = (),
    quiet: bool = False,
    record: bool = True,
) -> Path:
    """Record how the results in ``directory`` were made (``provenance.json``: the command,
    the model as given) and write ``directory/report.html``; print where. A report that cannot
    be written exits 1 (the results stay)."""
    from bhadyn.studies import PlotlyMissing, ReportError, record_provenance, write_report

    command = command_line()
    try:
        if record:
            record_provenance(directory, command=command, model=model, overrides=overrides)
        path = write_report(directory, command=command)
    except (ReportError, PlotlyMissing, OSError) as exc:
        raise fail(f"report not written: {exc}") from None
    if not quiet:
        err_console.print(f"report: {path} ({path.stat().st_size / 1e6:.1f} MB)", highlight=False)
    return path


def report(
    directory: Annotated[
        Path,
        typer.Argument(
            help="A results folder: of bhadyn run, study (one or 'all'), calibrate or map."
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="The HTML file to write (default DIR/report.html)."),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Write one self-contained HTML report of a results folder: the model in SI and as given,
    the summary with the reasons behind each verdict, interactive orbits in the clearance
    circle, time series, a study's trajectory grid and ranges, a calibration's residuals, a
    map's states. No network needed to open it: plotly.js and the data are inlined."""
    from bhadyn.studies import PlotlyMissing, ReportError, folder_kind, write_report

    try:
        kind = folder_kind(directory)
        path = write_report(directory, out, command=command_line())
    except ReportError as exc:
        raise fail(str(exc), INPUT_ERROR) from None
    except PlotlyMissing as exc:
        raise fail(str(exc)) from None
    size = path.stat().st_size
    if as_json:
        print_json({"report": str(path), "kind": kind, "bytes": size})
        return
    console.print(f"{kind} report: {path} ({size / 1e6:.1f} MB)", highlight=False)
