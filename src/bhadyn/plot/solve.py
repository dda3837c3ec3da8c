"""Figures of the solvers' results: the static equilibrium, mode shapes and the Campbell
diagram. Each function returns a matplotlib ``Figure``; nothing is shown. Positions from the
bit in m, lateral displacements in mm, frequencies in Hz, rotary speeds in r/min.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from bhadyn.model import DOF_PER_NODE, TZ, UX, UY, UZ
from bhadyn.plot.base import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from bhadyn.solve import ModalResult, StaticResult

__all__ = ["plot_campbell", "plot_modes", "plot_static"]


def plot_static(res: StaticResult) -> Figure:
    """Deflected shape (mm) with the wall and the contact intervals along the string (m from
    the bit); the side force per length (N/m) below."""
    fig = new_figure(figsize=(9, 6.5), layout="constrained")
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
    """Shapes of the first ``count`` modes (normalised, along the string in m from the bit) at
    the first rotary speed of ``res``, each labelled with its frequency (Hz) and type."""
    fig = new_figure(figsize=(9, 6), layout="constrained")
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
    """Campbell diagram: whirl frequencies (Hz) against rotary speed (r/min), with the
    ``k`` × rotation lines of ``harmonics`` and the critical speeds."""
    fig = new_figure(figsize=(7, 5), layout="constrained")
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
