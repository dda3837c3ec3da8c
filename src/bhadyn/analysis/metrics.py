"""Metrics of a measured or simulated lateral trajectory of the BHA centre.

Conventions (docs/model.md, conventions): the cross-section is seen **from the surface looking
downhole**, x to the
right, y up (the high side); the wellbore centre is (0, 0) and the clearance circle has radius
:math:`c = (D_{hole} - OD)/2`. The string turns **clockwise** in that view. A position is also
written as the complex number :math:`z = x + i y`, so a clockwise orbit has a *negative*
frequency: forward whirl (same sense as the string) lives at negative frequencies of the
two-sided spectrum of :math:`z`, backward whirl at positive ones.

Angles along the wall are measured from the **bottom of the hole**, positive toward the
right-hand side: :math:`\\varphi = \\operatorname{atan2}(x, -y)`, so the bottom is 0°, the right
wall +90°, the top ±180° and the left wall −90°.

All inputs and stored values are SI (s, m, Hz) except ``rpm`` (revolutions per minute, as its
name says) and the fields whose names end in ``_mm`` (millimetres) or ``_deg`` (degrees).
Nothing here prints, plots or touches files: a measured record is read by
:func:`bhadyn.io.read_trajectory_csv`.

The spectral measures are computed in :mod:`bhadyn.analysis.spectrum`, the self-crossings (and
why they are counted per cycle) in :mod:`bhadyn.analysis.crossings`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bhadyn.analysis.crossings import (
    CROSSING_MAX_WINDOW_REVS,
    CROSSING_MIN_WINDOW_REVS,
    crossings_per_cycle,
)
from bhadyn.analysis.spectrum import spectrum_measures
from bhadyn.jsonable import json_ready

__all__ = [
    "AMPLITUDE_PERCENTILES",
    "MIN_SAMPLES",
    "TrajectoryMetrics",
    "trajectory_metrics",
]

FloatArray = NDArray[np.float64]

MIN_SAMPLES = 16
"""Fewest samples left after the transient: fewer give no meaningful spectrum or statistics."""

AMPLITUDE_PERCENTILES = (1.0, 99.0)
"""Percentiles (%) whose spread defines the robust amplitude ``amplitude_over_c``. The plain
peak-to-peak range grows with the number of samples when there is noise (the extreme of n
Gaussian samples grows like sqrt(2 ln n)), which would make a classifier depend on the
sampling rate; the 1-99 % spread of a sinusoid is 99.95 % of its peak-to-peak range."""


@dataclass(frozen=True)
class TrajectoryMetrics:
    """Measures of one trajectory of the BHA centre, after the start-up transient is discarded.

    Attributes
    ----------
    x_range_mm, y_range_mm
        Peak-to-peak ranges of x and y, mm (the "lateral displacement" of docs/model.md,
        measurements).
    x_mean_mm, y_mean_mm
        Mean position, mm.
    amplitude_over_c
        Robust amplitude: the larger of the 1st-99th percentile spreads of x and of y, divided
        by the clearance (dimensionless). Equal to the peak-to-peak range for a clean
        sinusoid, but not inflated by noise spikes or by a higher sampling rate.
    r_mean_over_c, r_max_over_c, r_std_over_c
        Mean, maximum and standard deviation of the radial position r = |z|, divided by the
        clearance (dimensionless; 1 is the wall).
    contact_fraction
        Fraction of samples in contact with the wall (0 to 1).
    arc_span_deg
        Angular span along the wall of the samples in contact, degrees (0 to 360): 360° less the
        largest angular gap between them, so a swing across the bottom is not counted as
        360°. 0 when fewer than two samples are in contact.
    angular_span_deg
        The same span for all samples, seen from the wellbore centre, degrees: near 360 for an
        orbit around the centre.
    mean_angle_deg
        Angle of the mean position from the bottom of the hole, positive toward the right,
        degrees in (-180, 180]: atan2(x_mean, -y_mean), which is the circular mean of the sample
        angles weighted by radius.
    whirl_frequency_hz
        Frequency of the dominant peak of the two-sided spectrum of z - mean, Hz (>= 0; NaN if
        there is no motion).
    whirl_direction
        ``"forward"`` (clockwise, with the string), ``"backward"`` or ``"none"`` (no motion, or
        the mirrored peak is comparable: a back-and-forth oscillation).
    forward_backward_ratio
        Spectral energy at forward (negative, clockwise) frequencies over energy at backward
        (positive) frequencies (dimensionless; 1 for a back-and-forth oscillation, inf or NaN
        when a side is empty).
    self_crossings_per_rev
        Self-crossings of the smoothed path per string revolution (see
        :mod:`bhadyn.analysis.crossings`).
    self_crossings_per_cycle
        Self-crossings per counting window of ``cycle_revs`` revolutions: about 1 for a
        figure-of-eight traced once per cycle, 0 for a circle or a swing along an arc.
    cycle_revs
        Length of the counting window (the period of the fundamental, clipped), revolutions.
    revolutions
        String revolutions analysed (duration x rpm / 60).
    duration_s
        Duration analysed, s.
    samples
        Number of samples analysed.
    clearance
        Clearance radius c, m.
    rpm
        Rotary speed, revolutions per minute.
    """

    x_range_mm: float
    y_range_mm: float
    x_mean_mm: float
    y_mean_mm: float
    amplitude_over_c: float
    r_mean_over_c: float
    r_max_over_c: float
    r_std_over_c: float
    contact_fraction: float
    arc_span_deg: float
    angular_span_deg: float
    mean_angle_deg: float
    whirl_frequency_hz: float
    whirl_direction: str
    forward_backward_ratio: float
    self_crossings_per_rev: float
    self_crossings_per_cycle: float
    cycle_revs: float
    revolutions: float
    duration_s: float
    samples: int
    clearance: float
    rpm: float

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-safe values: floats, an int and a str; NaN and infinities become None.

        Returns
        -------
        dict
            Field name to value, units as in the class docstring.
        """
        out: dict[str, Any] = json_ready(asdict(self))
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrajectoryMetrics:
        """The measures back from :meth:`to_dict`'s values (as in ``summary.json``): a
        missing value or None becomes NaN (no direction, no samples).

        >>> m = TrajectoryMetrics.from_dict({"contact_fraction": 0.5, "samples": 10})
        >>> m.contact_fraction, m.samples, m.whirl_direction, math.isnan(m.rpm)
        (0.5, 10, 'none', True)
        """
        values: dict[str, Any] = {}
        for f in fields(cls):
            v = data.get(f.name)
            if f.name == "whirl_direction":
                values[f.name] = str(v or "none")
            elif f.name == "samples":
                values[f.name] = int(v or 0)
            else:
                values[f.name] = math.nan if v is None else float(v)
        return cls(**values)


def trajectory_metrics(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    *,
    clearance: float,
    rpm: float,
    transient: float = 0.0,
    contact: ArrayLike | None = None,
    contact_tol: float = 0.02,
) -> TrajectoryMetrics:
    """Compute the measures of a centre trajectory x(t), y(t).

    Parameters
    ----------
    t
        Sample times, shape (n,), s, strictly increasing (the sampling may be non-uniform).
    x, y
        Centre position, shape (n,), m, in the convention of the module docstring.
    clearance
        Clearance radius c = (D_hole - OD)/2, m, > 0.
    rpm
        Rotary speed of the string, revolutions per minute, > 0.
    transient
        Time discarded from the start of the record, s (samples with t - t[0] < transient
        are dropped).
    contact
        Optional contact flags, shape (n,), boolean (or 0/1), e.g. from a simulation's contact
        force. When absent a sample is in contact when r >= c (1 - contact_tol).
    contact_tol
        Relative tolerance of the geometric contact test, dimensionless, in [0, 1).

    Returns
    -------
    TrajectoryMetrics
        The measures, units as documented on the class.

    Raises
    ------
    ValueError
        On arrays of different shapes or not one-dimensional, non-finite values, times that do
        not strictly increase, fewer than ``MIN_SAMPLES`` samples after the transient, or a
        non-positive clearance or rotary speed.

    Notes
    -----
    The spectrum is taken on a uniform grid (linear interpolation of a non-uniform record)
    with a Hann window, after subtracting the window-weighted mean so that the DC bin is empty.
    The dominant frequency is refined between bins by Gaussian (log-parabolic) interpolation.

    Examples
    --------
    A clockwise (forward) orbit on the wall at the rotary frequency:

    >>> import numpy as np
    >>> c, rpm = 1.5e-3, 100.0
    >>> t = np.arange(0.0, 6.0, 1e-3)
    >>> w = 2 * np.pi * rpm / 60
    >>> m = trajectory_metrics(t, c * np.cos(w * t), -c * np.sin(w * t), clearance=c, rpm=rpm)
    >>> m.whirl_direction, round(m.whirl_frequency_hz, 2), round(m.x_range_mm, 2)
    ('forward', 1.67, 3.0)
    """
    t_arr, x_arr, y_arr = _as_series(t, x, y)
    clearance = _positive("clearance", clearance, "m")
    rpm = _positive("rpm", rpm, "rev/min")
    transient = float(transient)
    if not math.isfinite(transient) or transient < 0.0:
        raise ValueError(f"transient must be a finite time >= 0 s, got {transient!r}")
    contact_tol = float(contact_tol)
    if not 0.0 <= contact_tol < 1.0:
        raise ValueError(f"contact_tol must lie in [0, 1), got {contact_tol!r}")
    flags = None if contact is None else _as_flags(contact, t_arr.shape)

    keep = (t_arr - t_arr[0]) >= transient
    n = int(np.count_nonzero(keep))
    if n < MIN_SAMPLES:
        raise ValueError(
            f"only {n} samples remain after discarding a transient of {transient} s from a "
            f"record of {t_arr[-1] - t_arr[0]:.6g} s; at least {MIN_SAMPLES} are needed"
        )
    t_arr, x_arr, y_arr = t_arr[keep], x_arr[keep], y_arr[keep]
    duration = float(t_arr[-1] - t_arr[0])
    f_rot = rpm / 60.0
    revolutions = duration * f_rot

    r = np.hypot(x_arr, y_arr)
    in_contact = r >= clearance * (1.0 - contact_tol) if flags is None else flags[keep]
    phi = np.arctan2(x_arr, -y_arr)  # from the bottom, positive to the right
    x_mean, y_mean = float(np.mean(x_arr)), float(np.mean(y_arr))
    lo, hi = AMPLITUDE_PERCENTILES
    spread = max(
        float(np.percentile(x_arr, hi) - np.percentile(x_arr, lo)),
        float(np.percentile(y_arr, hi) - np.percentile(y_arr, lo)),
    )

    # Uniform grid for the spectrum and the crossing count (same number of samples).
    t_u = np.linspace(t_arr[0], t_arr[-1], n)
    z_u = np.interp(t_u, t_arr, x_arr) + 1j * np.interp(t_u, t_arr, y_arr)
    dt_u = duration / (n - 1)
    frequency, direction, fb_ratio, fundamental = spectrum_measures(z_u, dt_u)

    cycle_revs = 1.0
    if math.isfinite(fundamental) and fundamental > 0.0:
        cycle_revs = min(
            max(f_rot / fundamental, CROSSING_MIN_WINDOW_REVS), CROSSING_MAX_WINDOW_REVS
        )
    per_cycle, cycle_revs = crossings_per_cycle(
        z_u, dt_u, f_rot=f_rot, cycle_revs=cycle_revs, clearance=clearance
    )

    return TrajectoryMetrics(
        x_range_mm=float(np.ptp(x_arr)) * 1e3,
        y_range_mm=float(np.ptp(y_arr)) * 1e3,
        x_mean_mm=x_mean * 1e3,
        y_mean_mm=y_mean * 1e3,
        amplitude_over_c=spread / clearance,
        r_mean_over_c=float(np.mean(r)) / clearance,
        r_max_over_c=float(np.max(r)) / clearance,
        r_std_over_c=float(np.std(r)) / clearance,
        contact_fraction=float(np.mean(in_contact)),
        arc_span_deg=math.degrees(_angular_span(phi[in_contact])),
        angular_span_deg=math.degrees(_angular_span(phi)),
        mean_angle_deg=math.degrees(math.atan2(x_mean, 0.0 - y_mean)),  # not -0.0: 180°
        whirl_frequency_hz=frequency,
        whirl_direction=direction,
        forward_backward_ratio=fb_ratio,
        self_crossings_per_rev=per_cycle / cycle_revs,
        self_crossings_per_cycle=per_cycle,
        cycle_revs=cycle_revs,
        revolutions=revolutions,
        duration_s=duration,
        samples=n,
        clearance=clearance,
        rpm=rpm,
    )


def _as_series(t: ArrayLike, x: ArrayLike, y: ArrayLike) -> tuple[FloatArray, ...]:
    arrays = []
    for name, value in (("t", t), ("x", x), ("y", y)):
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be an array of numbers ({exc})") from None
        if arr.ndim != 1:
            raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
        arrays.append(arr)
    t_arr, x_arr, y_arr = arrays
    if not t_arr.shape == x_arr.shape == y_arr.shape:
        raise ValueError(
            f"t, x and y must have the same shape, got {t_arr.shape}, {x_arr.shape}, {y_arr.shape}"
        )
    if t_arr.size < 2:
        raise ValueError(f"need at least {MIN_SAMPLES} samples, got {t_arr.size}")
    for name, arr in (("t", t_arr), ("x", x_arr), ("y", y_arr)):
        bad = ~np.isfinite(arr)
        if bad.any():
            raise ValueError(
                f"{name} has {int(bad.sum())} non-finite values (NaN or inf), first at index "
                f"{int(np.argmax(bad))}"
            )
    steps = np.diff(t_arr)
    if np.any(steps <= 0.0):
        k = int(np.argmax(steps <= 0.0))
        raise ValueError(
            f"t must be strictly increasing; t[{k + 1}] = {t_arr[k + 1]!r} follows "
            f"t[{k}] = {t_arr[k]!r}"
        )
    return t_arr, x_arr, y_arr


def _positive(name: str, value: float, unit: str) -> float:
    number = float(value)
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return number


def _as_flags(contact: ArrayLike, shape: tuple[int, ...]) -> NDArray[np.bool_]:
    arr = np.asarray(contact)
    if arr.shape != shape:
        raise ValueError(f"contact must have the shape of t, {shape}, got {arr.shape}")
    if arr.dtype != np.bool_:
        if not np.all(np.isin(arr, (0, 1))):
            raise ValueError("contact must be boolean (or 0/1) flags, one per sample")
        arr = arr.astype(bool)
    return arr


def _angular_span(phi: FloatArray) -> float:
    """Span of angles on the circle, rad: 2 pi less the largest gap between sorted angles."""
    if phi.size < 2:
        return 0.0
    a = np.sort(np.mod(phi, 2.0 * np.pi))
    gaps = np.diff(a)
    wrap = 2.0 * np.pi - (a[-1] - a[0])
    largest = max(float(gaps.max()), float(wrap))
    return 2.0 * np.pi - largest
