"""``bhadyn run``: one transient simulation into a folder, and the table of its ``summary.json``
(ranges and means in mm, whirl in Hz, per measuring position in m from the bit)."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from bhadyn.cli.common import (
    INPUT_ERROR,
    SOLVER_FAILURE,
    JsonOpt,
    ModelArg,
    QuietOpt,
    SetOpt,
    StopSignals,
    check_out,
    console,
    err_console,
    escape,
    fail,
    load_or_exit,
    plural,
    print_json,
    print_table,
    progress_bar,
)
from bhadyn.cli.report import ReportOpt, record_beside, report_beside
from bhadyn.model import BHAModel

__all__ = ["run"]


def run(
    model: ModelArg = None,
    set_: SetOpt = None,
    duration: Annotated[
        float | None, typer.Option("--duration", help="Simulated time, s.", min=0.0)
    ] = None,
    revolutions: Annotated[
        float | None, typer.Option("--revolutions", help="Revolutions after the ramp.", min=0.0)
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("bhadyn-out"),
    as_json: JsonOpt = False,
    quiet: QuietOpt = False,
    report: ReportOpt = False,
) -> None:
    """Simulate the model in time (default: the laboratory rig's base case) and write
    result.nc, summary.json, trajectories.png and timeseries.png into --out.

    Ctrl-C (or SIGTERM) stops at the end of the step and writes what was computed (exit 130,
    143); a failed run keeps its states so far (exit 1)."""
    from bhadyn.studies import OutputWorkers, run_job

    # The output worker is forked first (no progress-bar thread yet): it imports the output
    # libraries on the other core while the model loads and the solver runs, then writes the
    # files. One that is not needed (bad input) is stopped.
    workers = OutputWorkers.start()
    try:
        m, sets, t_end = _prepared(model, set_, duration, revolutions, out)
        stop = StopSignals()
        with progress_bar(quiet or as_json) as bar:
            task = bar.add_task("simulating", total=t_end, sim=f"0/{t_end:.3g} s")

            def progress(t: float, total: float, steps: int) -> None:
                bar.update(task, completed=t, sim=f"{t:.3g}/{total:.3g} s simulated")

            with stop:  # Ctrl-C, SIGTERM: end at the step, keep what was computed
                summary = run_job(
                    m, out, duration=t_end, callback=progress, stop=stop, workers=workers
                )
    finally:
        if workers is not None:
            workers.close()
    if as_json:
        print_json(summary)
    else:
        _print_summary(m, summary, out)
    if report:
        report_beside(out, model=model, overrides=sets, quiet=as_json)
    else:
        record_beside(out, model=model, overrides=sets)
    _exit_unless_complete(summary, stop.signum, out)


def _prepared(
    model: Path | None,
    set_: list[str] | None,
    duration: float | None,
    revolutions: float | None,
    out: Path,
) -> tuple[BHAModel, list[str], float]:
    """The model of a run, its overrides and its simulated time (s), after the checks that
    refuse a run before it starts (exit 2)."""
    from bhadyn.analysis import minimum_duration, steady_window_problem
    from bhadyn.solve import duration_of

    if duration is not None and revolutions is not None:
        raise fail(
            f"--duration {duration:g} and --revolutions {revolutions:g}: give one, not both "
            "(--duration: the simulated time, s; --revolutions: the turns after the ramp)",
            INPUT_ERROR,
        )
    check_out(out)
    sets = list(set_ or [])
    if revolutions is not None:
        sets.append(f"solver.revolutions={revolutions}")
    m = load_or_exit(model, sets)
    if revolutions is not None and m.operation.rpm <= 0:
        raise fail(
            f"--revolutions {revolutions:g}: the string does not turn (operation.rpm = 0), so "
            "revolutions set no duration; allowed: --duration S",
            INPUT_ERROR,
        )
    t_end = duration if duration is not None else duration_of(m)
    # An error before the run rather than a run that cannot be summarised after it.
    _refuse_unmeasurable(m, t_end, given=duration is not None)
    problem = steady_window_problem(m, t_end)
    if problem is not None:
        more = (
            f" (or --revolutions ≥ {m.window.transient_revolutions + 1:g})"
            if m.operation.rpm > 0
            else ""
        )
        raise fail(
            f"a run of {t_end:.4g} s is too short: {problem}. Ask for --duration ≥ "
            f"{minimum_duration(m):.4g} s{more}, or discard less with --set "
            "window.transient_revolutions=N (or a shorter operation.ramp_time).",
            INPUT_ERROR,
        )
    return m, sets, t_end


def _refuse_unmeasurable(m: BHAModel, t_end: float, given: bool) -> None:
    """Exit 2 when a run of ``t_end`` s of ``m`` could not be summarised (other than by a
    too-short steady window, which ``run`` explains itself)."""
    from bhadyn.analysis import run_problems

    problems = [p for p in run_problems(m, t_end) if p[0] != "window"]
    if problems:
        where = {"duration": "--duration" if given else "the run's duration (solver)"}
        raise fail(
            "; ".join(f"{where.get(k, k)}: {v!r} — {msg}" for k, v, msg in problems),
            INPUT_ERROR,
        )


def _exit_unless_complete(summary: dict[str, Any], signum: int | None, out: Path) -> None:
    """Exit 128 + ``signum`` for an interrupted run, 1 for a failed one (saying what was kept
    in ``out``), nothing for a completed one."""
    status = summary["status"]
    if status == "SUCCESS":
        return
    kept = f"what was computed to t = {summary.get('time_reached_s', 0.0):.4g} s is in {out}/"
    if status == "INTERRUPTED" and signum is not None:
        name = signal.Signals(signum).name
        raise fail(f"interrupted by {name}: {summary['message']}; {kept}", 128 + signum)
    raise fail(f"run failed ({status}): {summary['message']}; {kept}", SOLVER_FAILURE)


def _num(value: Any, fmt: str = ".3f") -> str:
    return "—" if value is None else format(value, fmt)


def _print_summary(m: BHAModel, summary: dict[str, Any], out: Path) -> None:
    """The per-position table of ``summary``, its windows (s) and the run's statistics."""
    table = Table(
        title=escape(
            f"{m.name}: {m.operation.rpm:g} r/min, WOB {m.operation.wob:g} N, "
            f"μ {m.wellbore.friction:g}"
        )
    )
    cols = ("s m", "X mm", "Y mm", "x̄ mm", "ȳ mm", "contact", "whirl", "state")
    for col in (*cols, "X whole", "Y whole"):
        table.add_column(col, justify="right")
    for p in summary["positions"]:
        whole = p.get("whole_run") or {}
        w = p.get("whirl") or {}
        whirl = (
            f"{w['frequency_hz']:.3g} Hz {w['direction']}"
            if w.get("frequency_hz") is not None
            else "—"
        )
        table.add_row(
            f"{p['s_m']:g}",
            _num(p.get("x_range_mm")),
            _num(p.get("y_range_mm")),
            _num(p.get("x_mean_mm")),
            _num(p.get("y_mean_mm")),
            _num(p.get("contact_fraction"), ".2f"),
            whirl,
            p.get("state") or "—",
            _num(whole.get("x_range_mm")),
            _num(whole.get("y_range_mm")),
        )
    print_table(table)
    st = summary["window"]["steady"]
    console.print(
        f"steady window t = {st['start_s']:.4g} to {st['end_s']:.4g} s (ramp "
        f"{st['ramp_time_s']:g} s + {plural(st['transient_revolutions'], 'revolution')} "
        "discarded); "
        f"'whole': from rest, t = 0 to {summary['window']['whole_run']['end_s']:.4g} s",
        highlight=False,
    )
    if st.get("note") and summary["status"] == "SUCCESS":
        err_console.print(f"[bold yellow]warning:[/] {escape(st['note'])}", highlight=False)
    console.print(
        f"{plural(summary['steps'], 'step')}, "
        f"{plural(summary['newton_iterations'], 'Newton iteration')}, "
        f"{summary['simulated_time_s']:.3g} s simulated in {summary['wall_time_s']:.3g} s; "
        f"files in {out}/"
    )
