"""Interactive figures of one run for HTML pages: Plotly figure dicts (``{"data", "layout"}``,
plain JSON values) that plotly.js draws in the browser, with zoom and hover.

No Python plotting library is needed here: a figure is a mapping, drawn by the plotly.js that
the page inlines (:mod:`bhadyn.studies.html_page`). Curves are thinned
(:mod:`bhadyn.plot.decimate`) so that a page stays small.

Lateral views follow docs/model.md, conventions: seen from the surface looking downhole, x
right, y up; the functions take lengths in m (SI) and draw them in mm; times in s, forces in N,
torques in N·m. Motion states have one colour each (:data:`STATE_COLOURS`), shared with the
motion-state map.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bhadyn.analysis import MotionState
from bhadyn.plot.decimate import envelope_indices, path_indices, rounded

__all__ = [
    "FAILED_COLOUR",
    "NOT_MEASURED_COLOUR",
    "STATE_COLOURS",
    "PlotlyFigure",
    "SeriesData",
    "orbit_figure",
    "plotly_text",
    "timeseries_figure",
]

#: A Plotly figure: ``{"data": [trace, ...], "layout": {...}}`` of plain JSON values.
PlotlyFigure = dict[str, Any]

#: One colour per motion state (by its printed name), in every figure and table.
STATE_COLOURS: dict[str, str] = {
    MotionState.RESTING_CONTACT.value: "#9aa5b1",
    MotionState.DOT_LIKE_CIRCULAR.value: "#74b9e8",
    MotionState.CIRCULAR_ARC_SWING.value: "#2a9d8f",
    MotionState.FIGURE_EIGHT_SWING.value: "#e9c46a",
    MotionState.FORWARD_WHIRL.value: "#e76f51",
    MotionState.BACKWARD_WHIRL.value: "#9b2226",
    MotionState.IRREGULAR.value: "#7b5ea7",
}
#: Cells or rows whose run failed (never a state's colour).
FAILED_COLOUR = "#ffffff"
#: Runs that completed but whose steady window gave no state.
NOT_MEASURED_COLOUR = "#dddddd"

#: Line colours of the measuring positions (matplotlib's default cycle).
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")


def plotly_text(text: object) -> str:
    """``text`` escaped for Plotly's titles and labels, which read a small set of HTML tags
    (``<br>``, ``<b>``) and entities: only ``&``, ``<`` and ``>`` are escaped, since Plotly
    shows other entities, such as ``&quot;`` of ``html.escape``, as written."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


#: Hover text of a point of a lateral path (customdata: the time, s).
ORBIT_HOVER = "t = %{customdata:.4f} s<br>x = %{x:.4f} mm<br>y = %{y:.4f} mm<extra></extra>"


def _mm(values: ArrayLike) -> NDArray[np.float64]:
    millimetres: NDArray[np.float64] = np.asarray(values, dtype=float) * 1e3
    return millimetres


def wall_trace(c_mm: float) -> dict[str, Any]:
    """The wall: a circle of radius ``c_mm`` (the radial clearance, mm) around the hole's
    centre, without hover."""
    th = np.linspace(0.0, 2.0 * np.pi, 181)
    return {
        "type": "scatter",
        "mode": "lines",
        "x": rounded(c_mm * np.cos(th), 4),
        "y": rounded(c_mm * np.sin(th), 4),
        "line": {"color": "black", "width": 1},
        "hoverinfo": "skip",
        "name": "wall",
        "showlegend": False,
    }


def orbit_traces(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    steady_start_s: float,
    *,
    max_points: int = 1500,
    whole_points: int = 700,
) -> list[dict[str, Any]]:
    """The traces of one lateral path (``x``, ``y`` in m at the times ``t``, s): the whole run
    from rest in grey, the steady window (t ≥ ``steady_start_s``) in blue and its last point,
    thinned to about ``max_points`` (steady) and ``whole_points`` (whole run) samples."""
    tt = np.asarray(t, dtype=float)
    xm, ym = _mm(x), _mm(y)
    traces: list[dict[str, Any]] = []
    iw = path_indices([xm, ym], whole_points)
    traces.append(
        {
            "type": "scatter",
            "mode": "lines",
            "x": rounded(xm[iw]),
            "y": rounded(ym[iw]),
            "customdata": rounded(tt[iw], 6),
            "hovertemplate": ORBIT_HOVER,
            "line": {"color": "#9a9a9a", "width": 0.7},
            "opacity": 0.6,
            "name": "whole run from rest",
        }
    )
    keep = np.flatnonzero(tt >= steady_start_s)
    if keep.size:
        xs, ys, ts = xm[keep], ym[keep], tt[keep]
        i = path_indices([xs, ys], max_points)
        traces.append(
            {
                "type": "scatter",
                "mode": "lines",
                "x": rounded(xs[i]),
                "y": rounded(ys[i]),
                "customdata": rounded(ts[i], 6),
                "hovertemplate": ORBIT_HOVER,
                "line": {"color": PALETTE[0], "width": 1.1},
                "name": f"steady window (t ≥ {steady_start_s:.3g} s)",
            }
        )
        traces.append(
            {
                "type": "scatter",
                "mode": "markers",
                "x": rounded(xs[-1:]),
                "y": rounded(ys[-1:]),
                "customdata": rounded(ts[-1:], 6),
                "hovertemplate": ORBIT_HOVER,
                "marker": {"color": "#d62728", "size": 6},
                "name": "end of the run",
            }
        )
    return traces


def orbit_figure(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    *,
    clearance_mm: float,
    steady_start_s: float,
    title: str,
    height: int = 360,
    max_points: int = 1500,
) -> PlotlyFigure:
    """The centre's path at one position inside its clearance circle (radius
    ``clearance_mm``, mm), seen from the surface looking downhole: the whole run from rest
    (grey) and the steady window from ``steady_start_s`` s (blue); hover gives the time (s)
    and x, y (mm); the axes are equal and zoomable."""
    lim = 1.1 * clearance_mm
    traces = [
        wall_trace(clearance_mm),
        *orbit_traces(t, x, y, steady_start_s, max_points=max_points),
    ]
    axis = {"range": [-lim, lim], "zeroline": False, "showgrid": True, "gridcolor": "#eee"}
    return {
        "data": traces,
        "layout": {
            "title": {"text": title, "font": {"size": 12}, "x": 0.02, "xanchor": "left"},
            "xaxis": {**axis, "title": {"text": "x (right) [mm]"}, "constrain": "domain"},
            "yaxis": {
                **axis,
                "title": {"text": "y (high side) [mm]"},
                "scaleanchor": "x",
                "scaleratio": 1,
            },
            "height": height,
            "margin": {"l": 55, "r": 10, "t": 60, "b": 45},
            "showlegend": False,
            "hovermode": "closest",
            "plot_bgcolor": "white",
        },
    }


@dataclass(frozen=True)
class SeriesData:
    """The time series of one measuring position: times (s), centre x and y (m), the wall's
    normal force on the nearest node (N) and its friction torque about the string's axis
    (N·m, positive: against the clockwise turning); None where a run does not store them
    (or, for the whole string, where they have no meaning)."""

    label: str
    t: NDArray[np.float64]
    x: NDArray[np.float64] | None
    y: NDArray[np.float64] | None
    contact_force: NDArray[np.float64] | None = None
    torque: NDArray[np.float64] | None = None


#: Rows of the time-series figure: (attribute, axis title, scale to the drawn unit).
_ROWS = (
    ("x", "x (right) [mm]", 1e3),
    ("y", "y (high side) [mm]", 1e3),
    ("contact_force", "contact force [N]", 1.0),
    ("torque", "friction torque [N·m]", 1.0),
)


def timeseries_figure(
    series: Sequence[SeriesData],
    *,
    steady_start_s: float,
    title: str,
    buckets: int = 700,
    height: int = 760,
) -> PlotlyFigure:
    """x(t), y(t) (mm), contact force (N) and friction torque (N·m) at each measuring position,
    stacked on one zoomable time axis (s), from rest to the end of the run; the discarded
    start-up transient (before ``steady_start_s`` s) is shaded. Each curve keeps its min-max
    envelope over ``buckets`` buckets. Rows without data in any series are left out."""
    rows = [r for r in _ROWS if any(getattr(s, r[0]) is not None for s in series)]
    n = max(len(rows), 1)
    gap = 0.06
    span = (1.0 - gap * (n - 1)) / n
    layout: dict[str, Any] = {
        "title": {"text": title, "font": {"size": 12}, "x": 0.02, "xanchor": "left"},
        "height": height,
        "margin": {"l": 70, "r": 10, "t": 60, "b": 45},
        "hovermode": "x unified",
        "legend": {"orientation": "h", "y": 1.0, "yanchor": "bottom", "x": 1, "xanchor": "right"},
        "plot_bgcolor": "white",
        "shapes": [],
    }
    data: list[dict[str, Any]] = []
    t_end = max((float(s.t[-1]) for s in series if s.t.size), default=1.0)
    for k, (attr, label, scale) in enumerate(rows):
        axis = "" if k == 0 else str(k + 1)
        top = 1.0 - k * (span + gap)
        layout[f"yaxis{axis}"] = {
            "domain": [max(top - span, 0.0), top],
            "title": {"text": label, "font": {"size": 11}},
            "gridcolor": "#eee",
            "zeroline": False,
        }
        xaxis: dict[str, Any] = {"anchor": f"y{axis}", "gridcolor": "#eee", "range": [0, t_end]}
        if k:
            xaxis["matches"] = "x"
        xaxis["showticklabels"] = k == n - 1
        if k == n - 1:
            xaxis["title"] = {"text": "time [s]"}
        layout[f"xaxis{axis}"] = xaxis
        layout["shapes"].append(
            {
                "type": "rect",
                "xref": f"x{axis}",
                "yref": f"y{axis} domain",
                "x0": 0,
                "x1": min(steady_start_s, t_end),
                "y0": 0,
                "y1": 1,
                "fillcolor": "#888",
                "opacity": 0.15,
                "line": {"width": 0},
                "layer": "below",
            }
        )
        for i, s in enumerate(series):
            values = getattr(s, attr)
            if values is None:
                continue
            v = np.asarray(values, dtype=float) * scale
            idx = envelope_indices(v, buckets)
            data.append(
                {
                    "type": "scatter",
                    "mode": "lines",
                    "x": rounded(s.t[idx], 6),
                    "y": rounded(v[idx]),
                    "xaxis": f"x{axis}",
                    "yaxis": f"y{axis}",
                    "name": s.label,
                    "legendgroup": s.label,
                    "showlegend": k == 0,
                    "line": {"color": PALETTE[i % len(PALETTE)], "width": 0.9},
                    "hovertemplate": "%{y:.4g}",
                }
            )
    return {"data": data, "layout": layout}


def finite_or_none(value: Any) -> float | None:
    """``value`` as a float, or None when it is missing or not finite."""
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None
