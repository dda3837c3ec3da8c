"""Figures of one transient run: the trajectory panels at the measuring positions and the
time series. Each function returns a matplotlib ``Figure``; nothing is shown.

Lateral views follow docs/model.md, conventions: seen from the surface looking downhole, x
right, y up; plotted lengths in mm, positions from the bit in m, times in s.

A curve of more than :data:`FIGURE_POINTS` samples (a run of hours) is thinned before it is
drawn, by the rules of :mod:`bhadyn.plot.decimate` (a path keeps every k-th sample and its
extremes, a time series the extremes of each bucket): the picture is the same, and drawing it
costs memory and time bounded by the figure instead of by the run. Shorter curves are drawn
whole.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from bhadyn.analysis import windows
from bhadyn.plot.base import clearance_circle, fixed_margins, new_figure
from bhadyn.plot.decimate import envelope_indices, path_indices

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import NDArray

    from bhadyn.solve import Recorded

__all__ = [
    "FIGURE_POINTS",
    "plot_timeseries",
    "plot_trajectories",
    "plot_trajectory_panel",
    "window_text",
]

#: Most samples a figure draws of one curve (a run of 40 s at the default 2 ms output
#: interval); longer curves are thinned (module docstring).
FIGURE_POINTS = 20_000


def _path(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.int64]:
    """The samples of the path (x, y) a figure draws: all, or at most about
    :data:`FIGURE_POINTS` of them with the extremes of x and y."""
    return path_indices([x, y], FIGURE_POINTS)


def plot_trajectory_panel(
    ax: Axes,
    t: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    c_mm: float,
    t0: float,
    title: str,
    *,
    whole_run: bool = False,
) -> None:
    """One trajectory panel on ``ax``: the centre's path (``x``, ``y`` in m at the times ``t``,
    s; drawn in mm) from ``t0`` s (the steady window) inside the clearance circle of radius
    ``c_mm`` (mm); with ``whole_run`` also the whole run from rest (t = 0), faint in grey.

    When no sample lies at or after ``t0`` (a run too short for its steady window) nothing but
    the grey whole run is drawn."""
    keep = t >= t0
    clearance_circle(ax, c_mm)
    if whole_run:
        drawn = _path(x, y)
        ax.plot(x[drawn] * 1e3, y[drawn] * 1e3, "-", color="0.6", lw=0.5, alpha=0.6)
    xs, ys = x[keep], y[keep]
    drawn = _path(xs, ys)
    ax.plot(xs[drawn] * 1e3, ys[drawn] * 1e3, "C0-", lw=0.7)
    if np.any(keep):
        ax.plot(xs[-1] * 1e3, ys[-1] * 1e3, "C3o", ms=3)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.grid(alpha=0.3)


def _mm(value: Any) -> str:
    return "—" if value is None else f"{value:.2f}"


def window_text(window: dict[str, Any]) -> str:
    """One line naming the steady window of ``summary.json["window"]`` (or its absence)."""
    st = window["steady"]
    why = f"ramp {st['ramp_time_s']:g} s + {st['transient_revolutions']:g} rev discarded"
    if not st.get("measured", True):
        return (
            f"steady window t ≥ {st['start_s']:.3g} s is too short (run ends at "
            f"{st['end_s']:.3g} s; {why}): no steady metrics"
        )
    return f"steady window t ≥ {st['start_s']:.3g} s to {st['end_s']:.3g} s ({why})"


def plot_trajectories(
    sol: Recorded, summary: dict[str, Any] | None = None, *, whole_run: bool = True
) -> Figure:
    """One panel per measuring position: the centre's path inside the clearance circle, seen
    from the surface looking downhole (docs/model.md, conventions), over the steady window (after
    the start-up transient; see :mod:`bhadyn.analysis.summary`), with the whole run from rest
    faint in grey unless ``whole_run`` is False. ``summary`` is the run's ``summary.json``
    (default: only the windows, no metrics). The titles give the steady peak-to-peak ranges
    (mm) and the whole run's."""
    positions = list(sol.model.numerics.measuring_positions)
    n = max(len(positions), 1)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig = new_figure(figsize=(3.3 * cols, 3.6 * rows + 0.6))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    window = (summary or {}).get("window") or windows(sol)
    t0 = window["steady"]["start_s"]
    per = {p["s_m"]: p for p in (summary or {}).get("positions", [])}
    for ax, s in zip(axes, positions, strict=False):
        track = sol.track(float(s))
        info = per.get(float(s), {})
        whole = info.get("whole_run") or {}
        title = f"{s:g} m from the bit"
        if info.get("x_range_mm") is not None:
            title += f"\nsteady: X {info['x_range_mm']:.2f} mm, Y {info['y_range_mm']:.2f} mm"
            title += f"\n{info.get('state') or ''}"
        elif info:
            why = "window too short" if not window["steady"].get("measured", True) else "none"
            title += f"\nsteady: no metrics ({why})"
        if whole_run and whole.get("x_range_mm") is not None:
            title += f"\nwhole run: X {_mm(whole['x_range_mm'])}, Y {_mm(whole['y_range_mm'])} mm"
        plot_trajectory_panel(
            ax, track.t, track.x, track.y, track.clearance * 1e3, t0, title, whole_run=whole_run
        )
    for ax in axes[len(positions) :]:
        ax.set_visible(False)
    # in inches: the suptitle's two lines, the panels' titles (up to four lines of 9 pt) and
    # the axis labels; the panels are square inside what is left
    lines = max((ax.get_title().count("\n") + 1 for ax in axes), default=1)
    titles = 0.16 * lines + 0.08
    fixed_margins(
        fig, left=0.55, right=0.15, top=0.5 + titles, bottom=0.5, wspace=0.6, hspace=titles + 0.5
    )
    m = sol.model
    shown = window_text(window) + (
        " in blue; whole run from rest (t ≥ 0) in grey" if whole_run else ""
    )
    fig.suptitle(
        f"{m.name}: {m.operation.rpm:g} r/min, WOB {m.operation.wob:g} N, "
        f"μ {m.wellbore.friction:g} — seen from the surface, string turning clockwise\n{shown}",
        fontsize=10,
    )
    return fig


def plot_timeseries(sol: Recorded) -> Figure:
    """x(t) and y(t) at each measuring position (mm), from rest (t = 0) to the end of the run;
    the discarded start-up transient (before the steady window) is shaded. ``sol`` is a
    solution or a streamed run's record."""
    positions = list(sol.model.numerics.measuring_positions)
    fig = new_figure(figsize=(10, 5.5))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    fixed_margins(fig, left=0.75, right=0.2, top=0.35, bottom=0.55, hspace=0.15)
    for i, s in enumerate(positions):
        t, x, y = sol.trajectory(float(s))
        ix, iy = (envelope_indices(a, FIGURE_POINTS // 2) for a in (x, y))
        ax1.plot(t[ix], x[ix] * 1e3, f"C{i}-", lw=0.8, label=f"{s:g} m")
        ax2.plot(t[iy], y[iy] * 1e3, f"C{i}-", lw=0.8)
    window = windows(sol)
    st = window["steady"]
    t_end = st["end_s"]
    shade_end = min(st["start_s"], t_end) if t_end > 0 else st["start_s"]
    for ax in (ax1, ax2):
        ax.axvspan(0.0, shade_end, color="0.85", zorder=0)
        if st["start_s"] <= t_end:
            ax.axvline(st["start_s"], color="0.4", lw=0.8, ls="--")
    ax1.set_ylabel("x (right) [mm]")
    ax2.set_ylabel("y (high side) [mm]")
    ax2.set_xlabel("time [s]")
    ax1.legend(fontsize=8, ncol=4, title="distance from the bit")
    ax1.set_title(
        f"shaded: discarded start-up transient (t < {st['start_s']:.3g} s); " + window_text(window),
        fontsize=9,
    )
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    return fig
