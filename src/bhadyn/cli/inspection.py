"""``bhadyn check``, ``bhadyn static`` and ``bhadyn modes``: a model, its static equilibrium
against the wall and its natural modes, printed as tables (SI units) or as JSON."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from bhadyn.cli.common import (
    INPUT_ERROR,
    JsonOpt,
    ModelArg,
    SetOpt,
    check_figure,
    console,
    err_console,
    escape,
    fail,
    load_or_exit,
    print_json,
    print_table,
    save_figure,
)
from bhadyn.model import component_table, derived_numbers, dump_toml

if TYPE_CHECKING:
    from bhadyn.model import BHAModel
    from bhadyn.solve.touchdown import TouchdownRefinement

__all__ = ["MAX_RPM", "campbell_path", "check", "modes", "static"]

#: Fastest rotary speed ``modes --rpm`` takes, r/min (as ``operation.rpm``).
MAX_RPM = 1e5


def check(model: ModelArg = None, set_: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Validate a model and print it resolved in SI, with its derived numbers."""
    m = load_or_exit(model, set_)
    derived = derived_numbers(m)
    if as_json:
        parts = component_table(m.bha)
        print_json({"model": m.model_dump(mode="json"), "derived": derived, "components": parts})
        return
    console.print(f"[bold]model {escape(m.name)}[/] — valid; resolved in SI:\n")
    sys.stdout.write(dump_toml(m) + "\n")
    print_table(_components(m))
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
    print_table(table)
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


def static(
    model: ModelArg = None,
    set_: SetOpt = None,
    as_json: JsonOpt = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the figure here.")] = None,
) -> None:
    """Static equilibrium against the wall: shape, contact intervals, side forces, reactions."""
    from bhadyn.analysis import static_problem
    from bhadyn.solve import SolverError, solve_static

    check_figure(plot)
    m = load_or_exit(model, set_)
    try:
        res = solve_static(m)
    except SolverError as exc:
        raise fail(str(exc)) from None
    if (problem := static_problem(res)) is not None:
        raise fail(f"static solve: {problem}")
    if plot is not None:
        from bhadyn.plot import plot_static

        save_figure(plot_static(res), plot)
    if as_json:
        print_json(res.to_dict())
        if plot is not None:
            err_console.print(f"figure written to {escape(str(plot))}", highlight=False)
        return
    console.print(
        f"[bold]{escape(m.name)}[/]: static equilibrium on the {res.wall_model} wall in "
        f"{res.iterations} Newton iterations"
    )
    if res.contact_intervals:
        ivs = ", ".join(f"{a:.3f}–{b:.3f} m" for a, b in res.contact_intervals)
        console.print(f"in contact with the wall: {ivs} (from the bit)")
        console.print(
            f"first contact {res.touchdown_from_bit:.3f} m from the bit, last "
            f"{res.touchdown_from_top:.3f} m from the top"
        )
    else:
        console.print("no wall contact")
    if res.refinement is not None:
        console.print(_refinement_line(res.refinement), highlight=False)
    on = res.in_contact
    inner = on[1:-1] & on[:-2] & on[2:]  # not an end of a contact interval
    per_length = res.side_force_per_length[1:-1][inner]
    if per_length.size:
        # an interval's end node carries a span's point reaction: per length it only grows
        # as the elements there shrink, so it is left out of the per-length maximum
        console.print(
            f"max side force {res.side_force.max():.4g} N at a node; inside the contact "
            f"intervals up to {per_length.max():.4g} N/m (their end nodes carry the free "
            "spans' point reactions)",
            highlight=False,
        )
    else:
        console.print(
            f"max side force {res.side_force.max():.4g} N at a node, "
            f"{res.side_force_per_length.max():.4g} N/m"
        )
    table = Table(title="support reactions")
    for col in ("support", "Fx N", "Fy N", "Fz N", "Mx N·m", "My N·m", "Mz N·m"):
        table.add_column(col, justify="right")
    for name, r in res.reactions.items():
        table.add_row(name, *(f"{v:.4g}" for v in r["force_N"] + r["moment_Nm"]))
    print_table(table)
    if plot is not None:
        console.print(f"figure written to {escape(str(plot))}", highlight=False)


def _refinement_line(ref: TouchdownRefinement) -> str:
    """What the touchdown refinement did and the error it leaves on the static state."""
    return (
        f"mesh refined round the touchdown points: {ref.levels} passes of halving, "
        f"{ref.nodes_added} nodes added, elements there {1e3 * ref.element_length:.3g} mm "
        f"(from {1e3 * ref.base_element_length:.3g} mm); each touchdown point and contact "
        f"interval end is exact to ±{1e3 * ref.element_length:.3g} mm"
    )


def modes(
    model: ModelArg = None,
    set_: SetOpt = None,
    no_wall: Annotated[bool, typer.Option("--no-wall", help="Free-standing string.")] = False,
    rpm: Annotated[
        list[float] | None, typer.Option("--rpm", help="Rotary speed(s), r/min (repeatable).")
    ] = None,
    count: Annotated[int, typer.Option("--count", min=1, help="Modes per speed.")] = 10,
    as_json: JsonOpt = False,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            help="Write the mode shapes to this file and, with two or more --rpm, the "
            "Campbell diagram beside it as STEM_campbell.SUFFIX (--plot modes.png also writes "
            "modes_campbell.png); the paths are printed (on stderr with --json).",
        ),
    ] = None,
) -> None:
    """Natural frequencies, mode types, whirl directions and critical speeds.

    Critical speeds are where a whirl branch of the Campbell diagram crosses the 1× rotation
    line, interpolated between the given speeds; with a single speed the frequencies are
    taken as speed-independent. On the wall, the mesh is refined round the touchdown points
    of the static state and each frequency carries an estimate of its discretisation error.
    """
    from bhadyn.solve import SolverError, solve_modes

    for r in rpm or []:
        if not (math.isfinite(r) and 0 <= r <= MAX_RPM):
            raise fail(
                f"--rpm {r:g}: allowed: a finite rotary speed from 0 to {MAX_RPM:g} r/min "
                "(the direction of turning is fixed: clockwise seen from the surface)",
                INPUT_ERROR,
            )
    check_figure(plot)
    m = load_or_exit(model, set_)
    try:
        res = solve_modes(m, wall=not no_wall, rpms=rpm, count=count)
    except SolverError as exc:
        raise fail(str(exc)) from None
    written: list[tuple[str, Path]] = []
    if plot is not None:
        from bhadyn.plot import plot_campbell, plot_modes

        save_figure(plot_modes(res), plot)
        written.append(("mode shapes", plot))
        if len(res.rpms) > 1:
            campbell = campbell_path(plot)
            save_figure(plot_campbell(res), campbell)
            written.append(("Campbell diagram", campbell))
    if as_json:
        print_json(res.to_dict())
        for what, path in written:
            err_console.print(f"{what} written to {escape(str(path))}", highlight=False)
        return
    wall_used = "without the wall" if res.static is None else f"on the {res.static.wall_model} wall"
    table = Table(title=escape(f"{m.name}: modes ({wall_used})"))
    refined = res.refinement is not None
    columns = ["r/min", "#", "frequency Hz", "type", "whirl", "stable"]
    for col in columns + (["± est. %"] if refined else []):
        table.add_column(col, justify="right")
    for r in res.rpms:
        for i, md in enumerate(res.at(r)):
            error = [] if not refined else ["—" if md.error is None else f"{100 * md.error:.2g}"]
            table.add_row(
                f"{r:g}",
                str(i + 1),
                f"{md.frequency_hz:.5g}",
                md.type,
                md.whirl or "—",
                "yes" if md.stable else "[red]NO[/]",
                *error,
            )
    print_table(table, keys=(0, 1))  # the speed and the mode's number
    if res.refinement is not None:
        console.print(_refinement_line(res.refinement), highlight=False)
        console.print(
            "± est.: estimated discretisation error of each frequency, its change from the "
            "mesh one halving coarser round the touchdown points; largest "
            f"{100 * (res.discretisation_error or 0.0):.2g} %",
            highlight=False,
        )
    crit = ", ".join(f"{c:.4g}" for c in res.critical_speeds_rpm[:12])
    if not crit:
        crit = f"none between {min(res.rpms):g} and {max(res.rpms):g} r/min"
    how = (
        "frequencies taken as speed-independent"
        if len(res.rpms) < 2
        else "Campbell crossings, interpolated between the given speeds"
    )
    console.print(f"critical speeds (1× rotation, {how}), r/min: {crit}", highlight=False)
    for what, path in written:
        console.print(f"{what} written to {escape(str(path))}", highlight=False)


def campbell_path(plot: Path) -> Path:
    """Where ``bhadyn modes --plot PLOT`` writes the Campbell diagram: beside the mode
    shapes, ``STEM_campbell.SUFFIX``."""
    return plot.with_name(plot.stem + "_campbell" + plot.suffix)


def _components(m: BHAModel) -> Table:
    """The components from the bit up with their positions (m from the bit)."""
    table = Table(title="components from the bit up (positions m from the bit)")
    for col in ("#", "kind", "name / size", "from m", "to m", "contact mm", "blades m", "lumped"):
        table.add_column(col, justify="left" if col in ("kind", "name / size") else "right")
    for i, row in enumerate(component_table(m.bha)):
        label = " / ".join(str(v) for v in (row["name"], row["size"]) if v)
        blade = row["blade_centre_m"]
        lumped = row["lumped_mass_kg"]
        table.add_row(
            str(i),
            row["kind"],
            escape(label) or "—",
            f"{row['from_m']:.4g}",
            f"{row['to_m']:.4g}",
            f"{row['contact_diameter_m'] * 1e3:.4g}",
            "—" if blade is None else f"{blade:.4g} ({row['blade_length_m']:.3g} long)",
            "—" if lumped is None else f"{lumped:.4g} kg at {row['lumped_at_m']:.4g} m",
        )
    return table
