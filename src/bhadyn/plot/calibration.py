"""The figure of a calibration (:func:`bhadyn.studies.calibrate`): computed against target
ranges. It needs only what :class:`CalibrationView` names, which
``bhadyn.studies.CalibrationResult`` provides (this room sits below the studies); nothing is
shown. Ranges are peak-to-peak in mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

from bhadyn.plot.base import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["CalibrationView", "plot_calibration"]


class NamedView(Protocol):
    """Anything with a name (a calibration's target table)."""

    @property
    def name(self) -> str:
        """The name."""


class CalibrationView(Protocol):
    """What the calibration figure reads of a finished calibration."""

    @property
    def target(self) -> NamedView:
        """The target table fitted to."""

    @property
    def rows(self) -> list[dict[str, Any]]:
        """One record per target row, as in ``residuals.csv``: ``position_m``,
        ``window_fitted``, ``{x,y}_target_mm`` and ``{x,y}_{window}_mm`` per window."""

    @property
    def mean_abs_relative_error(self) -> dict[str, float]:
        """Mean |relative error| of X and Y per window (a fraction)."""


def plot_calibration(result: CalibrationView) -> Figure:
    """Computed against target X and Y ranges (peak-to-peak, mm), one marker per row of the
    target in its fitted window (and a cross in the whole run from rest), with a ±15 % band
    around equality; the title gives the mean |relative error| per window."""
    fig = new_figure(figsize=(9, 4.2), layout="constrained")
    for ax, k in zip(fig.subplots(1, 2), ("x", "y"), strict=True):
        tgt = [r[f"{k}_target_mm"] for r in result.rows]
        comp = [r[f"{k}_{r['window_fitted']}_mm"] for r in result.rows]
        whole = [r[f"{k}_whole_run_mm"] for r in result.rows]
        top = max([*tgt, *(c for c in comp if c is not None), 1e-3]) * 1.15
        ax.plot([0, top], [0, top], color="0.6", lw=1)
        ax.fill_between([0, top], [0, 0.85 * top], [0, 1.15 * top], color="0.92", label="±15 %")
        ax.scatter(tgt, comp, color="C0", zorder=3, label="fitted window")
        ax.scatter(tgt, whole, color="C1", marker="x", zorder=3, label="whole run from rest")
        for r, t, c in zip(result.rows, tgt, comp, strict=True):
            ax.annotate(
                f"{r['position_m']:g} m",
                (t, c),
                fontsize=7,
                xytext=(3, 3),
                textcoords="offset points",
            )
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_xlabel(f"target {k.upper()} range, mm")
        ax.set_ylabel(f"computed {k.upper()} range, mm")
        ax.set_aspect("equal")
        ax.legend(fontsize=8, loc="upper left")
    err = result.mean_abs_relative_error
    fig.suptitle(
        f"calibration on {result.target.name}: mean |relative error| "
        + ", ".join(f"{w} {100 * v:.1f} %" for w, v in err.items())
    )
    return fig
