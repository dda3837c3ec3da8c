"""``bhadyn classify``: the motion state of a trajectory, a run's ``result.nc`` at its measuring
positions or a measured CSV of t, x, y, with the reasons and the measures behind the verdict
(ranges in mm, contact fraction, whirl frequency in Hz)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from bhadyn.cli.common import INPUT_ERROR, JsonOpt, console, fail, print_json

if TYPE_CHECKING:
    from bhadyn.analysis import Verdict

__all__ = ["classify"]

CSV_SUFFIXES = (".csv", ".txt")
"""File suffixes read as a CSV of t, x, y (any other file is read as a run's ``result.nc``)."""


def classify(
    file: Annotated[Path, typer.Argument(help="result.nc of a run, or a CSV of t, x, y.")],
    position: Annotated[
        float | None, typer.Option("--position", help="Measuring position, m from the bit.")
    ] = None,
    clearance: Annotated[
        float | None, typer.Option("--clearance", help="Clearance radius for a CSV, m.")
    ] = None,
    rpm: Annotated[
        float | None, typer.Option("--rpm", help="Rotary speed for a CSV, r/min.")
    ] = None,
    transient: Annotated[
        float | None,
        typer.Option(
            "--transient",
            help="Seconds to discard from the start (default: none for a CSV, the ramp and "
            "transient revolutions of the run for a result.nc).",
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Motion state of a trajectory, with the measures behind the verdict."""
    if not file.exists():
        raise fail(f"{file}: file not found", INPUT_ERROR)
    if file.suffix.lower() in CSV_SUFFIXES:
        verdicts = [_csv_verdict(file, clearance, rpm, transient)]
    else:
        verdicts = _result_verdicts(file, position, transient)
    if as_json:
        print_json({"results": [v.to_dict() for v in verdicts]})
        return
    for v in verdicts:
        met, c = v.metrics, v.classification
        where = f"{v.s_m:g} m from the bit" if v.s_m is not None else str(file)
        console.print(f"[bold]{where}: {c.state}[/]")
        for r in c.reasons:
            console.print(f"  • {r}", highlight=False)
        console.print(
            f"  X {met.x_range_mm:.3f} mm, Y {met.y_range_mm:.3f} mm, contact "
            f"{met.contact_fraction:.2f}, whirl {met.whirl_frequency_hz:.3g} Hz "
            f"{met.whirl_direction}",
            highlight=False,
        )


def _csv_verdict(
    file: Path, clearance: float | None, rpm: float | None, transient: float | None
) -> Verdict:
    """The verdict on a CSV of t, x, y (clearance in m, rotary speed in r/min, s discarded)."""
    from bhadyn.analysis import trajectory_verdict
    from bhadyn.io import read_trajectory_csv

    if clearance is None or rpm is None:
        raise fail("a CSV needs --clearance (m) and --rpm (r/min)", INPUT_ERROR)
    try:
        t, x, y = read_trajectory_csv(file)
        return trajectory_verdict(t, x, y, clearance=clearance, rpm=rpm, transient=transient or 0.0)
    except ValueError as exc:
        raise fail(str(exc), INPUT_ERROR) from None


def _result_verdicts(file: Path, position: float | None, transient: float | None) -> list[Verdict]:
    """The verdicts at ``position`` (m from the bit) or at the model's measuring positions of a
    run's ``result.nc``, from ``transient`` s (default: the start of the steady window)."""
    from bhadyn.analysis import position_verdict, transient_time
    from bhadyn.io import load_result

    sol = load_result(file)
    positions = [position] if position is not None else list(sol.model.numerics.measuring_positions)
    verdicts = []
    for p in positions:
        if not 0 <= p <= sol.s[-1]:
            raise fail(
                f"--position {p} m is outside the string (0 to {sol.s[-1]:g} m)", INPUT_ERROR
            )
        discard = transient if transient is not None else transient_time(sol)
        try:
            verdicts.append(position_verdict(sol, p, transient=discard))
        except ValueError as exc:
            raise fail(
                f"{file}: {exc} (the steady window starts at {discard:g} s; the run ends at "
                f"{float(sol.t[-1]):g} s; give --transient S to measure from another time)",
                INPUT_ERROR,
            ) from None
    return verdicts
