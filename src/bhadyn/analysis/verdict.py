"""The verdict on one trajectory: its motion state, the reasons and the measures behind them.

What ``bhadyn classify`` reports, for a measured record (t, x, y) or for the centre of a run at
a position along the string. Unlike :func:`bhadyn.analysis.summary.position_summary` (the
numbers of ``summary.json``, absent where a window gives none), these functions measure one
window and raise :class:`ValueError` when it cannot be measured.

Units as in :mod:`bhadyn.analysis.metrics`: times in s, positions in m, ``rpm`` in revolutions
per minute.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from numpy.typing import ArrayLike

from bhadyn.analysis.classify import DEFAULT_THRESHOLDS, Classification, Thresholds, classify
from bhadyn.analysis.metrics import TrajectoryMetrics, trajectory_metrics
from bhadyn.analysis.summary import transient_time
from bhadyn.model import nearest_node
from bhadyn.solve import Solution

__all__ = ["Verdict", "classify_trajectory", "position_verdict", "trajectory_verdict"]


@dataclass(frozen=True)
class Verdict:
    """The motion state of one trajectory and the evidence for it.

    Attributes
    ----------
    s_m
        Position along the string, m from the bit; None for a record not taken from a run.
    metrics
        The trajectory's measures (units as on :class:`TrajectoryMetrics`).
    classification
        The motion state, the measures its criteria read and the reasons.
    """

    s_m: float | None
    metrics: TrajectoryMetrics
    classification: Classification

    def to_dict(self) -> dict[str, Any]:
        """``{"s_m": m or None, "state": str, "reasons": [str, ...], "measures": {...}}``; the
        measures are :meth:`TrajectoryMetrics.to_dict` (NaN and infinities become None)."""
        return {
            "s_m": self.s_m,
            "state": str(self.classification.state),
            "reasons": list(self.classification.reasons),
            "measures": self.metrics.to_dict(),
        }


def trajectory_verdict(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    *,
    clearance: float,
    rpm: float,
    transient: float = 0.0,
    contact: ArrayLike | None = None,
    s_m: float | None = None,
    contact_tol: float = 0.02,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> Verdict:
    """Measure and classify a trajectory x(t), y(t).

    Parameters
    ----------
    t, x, y
        Times (s) and centre positions (m), shape (n,); see
        :func:`bhadyn.analysis.metrics.trajectory_metrics`.
    clearance
        Clearance radius (D_hole - OD)/2, m.
    rpm
        Rotary speed, revolutions per minute.
    transient
        Time discarded from the start of the record, s.
    contact
        Optional contact flags, shape (n,).
    s_m
        Position the record was taken at, m from the bit, if any (reported as is).
    contact_tol
        Relative tolerance of the geometric contact test.
    thresholds
        The criteria's thresholds.

    Raises
    ------
    ValueError
        On invalid input, as :func:`bhadyn.analysis.metrics.trajectory_metrics`.
    """
    metrics = trajectory_metrics(
        t,
        x,
        y,
        clearance=clearance,
        rpm=rpm,
        transient=transient,
        contact=contact,
        contact_tol=contact_tol,
    )
    return Verdict(s_m, metrics, classify(metrics, thresholds=thresholds))


def classify_trajectory(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    *,
    clearance: float,
    rpm: float,
    transient: float = 0.0,
    contact: ArrayLike | None = None,
    contact_tol: float = 0.02,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> Classification:
    """Measure and classify a trajectory in one call: the :class:`Classification` of
    :func:`trajectory_verdict` (same parameters, SI: s, m, r/min)."""
    return trajectory_verdict(
        t,
        x,
        y,
        clearance=clearance,
        rpm=rpm,
        transient=transient,
        contact=contact,
        contact_tol=contact_tol,
        thresholds=thresholds,
    ).classification


def position_verdict(sol: Solution, s: float, *, transient: float | None = None) -> Verdict:
    """Measure and classify the centre of a run at ``s`` m from the bit.

    The clearance and the contact flags are those of the node nearest ``s``; the rotary speed
    is the model's (``operation.rpm``, r/min).

    Parameters
    ----------
    sol
        A run's :class:`~bhadyn.solve.Solution` (e.g. loaded back from ``result.nc``).
    s
        Position along the string, m from the bit, in [0, length].
    transient
        Time discarded from the start of the run, s; default :func:`transient_time` of ``sol``
        (the start of its steady window).

    Raises
    ------
    ValueError
        When ``s`` lies outside the string, or the window cannot be measured (no clearance at
        the node, fewer than ``MIN_SAMPLES`` samples after the transient, ...), as
        :func:`bhadyn.analysis.metrics.trajectory_metrics`.
    """
    length = float(sol.s[-1])
    if not 0 <= s <= length:
        raise ValueError(f"position {s} m is outside the string (0 to {length:g} m)")
    t, x, y = sol.trajectory(s)
    node = nearest_node(sol.s, s)
    return trajectory_verdict(
        t,
        x,
        y,
        clearance=float(sol.clearance[node]),
        rpm=sol.model.operation.rpm,
        transient=transient_time(sol) if transient is None else transient,
        contact=sol.contact_force[:, node] > 0,
        s_m=s,
    )
