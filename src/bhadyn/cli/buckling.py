"""``bhadyn buckling``: the lateral buckling loads of the string about its static state on the
wall, per contact section, beside the Dawson–Paslay and helical closed forms, and the margin
of the current WOB; in kN and klbf, or as JSON (SI). docs/buckling.md explains the output."""

from __future__ import annotations

import math
from functools import partial
from typing import TYPE_CHECKING, Annotated

import typer
from rich import box
from rich.table import Table

from bhadyn.cli.common import (
    JsonOpt,
    ModelArg,
    SetOpt,
    console,
    escape,
    fail,
    load_or_exit,
    plural,
    print_json,
    print_table,
)
from bhadyn.model import to_si

if TYPE_CHECKING:
    from bhadyn.solve.buckling import BucklingResult

__all__ = ["buckling"]


def _force(value: float | None, scale: float) -> str:
    """``value`` (N) divided by ``scale`` (N per kN or klbf), to 3 digits or units; — for
    None."""
    if value is None or not math.isfinite(value):
        return "—"
    x = value / scale
    return f"{x:,.0f}" if abs(x) >= 100 else f"{x:.3g}"


def _unit(values: list[float | None], field: bool) -> tuple[str, float]:
    """The unit of a row of loads (N): kN, or N where all are below 1 kN (klbf; lbf)."""
    klbf = to_si("1 klbf", "N")
    big = max((abs(v) for v in values if v is not None and math.isfinite(v)), default=0.0)
    if field:
        return ("klbf", klbf) if big >= klbf else ("lbf", klbf / 1e3)
    return ("kN", 1e3) if big >= 1e3 else ("N", 1.0)


def _one(value: float, field: bool) -> str:
    unit, scale = _unit([value], field)
    return f"{_force(value, scale)} {unit}"


def _span(start: float, end: float) -> str:
    """An interval along the string, m ("59.9–90.9"; one value for a point)."""
    return f"{start:.3g}" if f"{start:.3g}" == f"{end:.3g}" else f"{start:.3g}–{end:.3g}"


def _both(value: float) -> str:
    """``value`` (N) in kN (N below 1 kN) and klbf (lbf below 1 klbf)."""
    return f"{_one(value, False)} / {_one(value, True)}"


def _ratio(value: float | None) -> str:
    return "—" if value is None else f"{value:.3g}"


def _no_section(res: BucklingResult) -> str:
    """Why no contact section exists: no wall asked, a vertical hole, or no contact."""
    from bhadyn.solve.buckling import VERTICAL_SIN

    if not res.wall:
        why = "the wall is left out (--no-wall)"
    elif abs(math.sin(res.inclination)) <= VERTICAL_SIN:
        why = "in a vertical hole gravity does not hold the string on the wall"
    else:
        why = "no node touches the wall in the static state"
    return (
        f"no contact section: {why}; the load is the free string's on its supports (Euler; "
        "with its weight, Lubinski's); the Dawson–Paslay forms do not apply"
    )


def buckling(
    model: ModelArg = None,
    set_: SetOpt = None,
    no_wall: Annotated[
        bool, typer.Option("--no-wall", help="The free string on its supports, no wall.")
    ] = False,
    iterate: Annotated[
        bool,
        typer.Option(
            "--iterate", help="Re-linearise at the trial WOB until WOB = first WOB (fixed point)."
        ),
    ] = False,
    as_json: JsonOpt = False,
) -> None:
    """Lateral buckling WOB of the string and of each contact section, the closed forms and
    the margin of the current WOB."""
    from bhadyn.solve import SolverError, buckling_analysis

    m = load_or_exit(model, set_)
    try:
        res = buckling_analysis(m, wall=not no_wall, iterate=iterate)
    except SolverError as exc:
        raise fail(str(exc)) from None
    if as_json:
        print_json(res.to_dict())
        return
    say = partial(console.print, highlight=False)
    say(
        f"[bold]{escape(m.name)}[/]: lateral buckling about the static state "
        f"({'without' if no_wall else 'with'} the wall); inclination "
        f"{math.degrees(res.inclination):.4g}°, current WOB {_both(res.wob)}"
    )
    if res.iterations or res.converged is not None:
        state = (
            f"self-consistent: linearised about WOB {_both(res.linearised_at or 0.0)} after "
            f"{plural(res.iterations, 'step')} WOB ← first WOB"
        )
        say(state + ("" if res.converged else f"; not converged: {escape(res.note or '')}"))
    where = (
        f"contact section {res.in_section + 1}"
        if res.in_section is not None
        else ("the free string" if res.free_string else "a free span off the wall")
    )
    say(
        f"string, first mode: WOB {_both(res.critical_wob)}, largest at "
        f"s = {res.location:.4g} m from the bit ({where}); margin critical − WOB "
        f"{_both(res.margin)}, critical / WOB {_ratio(res.ratio)}"
        + ("" if res.ratio is not None else " (WOB 0)")
    )
    ref = None if res.static is None else res.static.refinement
    if ref is not None and res.discretisation_error is not None:
        say(
            f"mesh refined round the touchdown points ({ref.levels} passes of halving, "
            f"elements there {1e3 * ref.element_length:.3g} mm): estimated discretisation "
            f"error of the first WOB {100 * res.discretisation_error:.2g} % (its change from "
            "the mesh one halving coarser there)"
        )
    if res.above_load:
        say(
            "[bold]warning[/]: the current WOB is above the string's first buckling load: "
            "the straight (current) state is unstable there"
        )
    if res.free_string:
        say(_no_section(res))
        return
    table = Table(
        title="contact sections", box=box.SIMPLE_HEAD, padding=(0, 0, 0, 1), collapse_padding=True
    )
    for col in ("#", "s, m", "unit", "first", "wall", "D–P", "helix", "W–JW", "margin", "ratio"):
        table.add_column(col, justify="right", no_wrap=True)
    for i, sec in enumerate(res.sections):
        star = sec.short and sec.half_wavelength is not None
        forms = (None, None, None) if star else (sec.sinusoidal, sec.helical, sec.helical_wu)
        loads = (sec.critical_wob, sec.on_wall_wob, *forms, sec.margin)
        for field in (False, True):
            unit, scale = _unit([sec.critical_wob, sec.on_wall_wob, *forms], field)
            table.add_row(
                "" if field else f"{i + 1}{'*' if star else ''}",
                "" if field else _span(sec.start, sec.end),
                unit,
                *(_force(v, scale) for v in loads),
                "" if field else _ratio(sec.ratio),
                end_section=field,
            )
    print_table(table, keys=(0, 1, 2))  # the section, where it is, the unit of its row
    notes = [
        "s: on the wall, m from the bit; first: the first WOB, the lowest mode of the "
        "section and its free spans, the neighbouring sections held; wall: the section "
        "alone, the rest held; D–P: 2√(EI w sin α / c) (Dawson & Paslay 1984) at the "
        "section's weakest point; helix: √2 × D–P (Chen, Lin & Cheatham 1990), W–JW: "
        "(2√2 − 1) × D–P (Wu & Juvkam-Wold 1993), closed forms; margin: first − current "
        "WOB; ratio: first / current WOB"
    ]
    if any(sec.short and sec.half_wavelength is not None for sec in res.sections):
        notes.append("* shorter than two sinusoidal half-waves: the closed forms do not apply")
    if any(sec.half_wavelength is None for sec in res.sections):
        notes.append("no half-wave (vertical hole): no closed form")
    say("; ".join(notes))
