"""Summaries of a transient run at the measuring positions (the numbers of ``summary.json``).

The start-up transient discarded before measuring is the ramp plus
``solver.transient_revolutions`` revolutions (SPEC §5), but never more than half the run.
Ranges are peak-to-peak in mm; other values SI unless the key names a unit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .classify import classify
from .metrics import trajectory_metrics

__all__ = ["transient_time", "position_summary", "summarize"]


def transient_time(sol: Any) -> float:
    """Time discarded from the start of a run, s."""
    model = sol.model
    rpm = model.operation.rpm
    t_end = float(sol.t[-1]) if sol.t.size else 0.0
    discard = model.operation.ramp_time
    if rpm > 0:
        discard += model.solver.transient_revolutions * 60.0 / rpm
    return min(discard, 0.5 * t_end)


def position_summary(sol: Any, s: float) -> dict[str, Any]:
    """Metrics and motion state of the centre at ``s`` m from the bit."""
    t, x, y = sol.trajectory(s)
    node = int(np.argmin(np.abs(sol.s - s)))
    clearance = float(sol.clearance[node])
    rpm = sol.model.operation.rpm
    contact = sol.contact_force[:, node] > 0
    out: dict[str, Any] = {"s_m": float(s), "clearance_mm": clearance * 1e3}
    if clearance <= 0 or t.size < 16:
        return out
    metrics = trajectory_metrics(
        t,
        x,
        y,
        clearance=clearance,
        rpm=max(rpm, 1e-9),
        transient=transient_time(sol),
        contact=contact,
    )
    verdict = classify(metrics)
    d = metrics.to_dict()
    out.update(
        {
            "x_range_mm": d["x_range_mm"],
            "y_range_mm": d["y_range_mm"],
            "x_mean_mm": d["x_mean_mm"],
            "y_mean_mm": d["y_mean_mm"],
            "contact_fraction": d["contact_fraction"],
            "mean_angle_deg": d["mean_angle_deg"],
            "whirl": {
                "frequency_hz": d["whirl_frequency_hz"],
                "direction": d["whirl_direction"],
                "forward_backward_ratio": d["forward_backward_ratio"],
            },
            "state": str(verdict.state),
            "measures": d,
        }
    )
    return out


def summarize(sol: Any) -> dict[str, Any]:
    """``summary.json``: per-position metrics and the run's facts."""
    from . import __version__

    stats = sol.stats
    positions = [position_summary(sol, float(p)) for p in sol.model.numerics.measuring_positions]
    steps = int(stats.get("steps", 0))
    return {
        "model": sol.model.name,
        "bhadyn_version": __version__,
        "status": sol.status.name,
        "message": sol.message,
        "rpm": sol.model.operation.rpm,
        "wob_N": sol.model.operation.wob,
        "friction": sol.model.wellbore.friction,
        "transient_discarded_s": transient_time(sol),
        "positions": positions,
        "steps": steps,
        "rejected_steps": int(stats.get("rejected_steps", 0)),
        "newton_iterations": int(stats.get("newton_iterations", 0)),
        "newton_iterations_per_step": (
            stats.get("newton_iterations", 0) / steps if steps else math.nan
        ),
        "wall_time_s": float(stats.get("wall_time_s", math.nan)),
        "simulated_time_s": float(stats.get("simulated_time_s", 0.0)),
    }
