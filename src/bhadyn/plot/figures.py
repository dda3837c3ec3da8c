"""Figures. Functions take results and return a matplotlib ``Figure``; nothing is shown.

Lateral views follow docs/model.md, conventions: seen from the surface looking downhole, x right, y
up; plotted
lengths in mm, positions from the bit in m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from bhadyn.solve import ModalResult, StaticResult

__all__ = [
    "plot_campbell",
    "plot_modes",
    "plot_static",
    "plot_timeseries",
    "plot_trajectories",
    "plot_trajectory_panel",
    "window_text",
]


def _figure(**kw: Any) -> Figure:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    return Figure(**kw)


def plot_static(res: StaticResult) -> Figure:
    """Deflected shape with the wall and the contact intervals; side force below."""
    fig = _figure(figsize=(9, 6.5), layout="constrained")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    s = res.s
    c = res.clearance * 1e3
    for ax, comp, name in ((ax1, res.y, "y (high side) [mm]"), (ax2, res.x, "x (right) [mm]")):
        ax.plot(s, comp * 1e3, "C0-", lw=1.5, label="centre of the string")
        ax.plot(s, -c, "k-", lw=1, label="wall (clearance)")
        ax.plot(s, c, "k-", lw=1)
        ax.fill_between(s, -c - 0.15 * np.max(c), -c, color="0.8")
        ax.fill_between(s, c, c + 0.15 * np.max(c), color="0.8")
        for a, b in res.contact_intervals:
            ax.axvspan(a, b if b > a else a + 1e-3 * s[-1], color="C3", alpha=0.15)
        ax.set_ylabel(name)
    ax1.legend(loc="upper right", fontsize=8)
    ax1.set_title(
        f"{res.system.model.name}: static equilibrium — contact from "
        f"{res.touchdown_from_bit or 0:.3f} m to {s[-1] - (res.touchdown_from_top or 0):.3f} m "
        "from the bit (shaded)"
        if res.contact_intervals
        else f"{res.system.model.name}: static equilibrium — no wall contact"
    )
    ax3.plot(s, res.side_force_per_length, "C3.-", ms=3)
    ax3.set_ylabel("side force [N/m]")
    ax3.set_xlabel("distance from the bit s [m]")
    for ax in (ax1, ax2, ax3):
        ax.grid(alpha=0.3)
    return fig


def plot_modes(res: ModalResult, count: int = 6) -> Figure:
    """Lateral, axial and torsional components of the first modes at the first speed."""
    from bhadyn.model import DOF_PER_NODE, TZ, UX, UY, UZ

    fig = _figure(figsize=(9, 6), layout="constrained")
    ax = fig.subplots(1, 1)
    system = res.system
    rpm = res.rpms[0]
    modes = res.at(rpm)[:count]
    s = system.mesh.s
    free = system.free
    for i, mode in enumerate(modes):
        full = np.zeros(system.n_dof, dtype=complex)
        full[free] = mode.shape
        comp = {
            "lateral": np.abs(full[DOF_PER_NODE * np.arange(s.size) + UX])
            + np.abs(full[DOF_PER_NODE * np.arange(s.size) + UY]),
            "axial": np.abs(full[DOF_PER_NODE * np.arange(s.size) + UZ]),
            "torsional": np.abs(full[DOF_PER_NODE * np.arange(s.size) + TZ]),
        }[mode.type]
        # Use the real part with a consistent sign for lateral modes when available.
        shape = np.real(
            full[
                DOF_PER_NODE * np.arange(s.size)
                + (UX if mode.type == "lateral" else UZ if mode.type == "axial" else TZ)
            ]
        )
        if np.max(np.abs(shape)) < 0.3 * np.max(comp):
            shape = comp
        shape = shape / (np.max(np.abs(shape)) or 1.0)
        whirl = f", {mode.whirl}" if mode.whirl else ""
        ax.plot(
            s, shape + 2.2 * i, lw=1.5, label=f"{mode.frequency_hz:.3f} Hz ({mode.type}{whirl})"
        )
        ax.axhline(2.2 * i, color="0.85", lw=0.8)
    ax.set_xlabel("distance from the bit s [m]")
    ax.set_yticks([])
    ax.set_title(f"mode shapes at {rpm:g} r/min ({'with' if res.wall else 'without'} the wall)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return fig


def plot_campbell(res: ModalResult, harmonics: tuple[int, ...] = (1,)) -> Figure:
    """Campbell diagram: whirl frequencies against rotary speed, with k × rotation lines."""
    fig = _figure(figsize=(7, 5), layout="constrained")
    ax = fig.subplots(1, 1)
    style = {"forward": ("C0", "^", "forward whirl"), "backward": ("C1", "v", "backward whirl")}
    seen: set[str] = set()
    for m in res.modes:
        key = m.whirl or "none"
        color, marker, label = style.get(key, ("0.4", "o", f"{m.type}"))
        lab = label if label not in seen else None
        seen.add(label)
        ax.plot(m.rpm, m.frequency_hz, marker, color=color, ms=4, label=lab)
    rpm = np.linspace(0, max(max(res.rpms), 1.0), 50)
    for k in harmonics:
        ax.plot(rpm, k * rpm / 60, "k--", lw=0.8, label=f"{k}× rotation")
    for c in res.critical_speeds_rpm:
        if c <= rpm[-1]:
            ax.axvline(c, color="C3", lw=0.6, alpha=0.6)
    ax.set_xlabel("rotary speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Campbell diagram")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _clearance_circle(ax: Any, c_mm: float) -> None:
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(c_mm * np.cos(th), c_mm * np.sin(th), "k-", lw=1)
    ax.plot(0, 0, "k+", ms=6)
    ax.set_aspect("equal")
    lim = 1.1 * c_mm
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)


def plot_trajectory_panel(
    ax: Any,
    t: Any,
    x: Any,
    y: Any,
    c_mm: float,
    t0: float,
    title: str,
    *,
    whole_run: bool = False,
) -> None:
    """One trajectory panel: the centre's path from ``t0`` s (the steady window) inside the
    clearance circle; with ``whole_run`` also the whole run from rest (t = 0), faint in grey.

    When no sample lies at or after ``t0`` (a run too short for its steady window) nothing but
    the grey whole run is drawn."""
    keep = t >= t0
    _clearance_circle(ax, c_mm)
    if whole_run:
        ax.plot(x * 1e3, y * 1e3, "-", color="0.6", lw=0.5, alpha=0.6)
    ax.plot(x[keep] * 1e3, y[keep] * 1e3, "C0-", lw=0.7)
    if np.any(keep):
        ax.plot(x[keep][-1] * 1e3, y[keep][-1] * 1e3, "C3o", ms=3)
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
    sol: Any, summary: dict[str, Any] | None = None, *, whole_run: bool = True
) -> Figure:
    """One panel per measuring position: the centre's path inside the clearance circle, seen
    from the surface looking downhole (docs/model.md, conventions), over the steady window (after
    the start-up
    transient; see :mod:`bhadyn.analysis.summary`), with the whole run from rest faint in grey
    unless
    ``whole_run`` is False. The titles give the steady ranges (and the whole run's)."""
    from bhadyn.analysis import windows

    positions = list(sol.model.numerics.measuring_positions)
    n = max(len(positions), 1)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig = _figure(figsize=(3.3 * cols, 3.6 * rows + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    window = (summary or {}).get("window") or windows(sol)
    t0 = window["steady"]["start_s"]
    per = {p["s_m"]: p for p in (summary or {}).get("positions", [])}
    for ax, s in zip(axes, positions, strict=False):
        t, x, y = sol.trajectory(float(s))
        node = int(np.argmin(np.abs(sol.s - s)))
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
            ax, t, x, y, float(sol.clearance[node]) * 1e3, t0, title, whole_run=whole_run
        )
    for ax in axes[len(positions) :]:
        ax.set_visible(False)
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


def plot_timeseries(sol: Any) -> Figure:
    """x(t) and y(t) at each measuring position (mm), from rest (t = 0) to the end of the run;
    the discarded start-up transient (before the steady window) is shaded."""
    from bhadyn.analysis import windows

    positions = list(sol.model.numerics.measuring_positions)
    fig = _figure(figsize=(10, 5.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for i, s in enumerate(positions):
        t, x, y = sol.trajectory(float(s))
        ax1.plot(t, x * 1e3, f"C{i}-", lw=0.8, label=f"{s:g} m")
        ax2.plot(t, y * 1e3, f"C{i}-", lw=0.8)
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
