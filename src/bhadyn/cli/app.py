"""The ``bhadyn`` command line: parse, load, call public functions, write files, exit codes.

No physics lives here. Every command takes an optional model file or built-in model name
(default: ``li2020-model``, the calibrated laboratory rig of Li et al. 2020, docs/model.md)
and ``--set dotted.path=value`` overrides; bad input exits with code 2 and a message naming the
field, the value and what is allowed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from bhadyn.model import BHAModel, ModelError, dump_toml, load_model
from bhadyn.studies.job import json_safe

app = typer.Typer(
    help="bhadyn — dynamics of a drill string's bottom hole assembly in horizontal wells.",
    no_args_is_help=False,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console()
err_console = Console(stderr=True)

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


def _load(model: Path | None, sets: list[str] | None) -> BHAModel:
    try:
        return load_model(model, sets or [])
    except ModelError as exc:
        err_console.print(f"[bold red]error:[/] {exc}", highlight=False)
        raise typer.Exit(2) from None


def _fail(message: str, code: int = 1) -> typer.Exit:
    err_console.print(f"[bold red]error:[/] {message}", highlight=False)
    return typer.Exit(code)


def _json(obj: Any) -> None:
    sys.stdout.write(json.dumps(json_safe(obj), indent=None, allow_nan=False) + "\n")


def _save(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)


@app.command()
def check(model: ModelArg = None, set_: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Validate a model and print it resolved in SI, with its derived numbers."""
    m = _load(model, set_)
    derived = m.derived()
    if as_json:
        _json({"model": m.model_dump(mode="json"), "derived": derived})
        return
    console.print(f"[bold]model {m.name}[/] — valid; resolved in SI:\n")
    sys.stdout.write(dump_toml(m) + "\n")
    table = Table(title="derived numbers (SI)")
    for col in ("section", "kind", "length m", "mass kg", "EI N·m²", "clearance mm", "w_b N/m"):
        table.add_column(col, justify="right")
    for i, row in enumerate(derived["sections"]):
        table.add_row(
            str(i),
            row["kind"],
            f"{row['length_m']:.4g}",
            f"{row['mass_kg']:.4g}",
            f"{row['EI_Nm2']:.4g}",
            f"{row['radial_clearance_m'] * 1e3:.4g}",
            f"{row['buoyed_weight_N_m']:.4g}",
        )
    console.print(table)
    console.print(
        f"total length {derived['length_m']:.4g} m, mass {derived['mass_kg']:.4g} kg, "
        f"buoyed weight {derived['buoyed_weight_N']:.4g} N "
        f"(lateral {derived['lateral_weight_N']:.4g} N, axial {derived['axial_weight_N']:.4g} N)"
    )
    imp = derived["imperfections"]
    console.print(
        f"bows: {len(m.bows)}, largest offset {1e3 * imp['bow_max_offset_m']:.3g} mm from the "
        f"line through the ends; mass eccentricity up to {1e3 * imp['eccentricity_max_m']:.3g} "
        f"mm, centrifugal/gravity {imp['centrifugal_to_gravity']:.3g} at the set speed",
        highlight=False,
    )


@app.command()
def static(
    model: ModelArg = None,
    set_: SetOpt = None,
    as_json: JsonOpt = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the figure here.")] = None,
) -> None:
    """Static equilibrium against the wall: shape, contact intervals, side forces, reactions."""
    from bhadyn.solve import SolverError, solve_static

    m = _load(model, set_)
    try:
        res = solve_static(m)
    except SolverError as exc:
        raise _fail(str(exc)) from None
    if plot is not None:
        from bhadyn.plot import plot_static

        _save(plot_static(res), plot)
    if as_json:
        _json(res.to_dict())
        return
    console.print(f"[bold]{m.name}[/]: static equilibrium in {res.iterations} Newton iterations")
    if res.contact_intervals:
        ivs = ", ".join(f"{a:.3f}–{b:.3f} m" for a, b in res.contact_intervals)
        console.print(f"in contact with the wall: {ivs} (from the bit)")
        console.print(
            f"first contact {res.touchdown_from_bit:.3f} m from the bit, last "
            f"{res.touchdown_from_top:.3f} m from the top"
        )
    else:
        console.print("no wall contact")
    console.print(
        f"max side force {res.side_force.max():.4g} N at a node, "
        f"{res.side_force_per_length.max():.4g} N/m"
    )
    table = Table(title="support reactions")
    for col in ("support", "Fx N", "Fy N", "Fz N", "Mx N·m", "My N·m", "Mz N·m"):
        table.add_column(col, justify="right")
    for name, r in res.reactions.items():
        table.add_row(name, *(f"{v:.4g}" for v in r["force_N"] + r["moment_Nm"]))
    console.print(table)
    if plot is not None:
        console.print(f"figure written to {plot}")


@app.command()
def modes(
    model: ModelArg = None,
    set_: SetOpt = None,
    no_wall: Annotated[bool, typer.Option("--no-wall", help="Free-standing string.")] = False,
    rpm: Annotated[
        list[float] | None, typer.Option("--rpm", help="Rotary speed(s), r/min (repeatable).")
    ] = None,
    count: Annotated[int, typer.Option("--count", min=1, help="Modes per speed.")] = 10,
    as_json: JsonOpt = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the figure here.")] = None,
) -> None:
    """Natural frequencies, mode types, whirl directions and critical speeds."""
    from bhadyn.solve import SolverError, solve_modes

    m = _load(model, set_)
    try:
        res = solve_modes(m, wall=not no_wall, rpms=rpm, count=count)
    except SolverError as exc:
        raise _fail(str(exc)) from None
    if plot is not None:
        from bhadyn.plot import plot_campbell, plot_modes

        _save(plot_modes(res), plot)
        if len(res.rpms) > 1:
            _save(plot_campbell(res), plot.with_name(plot.stem + "_campbell" + plot.suffix))
    if as_json:
        _json(res.to_dict())
        return
    table = Table(title=f"{m.name}: modes ({'without' if no_wall else 'with'} the wall)")
    for col in ("r/min", "#", "frequency Hz", "type", "whirl", "stable"):
        table.add_column(col, justify="right")
    for r in res.rpms:
        for i, md in enumerate(res.at(r)):
            table.add_row(
                f"{r:g}",
                str(i + 1),
                f"{md.frequency_hz:.5g}",
                md.type,
                md.whirl or "—",
                "yes" if md.stable else "[red]NO[/]",
            )
    console.print(table)
    crit = ", ".join(f"{c:.4g}" for c in res.critical_speeds_rpm[:12]) or "none in range"
    console.print(f"critical speeds (1× rotation), r/min: {crit}")


def _progress_bar(quiet: bool) -> Any:
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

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


@app.command()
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
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Simulate the model in time (default: the laboratory rig's base case) and write
    result.nc, summary.json, trajectories.png and timeseries.png into --out."""
    from bhadyn.solve import duration_of
    from bhadyn.studies.job import run_job

    sets = list(set_ or [])
    if revolutions is not None:
        sets.append(f"solver.revolutions={revolutions}")
    m = _load(model, sets)
    t_end = duration if duration is not None else duration_of(m)
    # An error before the run rather than a steady window without metrics after it.
    from bhadyn.analysis import minimum_duration, steady_window_problem

    problem = steady_window_problem(m, t_end)
    if problem is not None:
        more = (
            f" (or --revolutions ≥ {m.solver.transient_revolutions + 1:g})"
            if m.operation.rpm > 0
            else ""
        )
        raise _fail(
            f"a run of {t_end:.4g} s is too short: {problem}. Ask for --duration ≥ "
            f"{minimum_duration(m):.4g} s{more}, or discard less with --set "
            "solver.transient_revolutions=N (or a shorter operation.ramp_time).",
            2,
        )
    with _progress_bar(quiet or as_json) as bar:
        task = bar.add_task("simulating", total=t_end, sim=f"0/{t_end:.3g} s")

        def progress(t: float, total: float, steps: int) -> None:
            bar.update(task, completed=t, sim=f"{t:.3g}/{total:.3g} s simulated")

        summary = run_job(m, out, duration=t_end, callback=progress)
    if as_json:
        _json(summary)
    else:
        table = Table(
            title=f"{m.name}: {m.operation.rpm:g} r/min, WOB {m.operation.wob:g} N, "
            f"μ {m.wellbore.friction:g}"
        )
        cols = ("s m", "X mm", "Y mm", "x̄ mm", "ȳ mm", "contact", "whirl", "state")
        for col in (*cols, "X whole", "Y whole"):
            table.add_column(col, justify="right")

        def num(value: Any, fmt: str = ".3f") -> str:
            return "—" if value is None else format(value, fmt)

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
                num(p.get("x_range_mm")),
                num(p.get("y_range_mm")),
                num(p.get("x_mean_mm")),
                num(p.get("y_mean_mm")),
                num(p.get("contact_fraction"), ".2f"),
                whirl,
                p.get("state") or "—",
                num(whole.get("x_range_mm")),
                num(whole.get("y_range_mm")),
            )
        console.print(table)
        st = summary["window"]["steady"]
        console.print(
            f"steady window t = {st['start_s']:.4g} to {st['end_s']:.4g} s (ramp "
            f"{st['ramp_time_s']:g} s + {st['transient_revolutions']:g} revolutions discarded); "
            f"'whole': from rest, t = 0 to {summary['window']['whole_run']['end_s']:.4g} s",
            highlight=False,
        )
        if st.get("note"):
            err_console.print(f"[bold yellow]warning:[/] {st['note']}", highlight=False)
        console.print(
            f"{summary['steps']} steps, {summary['newton_iterations']} Newton iterations, "
            f"{summary['simulated_time_s']:.3g} s simulated in {summary['wall_time_s']:.3g} s; "
            f"files in {out}/"
        )
    if summary["status"] != "SUCCESS":
        err_console.print(f"[bold red]run failed:[/] {summary['message']}")
        raise typer.Exit(1)


@app.command("classify")
def classify_cmd(
    file: Annotated[Path, typer.Argument(help="result.nc of a run, or a CSV of t, x, y.")],
    position: Annotated[
        float | None, typer.Option("--position", help="Measuring position, m from the bit.")
    ] = None,
    clearance: Annotated[
        float | None, typer.Option("--clearance", help="Clearance radius for a CSV, m.")
    ] = None,
    rpm: Annotated[float | None, typer.Option("--rpm", help="Rotary speed for a CSV.")] = None,
    transient: Annotated[
        float | None, typer.Option("--transient", help="Seconds to discard (CSV).")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Motion state of a trajectory, with the measures behind the verdict."""
    from bhadyn.analysis import classify
    from bhadyn.analysis.metrics import read_trajectory_csv, trajectory_metrics

    if not file.exists():
        raise _fail(f"{file}: file not found", 2)
    verdicts = []
    if file.suffix.lower() in (".csv", ".txt"):
        if clearance is None or rpm is None:
            raise _fail("a CSV needs --clearance (m) and --rpm (r/min)", 2)
        try:
            t, x, y = read_trajectory_csv(file)
            met = trajectory_metrics(
                t, x, y, clearance=clearance, rpm=rpm, transient=transient or 0.0
            )
        except ValueError as exc:
            raise _fail(str(exc), 2) from None
        verdicts.append((None, met, classify(met)))
    else:
        from bhadyn.analysis import transient_time
        from bhadyn.io import load_result

        sol = load_result(file)
        positions = (
            [position] if position is not None else list(sol.model.numerics.measuring_positions)
        )
        for p in positions:
            if not 0 <= p <= sol.s[-1]:
                raise _fail(f"--position {p} m is outside the string (0 to {sol.s[-1]:g} m)", 2)
            t, x, y = sol.trajectory(p)
            node = int(abs(sol.s - p).argmin())
            discard = transient if transient is not None else transient_time(sol)
            try:
                met = trajectory_metrics(
                    t,
                    x,
                    y,
                    clearance=float(sol.clearance[node]),
                    rpm=sol.model.operation.rpm,
                    transient=discard,
                    contact=sol.contact_force[:, node] > 0,
                )
            except ValueError as exc:
                raise _fail(
                    f"{file}: {exc} (the steady window starts at {discard:g} s; the run ends at "
                    f"{float(t[-1]):g} s; give --transient S to measure from another time)",
                    2,
                ) from None
            verdicts.append((p, met, classify(met)))
    if as_json:
        _json(
            {
                "results": [
                    {
                        "s_m": p,
                        "state": str(c.state),
                        "reasons": list(c.reasons),
                        "measures": met.to_dict(),
                    }
                    for p, met, c in verdicts
                ]
            }
        )
        return
    for p, met, c in verdicts:
        where = f"{p:g} m from the bit" if p is not None else str(file)
        console.print(f"[bold]{where}: {c.state}[/]")
        for r in c.reasons:
            console.print(f"  • {r}", highlight=False)
        console.print(
            f"  X {met.x_range_mm:.3f} mm, Y {met.y_range_mm:.3f} mm, contact "
            f"{met.contact_fraction:.2f}, whirl {met.whirl_frequency_hz:.3g} Hz "
            f"{met.whirl_direction}",
            highlight=False,
        )


@app.command()
def scale(
    lab: Annotated[
        Path | None, typer.Option("--lab", help="Laboratory model (default: rig).")
    ] = None,
    field: Annotated[
        Path | None, typer.Option("--field", help="Field prototype model TOML.")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Similarity between a laboratory model and a field prototype: ratios, the field column
    of the published study table (Li et al. 2020), and the dimensionless groups kept or
    distorted."""
    from bhadyn.studies.similarity import render_text, similarity_report

    lab_model = _load(lab, [])
    if field is None:
        default = Path(__file__).parents[1] / "data" / "models" / "field-prototype.toml"
        field = default
    field_model = _load(field, [])
    report = similarity_report(lab_model, field_model)
    if as_json:
        _json(report.to_dict())
    else:
        sys.stdout.write(render_text(report) + "\n")


@app.command()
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
    shared_dir: Annotated[
        bool,
        typer.Option("--shared-dir", help="Dask workers write straight into --out (shared FS)."),
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Output folder (default bhadyn-study/NAME; 'all': DIR/NAME)."),
    ] = None,
    short: Annotated[
        bool, typer.Option("--short", help="Coarse mesh, few revolutions (the CI form).")
    ] = False,
    as_json: JsonOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Parameter study: the cases of a grid in parallel (or on a Dask cluster), resumable,
    with summary.csv and figures per study; `positions` is set beside the published reference
    table (Li et al., Energies 2020)."""
    from bhadyn.studies.sweep import (
        StudyError,
        StudyEvent,
        load_study,
        position_reference_rows,
        reference_for,
        run_studies,
    )

    try:
        studies = load_study(name)
    except StudyError as exc:
        raise _fail(str(exc), 2) from None
    if out is None:
        out = Path("bhadyn-study") if name == "all" else Path("bhadyn-study") / studies[0].name
    with _progress_bar(quiet or as_json) as bar:
        task: list[Any] = []

        def progress(ev: StudyEvent) -> None:
            if ev.kind == "planned":
                note = f"{ev.skipped} already done" if ev.skipped else ""
                task.append(bar.add_task("cases", total=max(ev.total, 1), sim=note))
                if ev.total == 0:
                    bar.update(task[0], completed=1)
                return
            mark = "[red]failed[/]" if ev.kind == "failed" else "done"
            bar.update(task[0], completed=ev.done, sim=f"{ev.done}/{ev.total} ({ev.case} {mark})")

        try:
            results = run_studies(
                studies,
                out,
                model=model,
                overrides=set_ or [],
                short=True if short else None,
                workers=workers,
                scheduler=scheduler,
                shared_filesystem=shared_dir,
                callback=progress,
                nest=name == "all",
            )
        except ModelError as exc:
            raise _fail(str(exc), 2) from None
        except StudyError as exc:
            raise _fail(str(exc), 2) from None
    if as_json:
        _json({"studies": [r.to_dict() for r in results]})
    else:
        for res in results:
            st = res.study
            table = Table(title=f"{st.name}: {st.title}")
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
            console.print(table)
            if not st.axes:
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
                console.print(ref)
            counts = {h: sum(c.how == h for c in res.cases) for h in ("run", "skipped", "copied")}
            console.print(
                f"{len(res.cases)} cases ({counts['run']} run, {counts['skipped']} already "
                f"done, {counts['copied']} copied); files in {res.directory}/",
                highlight=False,
            )
    failed = [(r.study.name, c) for r in results for c in r.failed]
    for sname, c in failed:
        why = c.error.splitlines()[0] if c.error else (c.summary or {}).get("message", "")
        err_console.print(f"[bold red]case {sname}/{c.case.id} failed:[/] {why}", highlight=False)
    if failed:
        raise typer.Exit(1)


@app.command()
def calibrate(
    target: Annotated[
        str,
        typer.Argument(
            help="Target table: a TOML or CSV file, or a built-in table (li2020-model: the "
            "study's numerical position table; li2020-rig: the rig's measured one)."
        ),
    ],
    fit: Annotated[
        list[str],
        typer.Option(
            "--fit",
            help="A fitted parameter and its bounds, PATH=LO:HI (units allowed: "
            "'bows.0.amplitude=0:1.5 mm'). Repeatable.",
        ),
    ],
    model: Annotated[
        Path | None,
        typer.Option("--model", help="Base model (default: the target's base, else lab-rig)."),
    ] = None,
    set_: SetOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    max_iterations: Annotated[
        int, typer.Option("--max-iterations", min=1, help="Bound on the least-squares steps.")
    ] = 12,
    loss: Annotated[
        str,
        typer.Option(
            "--loss",
            help="linear (least squares; default) or soft_l1 (about the mean |relative error|).",
        ),
    ] = "linear",
    starts: Annotated[
        int,
        typer.Option(
            "--starts",
            min=0,
            help="Latin-hypercube start points tried first (one parallel batch); the best "
            "seeds the least-squares fit.",
        ),
    ] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("bhadyn-calibration"),
    as_json: JsonOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress output.")] = False,
) -> None:
    """Fit model parameters to a table of measured lateral displacements (bounded least
    squares over relative errors); write the calibrated model.toml, residuals.csv,
    calibration.json (values, standard errors) and calibration.png into --out. Resumable:
    the cases are cached in --out/cases."""
    from bhadyn.studies.calibrate import CalibrationError
    from bhadyn.studies.calibrate import calibrate as run_calibration
    from bhadyn.studies.sweep import StudyError, StudyEvent

    def progress(ev: StudyEvent) -> None:
        if quiet or as_json:
            return
        if ev.kind == "planned" and ev.total:
            err_console.print(f"batch of {ev.total} case(s)", highlight=False)

    try:
        res = run_calibration(
            target,
            fit,
            out,
            model=model,
            overrides=set_ or [],
            workers=workers,
            scheduler=scheduler,
            max_iterations=max_iterations,
            loss=loss,
            starts=starts,
            callback=progress,
        )
    except (CalibrationError, StudyError, ModelError) as exc:
        raise _fail(str(exc), 2) from None
    if as_json:
        _json(res.to_dict())
        return
    table = Table(title=f"calibrated on {res.target.name}")
    for col in ("parameter", "value (SI)", "std error", "bounds"):
        table.add_column(col, justify="right")
    for p in res.parameters:
        sd = res.std_errors.get(p.path)
        table.add_row(
            p.path,
            f"{res.values[p.path]:.5g}",
            "—" if sd is None else f"{sd:.2g}",
            f"{p.low:g} … {p.high:g}",
        )
    console.print(table)
    rt = Table(title="residuals (fitted window)")
    for col in ("s m", "X mm", "X target", "Y mm", "Y target", "state", "state target"):
        rt.add_column(col, justify="right")
    for r in res.rows:
        w = r["window_fitted"]
        rt.add_row(
            f"{r['position_m']:g}",
            f"{r[f'x_{w}_mm']:.3f}",
            f"{r['x_target_mm']:.2f}",
            f"{r[f'y_{w}_mm']:.3f}",
            f"{r['y_target_mm']:.2f}",
            str(r[f"state_{w}"]),
            str(r["state_target"] or "—"),
        )
    console.print(rt)
    console.print(
        "mean |relative error|: "
        + ", ".join(f"{w} window {100 * v:.1f} %" for w, v in res.mean_abs_relative_error.items())
        + f"; {res.evaluations} case runs; files in {out}/",
        highlight=False,
    )


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
