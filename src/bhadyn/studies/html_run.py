"""The sections of an HTML report that describe one run: the model (resolved in SI and as the
user gave it), the summary at the measuring positions with the reasons behind each verdict,
the interactive orbits and the time series.

Used for a run folder and for the single case of a study without axes (the position study).
Ranges in mm, positions in m from the bit, forces in N, torques in N·m, times in s.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import tomli_w

from bhadyn.model import BHAModel, derived_numbers, dump_toml
from bhadyn.plot import orbit_figure, plotly_text, timeseries_figure, window_text
from bhadyn.studies.html_page import Page, details, esc, number, state_cell, table
from bhadyn.studies.report_data import (
    RunData,
    given_rows,
    position_series,
    run_length,
    string_series,
    verdict_reasons,
)

__all__ = ["add_model_section", "add_run_sections", "model_line", "position_table"]


def model_line(m: BHAModel, duration_s: float | None = None) -> str:
    """One line naming a model's operating point and numerics, with the length of its run
    (:func:`~bhadyn.studies.report_data.run_length`: ``duration_s``, the time a run
    reached, s; None: what the model asks for)."""
    return (
        f"{m.name}: {m.operation.rpm:g} r/min, WOB {m.operation.wob:g} N, μ "
        f"{m.wellbore.friction:g}, {m.n_elements} elements, {run_length(m, duration_s)}, "
        f"{m.solver.step_rule()}"
    )


def _toml(data: Mapping[str, Any]) -> str:
    try:
        return tomli_w.dumps(_no_none(data))
    except (TypeError, ValueError):
        return json.dumps(data, indent=2, default=str)


def _no_none(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _no_none(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_no_none(v) for v in obj]
    return obj


def _given_parts(
    given: Mapping[str, Any],
    model: BHAModel,
    provenance: Mapping[str, Any],
    swept: Sequence[str],
) -> list[str]:
    """The model as given: the values written with units or set on the command line beside
    their SI values, every value in a collapsed table, and the TOML as given."""
    source = provenance.get("model") or "the default model (li2020-model)"
    sets = [str(s) for s in provenance.get("overrides") or []]
    set_paths = {s.partition("=")[0].strip() for s in sets}
    rows = []
    for path, as_given, resolved, unit in given_rows(given, model):
        if path in swept:
            resolved = "swept (see the cases)"
        rows.append((path, as_given, resolved, unit))
    marked = [r for r in rows if r[0] in set_paths or (r[1].startswith('"') and r[2][:1].isdigit())]
    out = [
        f"<p>As given: {esc(source)}"
        + (f" with <code>--set {esc(' --set '.join(sets))}</code>" if sets else "")
        + ". A bare number is SI (operation.rpm in r/min).</p>"
    ]
    columns = ("field", "as given", "resolved (SI)", "field's unit / meaning")
    if marked:
        out.append(table(columns, marked, caption="values given with units or by --set"))
    out.append(details(f"every value as given ({len(rows)})", table(columns, rows)))
    out.append(details("the model as given (TOML)", f"<pre>{esc(_toml(given))}</pre>"))
    return out


def add_model_section(
    page: Page,
    model: BHAModel,
    model_hash: str,
    provenance: Mapping[str, Any] | None,
    *,
    title: str = "Model",
    swept: Sequence[str] = (),
    duration_s: float | None = None,
) -> None:
    """The model: its key numbers, the sections' derived numbers (SI), the values the user
    gave beside their SI resolution (``swept`` paths differ per case), and both TOML
    texts. ``duration_s``: the simulated time of the run shown (s), else the model's."""
    d = derived_numbers(model)
    parts = [
        f"<p>{esc(model_line(model, duration_s))}. Length {d['length_m']:.4g} m, mass "
        f"{d['mass_kg']:.4g} kg, buoyed weight {d['buoyed_weight_N']:.4g} N. Model SHA-256 "
        f"<code>{esc(model_hash)}</code>.</p>"
    ]
    rows = [
        (
            str(i),
            r["kind"],
            number(r["length_m"], ".4g"),
            number(r["mass_kg"], ".4g"),
            number(r["EI_Nm2"], ".4g"),
            number(r["GJ_Nm2"], ".4g"),
            number(r["radial_clearance_m"] * 1e3, ".4g"),
            number(r["buoyed_weight_N_m"], ".4g"),
        )
        for i, r in enumerate(d["sections"])
    ]
    parts.append(
        table(
            (
                "section",
                "kind",
                "length [m]",
                "mass [kg]",
                "EI [N·m²]",
                "GJ [N·m²]",
                "clearance [mm]",
                "buoyed weight [N/m]",
            ),
            rows,
            caption="sections, bit first (derived numbers, SI)",
        )
    )
    given = (provenance or {}).get("given")
    if isinstance(given, Mapping):
        parts += _given_parts(given, model, provenance or {}, swept)
    else:
        parts.append(
            "<p class='note'>The model as the user gave it is not recorded in this folder "
            "(<code>--report</code> records it in provenance.json); below it is resolved in "
            "SI.</p>"
        )
    parts.append(details("the resolved model (TOML, SI)", f"<pre>{esc(dump_toml(model))}</pre>"))
    page.section(title, "".join(parts))


def _whirl(w: Mapping[str, Any] | None) -> str:
    w = w or {}
    if w.get("frequency_hz") is None:
        return "—"
    return f"{w['frequency_hz']:.3g} Hz {w.get('direction') or ''}".strip()


def position_table(summary: Mapping[str, Any], *, caption: str = "") -> str:
    """The per-position table of a summary (steady window, then the whole run from rest),
    followed by the reasons and measures behind each verdict."""
    rows, why = [], []
    failed = None if summary.get("status") == "SUCCESS" else str(summary.get("message", ""))
    for p in summary.get("positions") or []:
        whole = p.get("whole_run") or {}
        rows.append(
            (
                number(p.get("s_m"), "g"),
                state_cell(p.get("state"), failed=failed),
                number(p.get("x_range_mm")),
                number(p.get("y_range_mm")),
                number(p.get("x_mean_mm")),
                number(p.get("y_mean_mm")),
                number(p.get("contact_fraction"), ".2f"),
                _whirl(p.get("whirl")),
                number((p.get("whirl") or {}).get("forward_backward_ratio"), ".3g"),
                number(whole.get("x_range_mm")),
                number(whole.get("y_range_mm")),
                state_cell(whole.get("state")),
            )
        )
        reasons = verdict_reasons(p.get("measures"))
        measures = p.get("measures") or {}
        body = ""
        if reasons:
            body += "<ul>" + "".join(f"<li>{esc(r)}</li>" for r in reasons) + "</ul>"
        if measures:
            body += table(
                ("measure", "value"),
                [(k, number(v, ".4g")) for k, v in measures.items()],
                cls="measures",
            )
        if body:
            why.append(details(f"{p.get('s_m', 0):g} m: {p.get('state') or '—'} — why", body))
    columns = (
        "position [m]",
        "state",
        "X [mm]",
        "Y [mm]",
        "x̄ [mm]",
        "ȳ [mm]",
        "contact",
        "whirl",
        "fwd/bwd",
        "X whole [mm]",
        "Y whole [mm]",
        "state whole",
    )
    return table(columns, rows, caption=caption) + "".join(why)


def add_run_sections(page: Page, run: RunData, provenance: Mapping[str, Any] | None) -> None:
    """Model, summary, orbits and time series of one run."""
    reached = run.summary.get("time_reached_s")
    add_model_section(
        page,
        run.model,
        run.model_hash,
        provenance,
        duration_s=None if reached is None else float(reached),
    )
    summary = run.summary
    window = summary.get("window") or {}
    head = ""
    if summary.get("status") != "SUCCESS":
        head += (
            f"<p class='bad'>The run ended with {esc(summary.get('status'))}: "
            f"{esc(summary.get('message', ''))}</p>"
        )
    if window.get("steady"):
        head += f"<p>{esc(window_text(window))}; ranges are peak-to-peak.</p>"
    page.section(
        "Summary at the measuring positions",
        head
        + position_table(summary, caption="steady window, then the whole run from rest")
        + f"<p class='note'>{summary.get('steps', '—')} steps, "
        f"{summary.get('newton_iterations', '—')} Newton iterations, "
        f"{number(summary.get('simulated_time_s'), '.3g')} s simulated in "
        f"{number(summary.get('wall_time_s'), '.3g')} s.</p>",
    )
    sol = run.solution
    if sol is None:
        page.section("Orbits and time series", f"<p class='note'>{esc(run.note)}</p>")
        return
    t0 = float((window.get("steady") or {}).get("start_s", 0.0))
    per = {round(float(p["s_m"]), 9): p for p in summary.get("positions") or []}
    figs = []
    for s in sol.model.numerics.measuring_positions:
        t, x, y = sol.trajectory(float(s))
        info = per.get(round(float(s), 9), {})
        title = f"{float(s):g} m from the bit"
        if info.get("x_range_mm") is not None:
            title += (
                f"<br>X {info['x_range_mm']:.3f} mm, Y {info['y_range_mm']:.3f} mm: "
                f"<b>{plotly_text(info.get('state') or '—')}</b>"
            )
        c_mm = float(info.get("clearance_mm") or sol.clearance[sol.nearest_node(float(s))] * 1e3)
        figs.append(
            page.figure(orbit_figure(t, x, y, clearance_mm=c_mm, steady_start_s=t0, title=title))
        )
    page.section(
        "Orbits in the clearance circle",
        "<p>Seen from the surface looking downhole, x right, y up; the string turns "
        "clockwise. Blue: the steady window; grey: the whole run from rest. Drag to zoom, "
        "double-click to reset; hover for the time.</p>"
        f"<div class='grid'>{''.join(figs)}</div>",
    )
    series = position_series(sol)
    body = page.figure(
        timeseries_figure(
            series,
            steady_start_s=t0,
            title="at the measuring positions; shaded: the discarded start-up transient",
        )
    )
    whole = string_series(sol)
    if whole is not None:
        body += page.figure(
            timeseries_figure(
                [whole],
                steady_start_s=t0,
                title="whole string: total wall contact force and friction torque",
                height=420,
            )
        )
    page.section(
        "Time series",
        "<p>x, y of the centre; the wall's normal force on the node at each position and its "
        "friction torque about the string's axis (positive: against the clockwise turning). "
        "Curves keep their min-max envelope.</p>" + body,
    )
