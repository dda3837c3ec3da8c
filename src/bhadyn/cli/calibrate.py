"""``bhadyn calibrate``: fit model parameters to a table of measured lateral displacements,
and the tables of the fitted values (SI) and residuals (mm) with the mean relative error."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from bhadyn.cli.common import (
    INPUT_ERROR,
    JsonOpt,
    SchedulerOpt,
    SetOpt,
    WorkersOpt,
    capped_workers,
    check_executor,
    check_out,
    console,
    err_console,
    escape,
    fail,
    plural,
    print_json,
    print_table,
)
from bhadyn.model import DEFAULT_MODEL, ModelError

if TYPE_CHECKING:
    from bhadyn.studies import CalibrationResult

__all__ = ["calibrate"]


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
        typer.Option(
            "--model",
            help="Base model TOML file or built-in name (default: the target's base, else "
            f"{DEFAULT_MODEL}, the default of every command).",
        ),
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
    state_weight: Annotated[
        float,
        typer.Option(
            "--state-weight",
            min=0.0,
            help="Weight of the motion states the target names: how far each row is from "
            "its named state joins the residuals (0: fit the ranges alone).",
        ),
    ] = 1.0,
    state_margin: Annotated[
        float,
        typer.Option(
            "--state-margin",
            min=0.0,
            max=1.0,
            help="How far inside its named state a row must be (units of 0.1 clearance, 10°, "
            "half a crossing per cycle): room so that the fit does not sit on a threshold.",
        ),
    ] = 0.1,
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("bhadyn-calibration"),
    as_json: JsonOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress output.")] = False,
) -> None:
    """Fit model parameters to a table of measured lateral displacements (bounded least
    squares over relative errors); write the calibrated model.toml, residuals.csv,
    calibration.json (values, standard errors) and calibration.png into --out. Resumable:
    the cases are cached in --out/cases."""
    from bhadyn.studies import CalibrationError, StudyError, StudyEvent
    from bhadyn.studies import calibrate as run_calibration

    check_out(out)
    check_executor(workers, scheduler)
    workers = capped_workers(workers)

    def progress(ev: StudyEvent) -> None:
        if quiet or as_json:
            return
        if ev.kind == "planned" and ev.total:
            err_console.print(f"batch of {plural(ev.total, 'case')}", highlight=False)

    from bhadyn.io import folder_lock

    try:
        with folder_lock(out):  # a second calibration into --out refuses (exit 2)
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
                state_weight=state_weight,
                state_margin=state_margin,
                callback=progress,
            )
    except (CalibrationError, StudyError, ModelError) as exc:
        raise fail(str(exc), INPUT_ERROR) from None
    if as_json:
        print_json(res.to_dict())
        return
    _print_calibration(res, out)


def _print_calibration(res: CalibrationResult, out: Path) -> None:
    """The fitted values (SI) with standard errors and bounds, the residuals (mm) in the fitted
    window and the mean relative error per window."""
    table = Table(title=escape(f"calibrated on {res.target.name}"))
    for col in ("parameter", "value (SI)", "std error", "bounds"):
        table.add_column(col, justify="right")
    for p in res.parameters:
        sd = res.std_errors.get(p.path)
        table.add_row(
            p.path,
            f"{res.values[p.path]:.5g}",
            "—" if sd is None else f"{sd:.2g}",
            f"{p.low:g} to {p.high:g}",
        )
    print_table(table)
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
    print_table(rt)
    console.print(
        "mean |relative error|: "
        + ", ".join(f"{w} window {100 * v:.1f} %" for w, v in res.mean_abs_relative_error.items())
        + f"; {plural(res.evaluations, 'case run')}; files in {out}/",
        highlight=False,
    )
