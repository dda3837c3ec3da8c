"""``bhadyn study``: a parameter study (the cases of a grid) with a progress bar, and its tables
(ranges in mm, whirl in Hz, positions in m from the bit) beside the published reference."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from bhadyn.cli.common import (
    INPUT_ERROR,
    JsonOpt,
    QuietOpt,
    SchedulerOpt,
    SetOpt,
    SharedDirOpt,
    ShortOpt,
    WorkersOpt,
    capped_workers,
    case_progress,
    check_executor,
    check_out,
    console,
    err_console,
    escape,
    fail,
    interrupt_exit_code,
    plural,
    print_json,
    print_table,
    progress_bar,
    signals_interrupt,
)
from bhadyn.cli.report import ReportOpt, record_beside, report_beside
from bhadyn.model import ModelError, reference_for

if TYPE_CHECKING:
    from bhadyn.studies import StudyResult

__all__ = ["study"]


def study(
    name: Annotated[
        str,
        typer.Argument(help="positions, rpm, wob, friction, all, or a study TOML file."),
    ],
    model: Annotated[
        Path | None,
        typer.Option("--model", help="Base model TOML (default: the study's, else the rig)."),
    ] = None,
    set_: SetOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    shared_dir: SharedDirOpt = False,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Output folder (default bhadyn-study/NAME; 'all': DIR/NAME)."),
    ] = None,
    short: ShortOpt = False,
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
    report: ReportOpt = False,
) -> None:
    """Parameter study: the cases of a grid in parallel (or on a Dask cluster), resumable,
    with summary.csv and figures per study; `positions` is set beside the published reference
    table (Li et al., Energies 2020)."""
    from bhadyn.studies import StudyError, StudyFailedError, load_study, run_studies

    try:
        studies = load_study(name)
    except StudyError as exc:
        raise fail(str(exc), INPUT_ERROR) from None
    if out is None:
        out = Path("bhadyn-study") if name == "all" else Path("bhadyn-study") / studies[0].name
    check_out(out)
    check_executor(workers, scheduler, shared_dir)
    workers = capped_workers(workers)
    with progress_bar(quiet or as_json) as bar, signals_interrupt():
        try:  # Ctrl-C and SIGTERM end the pool; the finished cases stay for a resume
            results = run_studies(
                studies,
                out,
                model=model,
                overrides=set_ or [],
                short=True if short else None,
                workers=workers,
                scheduler=scheduler,
                shared_filesystem=shared_dir,
                callback=case_progress(bar, "cases"),
                nest=name == "all",
            )
        except (ModelError, StudyError) as exc:
            raise fail(str(exc), INPUT_ERROR) from None
        except StudyFailedError as exc:  # shown like any study; its failures exit 1 below
            err_console.print(f"[bold red]study failed:[/] {escape(str(exc))}", highlight=False)
            results = exc.results
        except KeyboardInterrupt as exc:
            raise fail(
                f"interrupted by {signal.Signals(interrupt_exit_code(exc) - 128).name}: the "
                f"cases finished so far are kept in {out}; the same command resumes",
                interrupt_exit_code(exc),
            ) from None
    if report:
        report_beside(out, model=model, overrides=set_ or [], quiet=as_json)
    else:
        record_beside(out, model=model, overrides=set_ or [])
    if as_json:
        print_json({"studies": [r.to_dict() for r in results]})
    else:
        for res in results:
            _print_study(res)
    failed = [(r.study.name, c) for r in results for c in r.failed]
    for sname, c in failed:
        why = c.error.splitlines()[0] if c.error else (c.summary or {}).get("message", "")
        err_console.print(
            f"[bold red]case {escape(sname)}/{c.case.id} failed:[/] {escape(why)}",
            highlight=False,
        )
    if failed:
        raise typer.Exit(1)


def _print_study(res: StudyResult) -> None:
    """The case table of one study's result, the reference table of a study without axes
    (the positions study) and the count of cases run, skipped and copied."""
    st = res.study
    table = Table(title=escape(f"{st.name}: {st.title}"))
    for col in ("case", *st.axis_paths, "s m", "X mm", "Y mm", "contact", "whirl", "state"):
        table.add_column(col, justify="right")
    for r in res.rows:
        has = r.get("x_range_mm") is not None
        whirl = (
            f"{r['whirl_frequency_hz']:.3g} Hz {r['whirl_direction']}"
            if r.get("whirl_frequency_hz") is not None
            else "—"
        )
        table.add_row(
            r["case"],
            *(str(r[p]) for p in st.axis_paths),
            f"{r['s_m']:g}",
            f"{r['x_range_mm']:.3f}" if has else "—",
            f"{r['y_range_mm']:.3f}" if has else "—",
            f"{r['contact_fraction']:.2f}" if has else "—",
            whirl,
            r.get("state") or r["status"],
        )
    print_table(table, keys=(0, len(st.axis_paths) + 1))  # the case and the position
    if not st.axes:
        _print_reference(res)
    counts = {h: sum(c.how == h for c in res.cases) for h in ("run", "skipped", "copied")}
    console.print(
        f"{plural(len(res.cases), 'case')} ({counts['run']} run, {counts['skipped']} already "
        f"done, {counts['copied']} copied); files in {res.directory}/",
        highlight=False,
    )


def _print_reference(res: StudyResult) -> None:
    """The study's ranges (mm) and states beside the reference table (Li et al., Energies
    2020) of its base model."""
    from bhadyn.studies import position_reference_rows

    ref = Table(title="beside the reference (Li et al., Energies 2020)")
    for col in ("s m", "X mm", "X ref", "Y mm", "Y ref", "state", "state named"):
        ref.add_column(col, justify="right")
    table_ref = reference_for(res.cases[0].case.model)[1] if res.cases else ()
    for r in position_reference_rows(res.rows, table_ref):
        ref.add_row(
            f"{r['s_m']:g}",
            "—" if r["x_mm"] is None else f"{r['x_mm']:.3f}",
            f"{r['x_ref_mm']:.2f}",
            "—" if r["y_mm"] is None else f"{r['y_mm']:.3f}",
            f"{r['y_ref_mm']:.2f}",
            r["state"] or "—",
            r["state_ref"] or "—",
        )
    print_table(ref)
