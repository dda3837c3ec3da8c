"""``bhadyn map``: a motion-state map, the state at one position over a grid of two parameters
(default: the rig's rotary speed 50–700 r/min × wall friction 0–0.5 at 1.0 m from the bit),
run as a resumable study; a table of the states, map.png and map.json."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from bhadyn.cli.common import (
    INPUT_ERROR,
    JsonOpt,
    ModelArg,
    QuietOpt,
    SchedulerOpt,
    SetOpt,
    SharedDirOpt,
    ShortOpt,
    WorkersOpt,
    capped_workers,
    case_progress,
    console,
    err_console,
    fail,
    plural,
    print_json,
    print_table,
    progress_bar,
)
from bhadyn.cli.report import report_beside
from bhadyn.model import ModelError

if TYPE_CHECKING:
    from bhadyn.studies import StateMap

__all__ = ["map_"]

#: Short names of the states in the terminal table.
_SHORT = {
    "resting contact": "rest",
    "dot-like circular motion": "dot",
    "circular arc swing": "arc",
    '"8" shape swing': "8",
    "forward whirl": "fwd whirl",
    "backward whirl": "bwd whirl",
    "irregular": "irreg",
}


def map_(
    model: ModelArg = None,
    x: Annotated[
        str,
        typer.Option(
            "--x",
            help="Swept along x: PATH=V1:V2:N (N values from V1 to V2) or PATH=A,B,C; SI, "
            "operation.rpm in r/min.",
        ),
    ] = "operation.rpm=50:700:8",
    y: Annotated[
        str, typer.Option("--y", help="Swept along y, as --x.")
    ] = "wellbore.friction=0:0.5:6",
    position: Annotated[
        float, typer.Option("--position", help="Measuring position of the map, m from the bit.")
    ] = 1.0,
    set_: SetOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    shared_dir: SharedDirOpt = False,
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("bhadyn-map"),
    short: ShortOpt = False,
    report: Annotated[
        bool,
        typer.Option(
            "--report", help="Also write report.html: the interactive map on one HTML page."
        ),
    ] = False,
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Motion-state map: run a grid of two parameters (default rotary speed × friction) as a
    resumable study, classify each cell at --position and write map.png (states coloured,
    lateral displacement as contours; failed cells crossed out) and map.json into --out."""
    from bhadyn.studies import StudyError, run_state_map

    workers = capped_workers(workers)
    with progress_bar(quiet or as_json) as bar:
        try:
            result = run_state_map(
                x,
                y,
                out,
                model=model,
                position=position,
                overrides=set_ or [],
                short=short,
                workers=workers,
                scheduler=scheduler,
                shared_filesystem=shared_dir,
                callback=case_progress(bar, "cells"),
            )
        except (ModelError, StudyError) as exc:
            raise fail(str(exc), INPUT_ERROR) from None
    if report:
        report_beside(out, model=model, overrides=set_ or [], quiet=as_json)
    if as_json:
        print_json(result.to_dict() | {"directory": str(out)})
    else:
        _print_map(result)
    failed = [c for c in result.cells if c.status == "failed"]
    if failed:
        err_console.print(
            f"[bold yellow]warning:[/] {plural(len(failed), 'cell')} failed and "
            f"{'is' if len(failed) == 1 else 'are'} shown as such: "
            + "; ".join(f"{c.case}: {c.message.splitlines()[0][:100]}" for c in failed[:3]),
            highlight=False,
        )


def _print_map(res: StateMap) -> None:
    """The grid as a table (top row: the largest y value), then the counts and the files."""
    table = Table(title=f"motion state at {res.position_m:g} m from the bit — {res.title}")
    corner = f"{res.y_path.rsplit('.', 1)[-1]} \\ {res.x_path.rsplit('.', 1)[-1]}"
    table.add_column(corner, justify="right")
    for v in res.x_values:
        table.add_column(f"{v:.4g}", justify="center")
    grid: dict[tuple[int, int], str] = {}
    for c in res.cells:
        if c.status == "ok":
            grid[(c.ix, c.iy)] = _SHORT.get(c.state or "", c.state or "?")
        else:
            grid[(c.ix, c.iy)] = "[red]FAILED[/]" if c.status == "failed" else "n/m"
    for iy in reversed(range(len(res.y_values))):
        table.add_row(
            f"{res.y_values[iy]:.4g}",
            *(grid.get((ix, iy), "—") for ix in range(len(res.x_values))),
        )
    print_table(table)
    counts = ", ".join(f"{k}: {v}" for k, v in res.counts().items())
    console.print(
        f"{plural(len(res.cells), 'cell')} ({counts}); n/m: ran, but no steady state; files in "
        f"{res.directory}/ (map.png, map.json, summary.csv)",
        highlight=False,
    )
