"""Summaries of a transient run at the measuring positions (the numbers of ``summary.json``).

Every position is measured over two windows, both stated in ``summary.json["window"]``:

* the **steady window**, from the end of the start-up transient to the end of the run. The
  transient is the ramp plus ``window.transient_revolutions`` revolutions (docs/model.md,
  measurements):
  ``start_s = operation.ramp_time + window.transient_revolutions * 60 / operation.rpm``. Its
  metrics are the position's top-level keys (``x_range_mm``, ``state``, ...).
* the **whole run**, from rest (t = 0, the static equilibrium the run starts from) to the end;
  its metrics are the position's ``whole_run`` table.

The steady window is never shrunk to fit a short run. When it would hold less than
:data:`MIN_STEADY_REVOLUTIONS` revolution (or fewer than
:data:`~bhadyn.analysis.metrics.MIN_SAMPLES`
output samples, or nothing at all), :func:`summarize` issues a :class:`bhadyn.BhadynWarning`,
reports the steady metrics as None and says why in ``window.steady.note``; the whole-run
metrics are still reported. ``bhadyn run`` refuses such a run before it starts
(:func:`steady_window_problem`, :func:`minimum_duration`).

Ranges are peak-to-peak in mm; other values SI unless the key names a unit.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.analysis.classify import classify
from bhadyn.analysis.metrics import MIN_SAMPLES, trajectory_metrics
from bhadyn.solve import RunRecord

if TYPE_CHECKING:
    from bhadyn.model import BHAModel
    from bhadyn.solve import Recorded

__all__ = [
    "MIN_STEADY_REVOLUTIONS",
    "POSITION_METRICS",
    "minimum_duration",
    "position_summary",
    "run_problems",
    "steady_start",
    "steady_window_problem",
    "summarize",
    "transient_time",
    "windows",
]

MIN_STEADY_REVOLUTIONS = 1.0
"""Fewest string revolutions the steady window must hold for its metrics to be reported."""

_REL_TOL = 1e-9
"""Relative slack of the window tests: a run of exactly the minimum duration passes."""

POSITION_METRICS = (
    "x_range_mm",
    "y_range_mm",
    "x_mean_mm",
    "y_mean_mm",
    "contact_fraction",
    "mean_angle_deg",
    "whirl",
    "state",
    "measures",
)
"""Keys of one window's metrics at a position (None where the window gives no metrics)."""


def steady_start(model: BHAModel) -> float:
    """Start of the steady window, s from rest: the ramp plus the transient revolutions.

    ``operation.ramp_time + window.transient_revolutions * 60 / operation.rpm`` (just the ramp
    when the string does not turn). Never capped by the run's duration.
    """
    rpm = model.operation.rpm
    start = float(model.operation.ramp_time)
    if rpm > 0:
        start += model.window.transient_revolutions * 60.0 / rpm
    return start


def transient_time(sol: Recorded) -> float:
    """Time discarded from the start of a run, s: :func:`steady_start` of its model.

    Not capped: for a run shorter than this the steady window is empty (see
    :func:`steady_window_problem`)."""
    return steady_start(sol.model)


def minimum_duration(model: BHAModel) -> float:
    """Shortest run, s, whose steady window holds :data:`MIN_STEADY_REVOLUTIONS` revolution.

    ``ramp + (transient_revolutions + 1) * 60 / rpm``; for a string that does not turn, the
    ramp (the run must last longer than that).
    """
    rpm = model.operation.rpm
    if rpm <= 0:
        return steady_start(model)
    return steady_start(model) + MIN_STEADY_REVOLUTIONS * 60.0 / rpm


def _explain_start(model: BHAModel) -> str:
    rpm = model.operation.rpm
    ramp = f"operation.ramp_time {model.operation.ramp_time:g} s"
    if rpm <= 0:
        return ramp
    n = model.window.transient_revolutions
    return f"{ramp} + window.transient_revolutions {n:g} × {60.0 / rpm:.4g} s at {rpm:g} r/min"


def steady_window_problem(model: BHAModel, t_end: float, samples: int | None = None) -> str | None:
    """Why a run ending at ``t_end`` s has no usable steady window, or None if it has one.

    Parameters
    ----------
    model : the run's model (its ramp, transient revolutions and rotary speed)
    t_end : end of the run, s from rest
    samples : output samples in the steady window, if known; fewer than
        :data:`~bhadyn.analysis.metrics.MIN_SAMPLES` is a problem too
    """
    start = steady_start(model)
    rpm = model.operation.rpm
    span = t_end - start
    where = f"the steady window starts at t = {start:.4g} s ({_explain_start(model)})"
    if span <= _REL_TOL * max(abs(start), 1.0):
        return (
            f"{where}, at or after the end of the run at t = {t_end:.4g} s: the discarded "
            "transient is not shorter than the run"
        )
    if rpm > 0:
        revs = span * rpm / 60.0
        if revs < MIN_STEADY_REVOLUTIONS * (1.0 - 1e-6):
            return (
                f"{where} and would hold {revs:.3g} revolution(s) to the end of the run at "
                f"t = {t_end:.4g} s; at least {MIN_STEADY_REVOLUTIONS:g} is needed, i.e. a run "
                f"of at least {minimum_duration(model):.4g} s"
            )
    if samples is not None and samples < MIN_SAMPLES:
        return (
            f"{where} and holds only {samples} output sample(s) to the end of the run at "
            f"t = {t_end:.4g} s; at least {MIN_SAMPLES} are needed (lower "
            "solver.output_interval or run longer)"
        )
    return None


def run_problems(model: BHAModel, t_end: float) -> list[tuple[str, Any, str]]:
    """Why a run of ``model`` for ``t_end`` s would not give a summary, before it starts: each
    problem as (field or option, value, what is allowed); empty when the run is fine.

    A run needs a finite duration > 0 s, at least one measuring position, an output interval
    (s) no longer than the run and a steady window that holds one revolution and
    :data:`~bhadyn.analysis.metrics.MIN_SAMPLES` output samples
    (:func:`steady_window_problem`; its problem is named ``window``).
    """
    if not math.isfinite(t_end) or t_end <= 0:
        return [("duration", t_end, "allowed: a finite simulated time > 0 s")]
    out: list[tuple[str, Any, str]] = []
    if not model.numerics.measuring_positions:
        out.append(
            (
                "numerics.measuring_positions",
                [],
                "a run needs at least one measuring position to measure; allowed: one or "
                f"more positions, 0 to {model.length:g} m from the bit",
            )
        )
    interval = model.solver.output_interval
    if interval > t_end:
        out.append(
            (
                "solver.output_interval",
                interval,
                f"longer than the run of {t_end:.4g} s, which would store no state but the "
                f"first and the last; allowed: at most {t_end / MIN_SAMPLES:.4g} s "
                f"({MIN_SAMPLES} samples)",
            )
        )
        return out
    span = t_end - steady_start(model)
    samples = int(span / interval) + 1 if span > 0 else 0
    problem = steady_window_problem(model, t_end, samples)
    if problem is not None:
        out.append(("window", None, problem))
    return out


def _samples_from(t: NDArray[np.float64], start: float) -> int:
    if t.size == 0:
        return 0
    return int(np.count_nonzero((t - t[0]) >= start))


def windows(sol: Recorded) -> dict[str, Any]:
    """The two windows of a run, as ``summary.json["window"]`` states them.

    ``steady``: ``start_s``, ``end_s``, ``duration_s``, ``revolutions``, ``samples``,
    ``transient_revolutions``, ``ramp_time_s``, ``measured`` (False when its metrics are
    absent) and ``note`` (why, or None). ``whole_run``: ``start_s`` (0, the rest state),
    ``end_s``, ``duration_s``, ``revolutions``, ``samples``.
    """
    model = sol.model
    rpm = model.operation.rpm
    t = np.asarray(sol.t, dtype=float)
    t0 = float(t[0]) if t.size else 0.0
    t_end = float(t[-1]) if t.size else 0.0
    start = steady_start(model)
    samples = _samples_from(t, start)
    note = steady_window_problem(model, t_end, samples)
    span = max(t_end - start, 0.0)
    return {
        "steady": {
            "start_s": start,
            "end_s": t_end,
            "duration_s": span,
            "revolutions": span * rpm / 60.0,
            "samples": samples,
            "transient_revolutions": float(model.window.transient_revolutions),
            "ramp_time_s": float(model.operation.ramp_time),
            "measured": note is None,
            "note": note,
        },
        "whole_run": {
            "start_s": t0,
            "end_s": t_end,
            "duration_s": t_end - t0,
            "revolutions": (t_end - t0) * rpm / 60.0,
            "samples": int(t.size),
        },
    }


def _absent() -> dict[str, Any]:
    return dict.fromkeys(POSITION_METRICS)


def _measure(
    t: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    *,
    clearance: float,
    rpm: float,
    transient: float,
    contact: NDArray[np.bool_],
) -> dict[str, Any]:
    metrics = trajectory_metrics(
        t, x, y, clearance=clearance, rpm=rpm, transient=transient, contact=contact
    )
    verdict = classify(metrics)
    d = metrics.to_dict()
    return {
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


def _well_formed(sol: Recorded) -> bool:
    """Whether the recorded fields have the shapes a summary reads: paths (n_out, n_pos) of a
    record, node fields (n_out, n_node, 6) of a solution."""
    if isinstance(sol, RunRecord):
        return np.ndim(sol.x) == 2
    return np.ndim(sol.u) == 3


def position_summary(
    sol: Recorded, s: float, window: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Metrics and motion state of the centre at ``s`` m from the bit, over both windows.

    The steady window's metrics are the top-level keys of :data:`POSITION_METRICS`, the whole
    run's the same keys in ``whole_run``; None where a window gives no metrics (an empty or too
    short steady window, no clearance, or fewer than ``MIN_SAMPLES`` samples in the run), and
    then ``note`` says why unless the steady window's own note does (``note`` is None
    otherwise).
    ``window`` is :func:`windows` of ``sol`` (computed when not given); this function does
    not warn, :func:`summarize` does. ``sol`` is a :class:`~bhadyn.solve.Solution` or the
    :class:`~bhadyn.solve.RunRecord` of a streamed run (``s`` one of its measuring
    positions): the same run gives the same numbers either way.
    """
    window = window if window is not None else windows(sol)
    out: dict[str, Any] = {"s_m": float(s), "clearance_mm": None}
    out.update(_absent())
    out["whole_run"] = _absent()
    out["note"] = None
    if sol.s.size == 0 or sol.t.size < MIN_SAMPLES or not _well_formed(sol):
        out["note"] = (
            f"the run stored {sol.t.size} output sample(s) (status {sol.status.name}); at "
            f"least {MIN_SAMPLES} are needed to measure"
        )
        return out
    track = sol.track(s)
    clearance = track.clearance
    out["clearance_mm"] = clearance * 1e3
    if clearance <= 0:
        out["note"] = (
            "no clearance at this position (a full-gauge section holds it on the wall): "
            "nothing moves to measure"
        )
        return out
    t, x, y = track.t, track.x, track.y
    rpm = max(sol.model.operation.rpm, 1e-9)
    contact = track.contact_force > 0
    t0 = float(t[0])
    out["whole_run"] = _measure(
        t, x, y, clearance=clearance, rpm=rpm, transient=0.0, contact=contact
    )
    steady = window["steady"]
    if steady["measured"]:
        transient = max(steady["start_s"] - t0, 0.0)
        out.update(
            _measure(t, x, y, clearance=clearance, rpm=rpm, transient=transient, contact=contact)
        )
    return out


def summarize(sol: Recorded) -> dict[str, Any]:
    """``summary.json``: per-position metrics over both windows, the windows, the run's facts.

    Warns (:class:`bhadyn.BhadynWarning`) when the steady window of a completed run is too
    short to measure; its metrics are then None and ``window.steady.note`` says why. A run that
    did not complete (failed, interrupted; ``status`` and ``message`` say how) gets the same
    note without the warning; ``time_reached_s`` is its last stored time (0 without output).
    """
    from bhadyn.errors import BhadynWarning
    from bhadyn.version import __version__

    stats = sol.stats
    window = windows(sol)
    note = window["steady"]["note"]
    if note is not None and sol.status.name == "SUCCESS":
        warnings.warn(
            f"{sol.model.name}: {note}. The steady-window metrics are reported as absent "
            "(None), the whole-run ones (from rest, t = 0) are still reported; run longer "
            "(solver.duration, solver.revolutions) or discard less "
            "(window.transient_revolutions, operation.ramp_time).",
            BhadynWarning,
            stacklevel=2,
        )
    positions = [
        position_summary(sol, float(p), window) for p in sol.model.numerics.measuring_positions
    ]
    steps = int(stats.get("steps", 0))
    return {
        "model": sol.model.name,
        "bhadyn_version": __version__,
        "status": sol.status.name,
        "message": sol.message,
        "time_reached_s": float(sol.t[-1]) if sol.t.size else 0.0,
        "rpm": sol.model.operation.rpm,
        "wob_N": sol.model.operation.wob,
        "friction": sol.model.wellbore.friction,
        "window": window,
        "transient_discarded_s": window["steady"]["start_s"],
        "positions": positions,
        "steps": steps,
        "rejected_steps": int(stats.get("rejected_steps", 0)),
        "newton_iterations": int(stats.get("newton_iterations", 0)),
        "newton_iterations_per_step": (
            float(stats.get("newton_iterations", 0)) / steps if steps else math.nan
        ),
        "wall_time_s": float(stats.get("wall_time_s", math.nan)),
        "simulated_time_s": float(stats.get("simulated_time_s", 0.0)),
    }
