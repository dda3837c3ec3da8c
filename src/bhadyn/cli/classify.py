"""``bhadyn classify``: the motion state of a trajectory, a run's ``result.nc`` at its measuring
positions or a measured CSV of t, x, y, with the reasons and the measures behind the verdict
(ranges in mm, contact fraction, whirl frequency in Hz).

Each input takes its own options and refuses the others rather than ignoring them: a CSV
needs ``--clearance`` (m) and ``--rpm`` (r/min) and has no ``--position``; a ``result.nc``
carries its clearance and speed (its model's) and takes ``--position``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from bhadyn.cli.common import INPUT_ERROR, JsonOpt, console, escape, fail, print_json

if TYPE_CHECKING:
    from bhadyn.analysis import Verdict

__all__ = ["CSV_SUFFIXES", "classify"]

CSV_SUFFIXES = (".csv", ".txt")
"""File suffixes read as a CSV of t, x, y (any other file is read as a run's ``result.nc``)."""


def classify(
    file: Annotated[Path, typer.Argument(help="result.nc of a run, or a CSV of t, x, y.")],
    position: Annotated[
        float | None,
        typer.Option("--position", help="Measuring position of a result.nc, m from the bit."),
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
    if file.is_dir():
        raise fail(f"{file}: a folder; allowed: a run's result.nc or a CSV of t, x, y", 2)
    if transient is not None and not (math.isfinite(transient) and transient >= 0):
        raise fail(f"--transient {transient}: allowed: a finite time ≥ 0 s", INPUT_ERROR)
    if file.suffix.lower() in CSV_SUFFIXES:
        if position is not None:
            raise fail(
                f"--position {position}: a CSV holds one trajectory, measured at one place; "
                "--position applies to a run's result.nc only",
                INPUT_ERROR,
            )
        verdicts = [_csv_verdict(file, clearance, rpm, transient)]
    else:
        given = [f"--{n} {v}" for n, v in (("clearance", clearance), ("rpm", rpm)) if v is not None]
        if given:
            raise fail(
                f"{', '.join(given)}: a result.nc carries its own clearance and rotary speed "
                "(its model's); these options apply to a CSV only",
                INPUT_ERROR,
            )
        verdicts = _result_verdicts(file, position, transient)
    if as_json:
        print_json({"results": [v.to_dict() for v in verdicts]})
        return
    for v in verdicts:
        met, c = v.metrics, v.classification
        where = f"{v.s_m:g} m from the bit" if v.s_m is not None else str(file)
        console.print(f"[bold]{escape(where)}: {escape(str(c.state))}[/]")
        for r in c.reasons:
            console.print(f"  • {escape(r)}", highlight=False)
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
    from bhadyn.io import orbit_problem, read_trajectory_csv

    if clearance is None or rpm is None:
        raise fail("a CSV needs --clearance (m) and --rpm (r/min)", INPUT_ERROR)
    if not (math.isfinite(clearance) and clearance > 0):
        raise fail(f"--clearance {clearance}: allowed: a finite radius > 0 m", INPUT_ERROR)
    if not (math.isfinite(rpm) and rpm > 0):
        raise fail(f"--rpm {rpm}: allowed: a finite rotary speed > 0 r/min", INPUT_ERROR)
    try:
        t, x, y = read_trajectory_csv(file)
    except UnicodeDecodeError:
        raise fail(f"{file}: not a text file; allowed: a CSV of t, x, y", INPUT_ERROR) from None
    except ValueError as exc:
        raise fail(str(exc), INPUT_ERROR) from None
    if (problem := orbit_problem(x, y, clearance)) is not None:
        raise fail(f"{file}: {problem}", INPUT_ERROR)
    try:
        return trajectory_verdict(t, x, y, clearance=clearance, rpm=rpm, transient=transient or 0.0)
    except ValueError as exc:
        raise fail(str(exc), INPUT_ERROR) from None


def _result_verdicts(file: Path, position: float | None, transient: float | None) -> list[Verdict]:
    """The verdicts at ``position`` (m from the bit) or at the model's measuring positions of a
    run's ``result.nc``, from ``transient`` s (default: the start of the steady window)."""
    from bhadyn.analysis import position_verdict, transient_time
    from bhadyn.io import ResultFileError, load_result, position_is_stored

    try:
        sol = load_result(file)
    except ResultFileError as exc:
        raise fail(str(exc), INPUT_ERROR) from None
    measuring = list(sol.model.numerics.measuring_positions)
    positions = [position] if position is not None else measuring
    length = sol.model.length
    if not positions:
        raise fail(f"{file}: the run has no measuring position; give --position M", INPUT_ERROR)
    verdicts = []
    for p in positions:
        if not (math.isfinite(p) and 0 <= p <= length):
            raise fail(
                f"--position {p} m is outside the string (0 to {length:g} m)", INPUT_ERROR
            )
        if not position_is_stored(sol, p):
            raise fail(
                f"--position {p:g} m: {file} stores only the nodes of its measuring positions "
                f"(output.nodes = {sol.model.output.nodes or 'positions'}); allowed: "
                f"{', '.join(f'{q:g}' for q in measuring)} m, or a run with --set "
                "output.nodes=all",
                INPUT_ERROR,
            )
        discard = transient if transient is not None else transient_time(sol)
        try:
            verdicts.append(position_verdict(sol, p, transient=discard))
        except ValueError as exc:
            end = float(sol.t[-1]) if sol.t.size else 0.0
            raise fail(
                f"{file}: {exc} (the steady window starts at {discard:g} s; the run ends at "
                f"{end:g} s; give --transient S to measure from another time)",
                INPUT_ERROR,
            ) from None
    return verdicts
