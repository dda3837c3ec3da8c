"""The motion-state map: which state the string is in at one position, over a grid of two
parameters (rotary speed × friction, say), with the lateral displacement as contours.

Two forms of one picture: a matplotlib figure (:func:`plot_state_map`, the PNG) and a Plotly
figure dict (:func:`state_map_figure`, interactive in the HTML report). Both read only what
:class:`StateMapView` and :class:`MapCellView` name, which ``bhadyn.studies.StateMap``
provides (this room sits below the studies). A cell whose run failed is drawn as failed
(white, crossed out), a cell that ran but gave no steady state as "not measured" (grey,
dotted); neither ever gets a state's colour. The lateral displacement of a cell is the larger
of its X and Y peak-to-peak ranges over the steady window, mm.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from bhadyn.plot.base import new_figure, value_label
from bhadyn.plot.interactive import (
    FAILED_COLOUR,
    NOT_MEASURED_COLOUR,
    STATE_COLOURS,
    PlotlyFigure,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = [
    "CELL_FAILED",
    "CELL_NOT_MEASURED",
    "CELL_OK",
    "MapCellView",
    "StateMapView",
    "axis_label",
    "plot_state_map",
    "state_map_figure",
]

#: A cell's status: a state was classified, the run failed, or it ran without a steady state.
CELL_OK, CELL_FAILED, CELL_NOT_MEASURED = "ok", "failed", "not measured"

#: Axis titles (with units) of the paths a map usually sweeps; others show their path.
AXIS_LABELS = {
    "operation.rpm": "rotary speed [r/min]",
    "wellbore.friction": "wall friction coefficient μ",
    "operation.wob": "weight on bit [N]",
    "wellbore.inclination": "inclination [rad]",
    "wellbore.diameter": "hole diameter [m]",
    "eccentricity.magnitude": "mass eccentricity [m]",
}


def axis_label(path: str) -> str:
    """The axis title of a swept dotted path, with its unit (SI unless named)."""
    return AXIS_LABELS.get(path, f"{path} (SI)")


class MapCellView(Protocol):
    """What the map figures read of one cell."""

    @property
    def ix(self) -> int:
        """Index of the cell's value on the x axis."""

    @property
    def iy(self) -> int:
        """Index of the cell's value on the y axis."""

    @property
    def status(self) -> str:
        """:data:`CELL_OK`, :data:`CELL_FAILED` or :data:`CELL_NOT_MEASURED`."""

    @property
    def state(self) -> str | None:
        """The motion state's printed name (None unless the status is ok)."""

    @property
    def x_range_mm(self) -> float | None:
        """X peak-to-peak range over the steady window, mm."""

    @property
    def y_range_mm(self) -> float | None:
        """Y peak-to-peak range over the steady window, mm."""

    @property
    def displacement_mm(self) -> float | None:
        """The larger of the two ranges, mm."""

    @property
    def message(self) -> str:
        """Why a cell failed or was not measured (empty when ok)."""


class StateMapView(Protocol):
    """What the map figures read of a map."""

    @property
    def title(self) -> str:
        """A line naming the model and the window."""

    @property
    def x_path(self) -> str:
        """Dotted path swept along x."""

    @property
    def y_path(self) -> str:
        """Dotted path swept along y."""

    @property
    def x_values(self) -> tuple[float, ...]:
        """Values along x (SI as resolved; operation.rpm in r/min)."""

    @property
    def y_values(self) -> tuple[float, ...]:
        """Values along y."""

    @property
    def position_m(self) -> float:
        """Measuring position of the map, m from the bit."""

    @property
    def cells(self) -> Sequence[MapCellView]:
        """Every cell of the grid."""


def _states_present(view: StateMapView) -> list[str]:
    found = {c.state for c in view.cells if c.status == CELL_OK and c.state}
    return [s for s in STATE_COLOURS if s in found] + sorted(found - set(STATE_COLOURS))


def _grid(view: StateMapView, value: Any) -> np.ndarray[Any, Any]:
    """A (ny, nx) array of ``value(cell)`` (NaN where a cell is missing)."""
    out = np.full((len(view.y_values), len(view.x_values)), np.nan)
    for c in view.cells:
        v = value(c)
        out[c.iy, c.ix] = math.nan if v is None else float(v)
    return out


def _edges(values: Sequence[float]) -> np.ndarray[Any, Any]:
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        half = 0.5 * abs(v[0]) if v[0] else 0.5
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _levels(d: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    """Round contour levels (mm) strictly inside the range of the finite values of ``d``."""
    from matplotlib.ticker import MaxNLocator

    finite = d[np.isfinite(d)]
    if finite.size < 4 or finite.max() <= finite.min():
        return np.array([])
    ticks = MaxNLocator(nbins=7).tick_values(finite.min(), finite.max())
    return np.asarray([v for v in ticks if finite.min() < v < finite.max()])


def plot_state_map(view: StateMapView) -> Figure:
    """The map as a matplotlib figure: one coloured cell per grid point (the legend names the
    states), failed and unmeasured cells marked as such, and contours of the lateral
    displacement (mm)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    states = _states_present(view)
    colours = [STATE_COLOURS.get(s, "#cccccc") for s in states] or ["#cccccc"]
    index = {s: i for i, s in enumerate(states)}
    z = _grid(view, lambda c: index.get(c.state) if c.status == CELL_OK else None)
    xe, ye = _edges(view.x_values), _edges(view.y_values)
    fig = new_figure(figsize=(9.5, 5.6), layout="constrained")
    ax = fig.subplots()
    ax.pcolormesh(
        xe,
        ye,
        np.ma.masked_invalid(z),
        cmap=ListedColormap(colours),
        vmin=-0.5,
        vmax=len(colours) - 0.5,
        edgecolors="white",
        linewidth=0.8,
    )
    handles: list[Any] = [Patch(facecolor=STATE_COLOURS.get(s, "#ccc"), label=s) for s in states]
    for status, face, hatch in (
        (CELL_FAILED, FAILED_COLOUR, "xx"),
        (CELL_NOT_MEASURED, NOT_MEASURED_COLOUR, ".."),
    ):
        cells = [c for c in view.cells if c.status == status]
        for c in cells:
            ax.add_patch(
                Rectangle(
                    (xe[c.ix], ye[c.iy]),
                    xe[c.ix + 1] - xe[c.ix],
                    ye[c.iy + 1] - ye[c.iy],
                    facecolor=face,
                    edgecolor="0.3",
                    hatch=hatch,
                    linewidth=0.5,
                )
            )
        if cells:
            label = "solver failed" if status == CELL_FAILED else "no steady state (not measured)"
            handles.append(Patch(facecolor=face, edgecolor="0.3", hatch=hatch, label=label))
    d = _grid(view, lambda c: c.displacement_mm if c.status == CELL_OK else None)
    levels = _levels(d)
    if len(view.x_values) > 1 and len(view.y_values) > 1 and levels.size:
        cs = ax.contour(
            np.asarray(view.x_values),
            np.asarray(view.y_values),
            np.ma.masked_invalid(d),
            levels=levels,
            colors="black",
            linewidths=0.8,
        )
        ax.clabel(cs, fmt=lambda v: f"{v:.3g} mm", fontsize=7)
        handles.append(Line2D([], [], color="black", lw=0.8, label="lateral displacement [mm]"))
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_xlabel(axis_label(view.x_path))
    ax.set_ylabel(axis_label(view.y_path))
    ax.set_xticks(view.x_values, [value_label(float(f"{v:.4g}")) for v in view.x_values])
    ax.set_yticks(view.y_values, [value_label(float(f"{v:.4g}")) for v in view.y_values])
    ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False
    )
    ax.set_title(
        f"motion state at {view.position_m:g} m from the bit\n{view.title}\n"
        "contours: lateral displacement = larger of the X, Y peak-to-peak ranges [mm]",
        fontsize=9,
    )
    return fig


def _mm(value: float | None) -> str:
    return "—" if value is None else f"{value:.3f}"


def _hover(view: StateMapView, c: MapCellView) -> str:
    where = (
        f"{view.x_path} = {value_label(view.x_values[c.ix])}, "
        f"{view.y_path} = {value_label(view.y_values[c.iy])}"
    )
    if c.status == CELL_OK:
        return f"{where}<br><b>{c.state}</b><br>X {_mm(c.x_range_mm)} mm, Y {_mm(c.y_range_mm)} mm"
    why = c.message.splitlines()[0][:160] if c.message else ""
    head = "solver failed" if c.status == CELL_FAILED else "no steady state (not measured)"
    return f"{where}<br><b>{head}</b><br>{why}"


def _ticks(values: Sequence[float]) -> dict[str, Any]:
    """Plotly axis ticks at the grid's values (4 significant digits), no grid lines."""
    return {
        "showgrid": False,
        "tickmode": "array",
        "tickvals": list(values),
        "ticktext": [value_label(float(f"{v:.4g}")) for v in values],
    }


def state_map_figure(view: StateMapView) -> PlotlyFigure:
    """The map as a Plotly figure dict: a heatmap of the states (a legend entry per state),
    failed cells as crosses and unmeasured ones as open circles (never a state's colour), and
    labelled contours of the lateral displacement (mm); hover names the cell's values, state
    and ranges or why it failed."""
    states = _states_present(view)
    n = max(len(states), 1)
    index = {s: i for i, s in enumerate(states)}
    z = _grid(view, lambda c: index.get(c.state) if c.status == CELL_OK else None)
    scale: list[list[Any]] = []
    for i, s in enumerate(states or ["none"]):
        colour = STATE_COLOURS.get(s, "#cccccc")
        scale += [[i / n, colour], [(i + 1) / n, colour]]
    text = [["" for _ in view.x_values] for _ in view.y_values]
    for c in view.cells:
        text[c.iy][c.ix] = _hover(view, c)
    xs, ys = list(view.x_values), list(view.y_values)
    data: list[dict[str, Any]] = [
        {
            "type": "heatmap",
            "x": xs,
            "y": ys,
            "z": [[None if math.isnan(v) else int(v) for v in row] for row in z],
            "zmin": -0.5,
            "zmax": n - 0.5,
            "colorscale": scale,
            "showscale": False,
            "xgap": 2,
            "ygap": 2,
            "text": text,
            "hovertemplate": "%{text}<extra></extra>",
            "name": "motion state",
        }
    ]
    for s in states:
        data.append(
            {
                "type": "scatter",
                "x": [None],
                "y": [None],
                "mode": "markers",
                "marker": {"symbol": "square", "size": 14, "color": STATE_COLOURS.get(s, "#ccc")},
                "name": s,
                "hoverinfo": "skip",
            }
        )
    for status, symbol, name in (
        (CELL_FAILED, "x", "solver failed"),
        (CELL_NOT_MEASURED, "circle-open", "no steady state (not measured)"),
    ):
        cells = [c for c in view.cells if c.status == status]
        if cells:
            data.append(
                {
                    "type": "scatter",
                    "mode": "markers",
                    "x": [view.x_values[c.ix] for c in cells],
                    "y": [view.y_values[c.iy] for c in cells],
                    "text": [_hover(view, c) for c in cells],
                    "hovertemplate": "%{text}<extra></extra>",
                    "marker": {"symbol": symbol, "size": 16, "color": "#333", "line": {"width": 2}},
                    "name": name,
                }
            )
    d = _grid(view, lambda c: c.displacement_mm if c.status == CELL_OK else None)
    if len(xs) > 1 and len(ys) > 1 and np.isfinite(d).sum() >= 4:
        data.append(
            {
                "type": "contour",
                "x": xs,
                "y": ys,
                "z": [[None if math.isnan(v) else round(float(v), 4) for v in row] for row in d],
                "contours": {"coloring": "none", "showlabels": True, "labelfont": {"size": 10}},
                "line": {"color": "black", "width": 1},
                "ncontours": 7,
                "showscale": False,
                "hoverinfo": "skip",
                "name": "lateral displacement [mm]",
                "showlegend": True,
            }
        )
    return {
        "data": data,
        "layout": {
            "title": {
                "text": f"motion state at {view.position_m:g} m from the bit<br>"
                f"<span style='font-size:11px'>{view.title}; contours: lateral displacement "
                "(larger of X, Y peak-to-peak) [mm]</span>",
                "font": {"size": 13},
            },
            "xaxis": {"title": {"text": axis_label(view.x_path)}, **_ticks(xs)},
            "yaxis": {"title": {"text": axis_label(view.y_path)}, **_ticks(ys)},
            "height": 520,
            "margin": {"l": 70, "r": 10, "t": 70, "b": 55},
            "legend": {"x": 1.02, "y": 1, "xanchor": "left"},
            "hovermode": "closest",
            "plot_bgcolor": "white",
        },
    }
