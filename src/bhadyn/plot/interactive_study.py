"""Interactive figures of a parameter study and of a calibration for HTML pages: Plotly
figure dicts (see :mod:`bhadyn.plot.interactive`).

They read what the matplotlib figures read (:class:`~bhadyn.plot.study.StudyView`,
:class:`~bhadyn.plot.study.CaseResultView`, :class:`~bhadyn.plot.calibration.CalibrationView`):
this room sits below the studies. Ranges are peak-to-peak in mm, positions in m from the bit,
relative errors in per cent.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bhadyn.analysis import transient_time
from bhadyn.io import load_result
from bhadyn.model import BHAModel, nearest_node, reference_for
from bhadyn.plot.base import value_label
from bhadyn.plot.calibration import CalibrationView
from bhadyn.plot.interactive import (
    PALETTE,
    PlotlyFigure,
    finite_or_none,
    orbit_figure,
    plotly_text,
)
from bhadyn.plot.study import CaseResultView, StudyView, _panels, numeric, range_rows

if TYPE_CHECKING:  # pragma: no cover
    from bhadyn.solve import Solution

__all__ = ["calibration_figures", "study_orbit_figures", "study_ranges_figure"]


def study_orbit_figures(
    study: StudyView,
    cases: Sequence[CaseResultView],
    *,
    max_points: int = 1000,
    loaded: dict[Path, Solution] | None = None,
) -> list[PlotlyFigure]:
    """The trajectory grid of a study as one small orbit figure per panel: per case at the
    study's position (per measuring position for a study without axes), the whole run in grey
    and the steady window in blue, titled with the steady ranges (mm) and state. Cases without
    a readable ``result.nc`` are left out.

    ``loaded``: a cache of the solutions read (``result.nc`` path → solution), used and
    filled here, so that a caller that passes it can reuse what was read."""
    figures = []
    if loaded is None:
        loaded = {}
    for cr, s, title in _panels(study, cases):
        if not cr.result_file.is_file():
            continue
        if cr.result_file not in loaded:
            try:
                loaded[cr.result_file] = load_result(cr.result_file)
            except (OSError, ValueError, KeyError):
                continue  # a damaged result: the tables still show the case
        sol = loaded[cr.result_file]
        t, x, y = sol.trajectory(s)
        info: dict[str, Any] = next(
            (p for p in (cr.summary or {}).get("positions", []) if abs(p["s_m"] - s) < 1e-9), {}
        )
        if info.get("x_range_mm") is not None:
            title += (
                f"<br>X {info['x_range_mm']:.3f} mm, Y {info['y_range_mm']:.3f} mm: "
                f"<b>{plotly_text(info.get('state') or '—')}</b>"
            )
        c_mm = float(sol.clearance[nearest_node(sol.s, s)]) * 1e3
        figures.append(
            orbit_figure(
                t,
                x,
                y,
                clearance_mm=c_mm,
                steady_start_s=transient_time(sol),
                title=title,
                height=330,
                max_points=max_points,
            )
        )
    return figures


def _trace(xs: list[Any], ys: list[float | None], axis: str, **kw: Any) -> dict[str, Any]:
    return {"type": "scatter", "x": xs, "y": ys, "xaxis": f"x{axis}", "yaxis": f"y{axis}", **kw}


def study_ranges_figure(
    study: StudyView, rows: Sequence[dict[str, Any]], model: BHAModel | None = None
) -> PlotlyFigure:
    """X and Y ranges (peak-to-peak, mm) against the swept value, as
    :func:`bhadyn.plot.plot_study_ranges` draws them: the first axis (the measuring position,
    m from the bit, for a study without axes), one line per value of the other axes, solid for
    the steady window and dotted for the whole run from rest; hover gives the state. The
    position study also shows its reference table (:func:`bhadyn.model.reference_for`)."""
    xkey, others, chosen, xlabel = range_rows(study, rows)
    categorical = not numeric([r[xkey] for r in chosen])
    lines: dict[tuple[str, ...], list[dict[str, Any]]] = {}
    for r in chosen:
        lines.setdefault(tuple(value_label(r[o]) for o in others), []).append(r)
    data: list[dict[str, Any]] = []
    for i, (key, rs) in enumerate(lines.items()):
        if not categorical:
            rs = sorted(rs, key=lambda r: float(r[xkey]))
        xs = [value_label(r[xkey]) if categorical else r[xkey] for r in rs]
        label = ", ".join(f"{o.rsplit('.', 1)[-1]} = {k}" for o, k in zip(others, key, strict=True))
        colour = PALETTE[i % len(PALETTE)]
        states = [str(r.get("state") or "—") for r in rs]
        for axis, metric in (("", "x_range_mm"), ("2", "y_range_mm")):
            whole = metric.replace("_range_mm", "_range_whole_mm")
            name = f"{label}, " if label else ""
            data.append(
                _trace(
                    xs,
                    [finite_or_none(r.get(metric)) for r in rs],
                    axis,
                    mode="lines+markers",
                    name=f"{name}steady window",
                    legendgroup=f"{i}s",
                    showlegend=axis == "",
                    line={"color": colour},
                    text=states,
                    hovertemplate="%{x}: %{y:.3f} mm<br>%{text}<extra>steady</extra>",
                )
            )
            data.append(
                _trace(
                    xs,
                    [finite_or_none(r.get(whole)) for r in rs],
                    axis,
                    mode="lines+markers",
                    name=f"{name}whole run from rest",
                    legendgroup=f"{i}w",
                    showlegend=axis == "",
                    line={"color": colour, "dash": "dot"},
                    marker={"symbol": "circle-open"},
                    opacity=0.6,
                    hovertemplate="%{x}: %{y:.3f} mm<extra>whole run</extra>",
                )
            )
    if not study.axes:
        ref_name, table = reference_for(model)
        ref = sorted(table, key=lambda p: p.s_m)
        for axis, attr in (("", "x_range_mm"), ("2", "y_range_mm")):
            data.append(
                _trace(
                    [p.s_m for p in ref],
                    [getattr(p, attr) for p in ref],
                    axis,
                    mode="lines+markers",
                    name=f"reference (Li et al. 2020, {ref_name})",
                    legendgroup="ref",
                    showlegend=axis == "",
                    line={"color": "black", "dash": "dash"},
                    marker={"symbol": "x"},
                    text=[p.state or "" for p in ref],
                    hovertemplate="%{x}: %{y:.3f} mm<br>%{text}<extra>reference</extra>",
                )
            )
    axis_type = {"type": "category"} if categorical else {}
    return {
        "data": data,
        "layout": {
            "title": {"text": f"{study.title}: lateral displacement", "font": {"size": 13}},
            "xaxis": {"domain": [0, 0.46], "title": {"text": xlabel}, **axis_type},
            "xaxis2": {"domain": [0.54, 1], "title": {"text": xlabel}, "anchor": "y2", **axis_type},
            "yaxis": {"title": {"text": "X range (peak-to-peak) [mm]"}, "rangemode": "tozero"},
            "yaxis2": {
                "title": {"text": "Y range (peak-to-peak) [mm]"},
                "rangemode": "tozero",
                "anchor": "x2",
            },
            "height": 430,
            "margin": {"l": 60, "r": 10, "t": 50, "b": 50},
            "legend": {"orientation": "h", "y": -0.22},
            "hovermode": "closest",
        },
    }


def calibration_figures(result: CalibrationView) -> list[PlotlyFigure]:
    """Two figures of a calibration: computed against target X and Y ranges (mm) in the
    fitted window with a ±15 % band around equality (hover: the row's position, m from the
    bit), and the relative error (%) of X and Y per target row in both windows."""
    rows = result.rows
    data: list[dict[str, Any]] = []
    top = 1e-3
    for axis, k in (("", "x"), ("2", "y")):
        tgt = [float(r[f"{k}_target_mm"]) for r in rows]
        comp = [finite_or_none(r.get(f"{k}_{r['window_fitted']}_mm")) for r in rows]
        whole = [finite_or_none(r.get(f"{k}_whole_run_mm")) for r in rows]
        top = max([top, *tgt, *(c for c in comp if c is not None)])
        where = [f"{r['position_m']:g} m" for r in rows]
        data.append(
            _trace(
                tgt,
                comp,
                axis,
                mode="markers+text",
                text=where,
                textposition="top right",
                name="fitted window",
                legendgroup="fit",
                showlegend=axis == "",
                marker={"color": PALETTE[0], "size": 9},
                hovertemplate="%{text}: target %{x:.3f} mm, computed %{y:.3f} mm<extra></extra>",
            )
        )
        data.append(
            _trace(
                tgt,
                whole,
                axis,
                mode="markers",
                text=where,
                name="whole run from rest",
                legendgroup="whole",
                showlegend=axis == "",
                marker={"color": PALETTE[1], "symbol": "x", "size": 8},
                hovertemplate="%{text}: target %{x:.3f} mm, whole run %{y:.3f} mm<extra></extra>",
            )
        )
    top *= 1.15
    for axis in ("", "2"):
        data.insert(
            0,
            _trace(
                [0, top, top, 0],
                [0, 0.85 * top, 1.15 * top, 0],
                axis,
                mode="lines",
                fill="toself",
                fillcolor="rgba(0,0,0,0.07)",
                line={"width": 0},
                name="±15 %",
                legendgroup="band",
                showlegend=axis == "",
                hoverinfo="skip",
            ),
        )
    err = result.mean_abs_relative_error
    title = f"calibration on {result.target.name}: mean |relative error| " + ", ".join(
        f"{w} {100 * v:.1f} %" for w, v in err.items()
    )
    axes: dict[str, Any] = {}
    for axis, k, dom in (("", "X", [0, 0.45]), ("2", "Y", [0.55, 1])):
        axes[f"xaxis{axis}"] = {
            "domain": dom,
            "range": [0, top],
            "title": {"text": f"target {k} [mm]"},
        }
        axes[f"yaxis{axis}"] = {
            "range": [0, top],
            "title": {"text": f"computed {k} [mm]"},
            "scaleanchor": f"x{axis}",
            "anchor": f"x{axis}",
        }
        if axis:
            axes[f"xaxis{axis}"]["anchor"] = "y2"
    scatter = {
        "data": data,
        "layout": {
            "title": {"text": title, "font": {"size": 13}},
            "height": 440,
            "margin": {"l": 60, "r": 10, "t": 50, "b": 50},
            "legend": {"orientation": "h", "y": -0.2},
            "hovermode": "closest",
            **axes,
        },
    }
    bars: list[dict[str, Any]] = []
    labels = [
        f"{r['position_m']:g} m" + (f" ({i})" if _repeats(rows, r) else "")
        for i, r in enumerate(rows)
    ]
    for n, (window, k) in enumerate((w, k) for w in ("steady", "whole_run") for k in ("x", "y")):
        values = []
        for r in rows:
            got, want = finite_or_none(r.get(f"{k}_{window}_mm")), float(r[f"{k}_target_mm"])
            values.append(None if got is None or want == 0 else 100.0 * (got - want) / want)
        if all(v is None for v in values):
            continue
        bars.append(
            {
                "type": "bar",
                "x": labels,
                "y": values,
                "name": f"{k.upper()}, {window.replace('_', ' ')}",
                "marker": {"color": PALETTE[n % len(PALETTE)]},
                "hovertemplate": "%{x}: %{y:.1f} %<extra>%{fullData.name}</extra>",
            }
        )
    residual = {
        "data": bars,
        "layout": {
            "title": {"text": "residuals: (computed − target) / target", "font": {"size": 13}},
            "barmode": "group",
            "height": 380,
            "xaxis": {"title": {"text": "target row (position from the bit)"}, "type": "category"},
            "yaxis": {"title": {"text": "relative error [%]"}, "zeroline": True},
            "margin": {"l": 60, "r": 10, "t": 50, "b": 60},
            "legend": {"orientation": "h", "y": -0.25},
        },
    }
    return [scatter, residual]


def _repeats(rows: Sequence[dict[str, Any]], row: dict[str, Any]) -> bool:
    return sum(1 for r in rows if math.isclose(r["position_m"], row["position_m"])) > 1
