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
Nothing here prints, plots or touches files except :func:`read_trajectory_csv`.

Self-crossings
--------------
The number of self-intersections of the *whole* polyline is not a usable measure: a periodic
path retraced :math:`k` times crosses itself about :math:`k^2` times (every pass of one branch
of a figure-of-eight crosses every pass of the other), so a count "per revolution" would grow
with the record length. The path is therefore cut into consecutive windows, each one *cycle*
long, and the crossings are counted inside each window. The cycle is the period of the
*fundamental*: the lowest frequency whose spectral power reaches
:data:`FUNDAMENTAL_MIN_POWER_FRACTION` of the dominant peak (so a figure-of-eight whose
vertical twice-per-cycle component dominates is still counted over its whole period), kept
between :data:`CROSSING_MIN_WINDOW_REVS` and :data:`CROSSING_MAX_WINDOW_REVS` revolutions.
Before counting, the path is low-pass filtered at :data:`CROSSING_CUTOFF_HARMONIC` times the
faster of the rotary and cycle frequencies (sensor noise otherwise makes a back-and-forth swing
cross its own return path at random), after resampling (by interval averages) to
:data:`CROSSING_POINTS_PER_CUTOFF` points per period of that cutoff, so the count does not
depend on the sampling rate. A crossing counts only when the two segments cross at an angle of
at least :data:`CROSSING_MIN_ANGLE_DEG` (retracing a path with noise gives near-parallel
crossings) and the loop it closes reaches at least :data:`CROSSING_MIN_LOOP_OVER_C` clearances
from the crossing point (noise makes tiny loops at the turning points of a swing). All segment
pairs of a window are tested at once (vectorised), so the cost is O(n m) for n resampled points
and m points per window.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import asdict, dataclass
from os import PathLike
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "TrajectoryMetrics",
    "read_trajectory_csv",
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

WHIRL_DIRECTION_MIN_RATIO = 2.0
"""The dominant spectral peak gives a whirl direction only when its power (three bins around it)
is at least this many times the power at the mirrored frequency; below that the motion is a
back-and-forth oscillation (equal peaks at +f and -f) and the direction is ``"none"``."""

FUNDAMENTAL_MIN_POWER_FRACTION = 0.1
"""A spectral peak (a local maximum) is a candidate fundamental when its power is at least this
fraction of the dominant peak's (a component of a third of the dominant amplitude still counts)."""

CROSSING_CUTOFF_HARMONIC = 4.0
"""Low-pass cutoff before counting self-crossings, in multiples of the faster of the rotary and
cycle frequencies. Four harmonics keep the shapes named in docs/model.md, motion states (a
figure-of-eight needs the
2nd) and remove sensor noise, which would otherwise make a swing cross its own return path at
random."""

CROSSING_FILTER_ORDER = 4
"""Order of the zero-phase Butterworth low-pass (applied forward and backward)."""

CROSSING_POINTS_PER_CUTOFF = 16
"""Points per period of the cutoff frequency of the resampled path whose crossings are counted
(64 per revolution in the common case): fixes the cost and makes the count independent of the
sampling rate. Coarser polygons of two passes along the same circle cross at the angle between
their chords (360°/points per orbit), which must stay below ``CROSSING_MIN_ANGLE_DEG``."""

CROSSING_MIN_WINDOW_REVS = 1.0 / 16.0
"""Shortest counting window, in revolutions (a fast whirl has a short cycle)."""

CROSSING_MAX_WINDOW_REVS = 4.0
"""Longest counting window, in revolutions (bounds the O(m^2) pair test per window, m <= 256)."""

CROSSING_MIN_ANGLE_DEG = 20.0
"""Smallest angle between two crossing segments for the crossing to count, in degrees. A retraced
path with noise crosses itself at near-zero angles; the node of a figure-of-eight with a height
to width ratio of 1:5 still crosses at about 44°."""

CROSSING_MIN_LOOP_OVER_C = 0.03
"""Smallest reach of the loop closed by a crossing (largest distance of the loop's points from
the crossing point), as a fraction of the clearance; smaller loops are noise at turning points."""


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
        Self-crossings of the smoothed path per string revolution (see the module docstring).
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
        return {key: _json_safe(value) for key, value in asdict(self).items()}


def _json_safe(value: Any) -> Any:
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    number = float(value)
    return number if math.isfinite(number) else None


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
    frequency, direction, fb_ratio, fundamental = _spectrum_measures(z_u, dt_u)

    cycle_revs = 1.0
    if math.isfinite(fundamental) and fundamental > 0.0:
        cycle_revs = min(
            max(f_rot / fundamental, CROSSING_MIN_WINDOW_REVS), CROSSING_MAX_WINDOW_REVS
        )
    per_cycle, cycle_revs = _crossings_per_cycle(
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
    largest = max(float(gaps.max()), wrap)
    return 2.0 * np.pi - largest


def _spectrum_measures(z: NDArray[np.complex128], dt: float) -> tuple[float, str, float, float]:
    """Dominant frequency (Hz), its direction, forward/backward energy ratio, fundamental (Hz)."""
    n = z.size
    window = np.hanning(n + 1)[:-1]  # periodic Hann: no zero at both ends of the record
    zc = z - np.sum(window * z) / np.sum(window)  # windowed DC bin exactly empty
    power = np.abs(np.fft.fft(window * zc)) ** 2
    freqs = np.fft.fftfreq(n, dt)
    usable = np.ones(n, dtype=bool)
    usable[0] = False
    if n % 2 == 0:
        usable[n // 2] = False  # the Nyquist bin has no sense of rotation
    forward = float(np.sum(power[usable & (freqs < 0.0)]))
    backward = float(np.sum(power[usable & (freqs > 0.0)]))
    total = forward + backward
    if not total > 0.0 or not math.isfinite(total):
        return math.nan, "none", math.nan, math.nan
    fb_ratio = forward / backward if backward > 0.0 else math.inf

    masked = np.where(usable, power, -1.0)
    k = int(np.argmax(masked))
    df = 1.0 / (n * dt)
    offset = 0.0
    left, right = (k - 1) % n, (k + 1) % n
    if usable[left] and usable[right] and power[left] > 0.0 and power[right] > 0.0:
        # Gaussian interpolation: exact for a Gaussian peak, good to a few % of a bin for Hann.
        la, lb, lc = np.log(power[left]), np.log(power[k]), np.log(power[right])
        denom = la - 2.0 * lb + lc
        if denom < 0.0:
            offset = float(np.clip(0.5 * (la - lc) / denom, -0.5, 0.5))
    frequency = float(freqs[k]) + offset * df

    mirror = (-k) % n
    near = power[[left, k, right]].sum()
    far = power[[(mirror - 1) % n, mirror, (mirror + 1) % n]].sum()
    if near >= WHIRL_DIRECTION_MIN_RATIO * far:
        direction = "forward" if frequency < 0.0 else "backward"
    else:
        direction = "none"
    # Peaks only: the Hann main lobe puts a quarter of a peak's power in each neighbouring bin.
    peak = (power >= np.roll(power, 1)) & (power >= np.roll(power, -1))
    strong = usable & peak & (power >= FUNDAMENTAL_MIN_POWER_FRACTION * power[k])
    fundamental = float(np.min(np.abs(freqs[strong])))
    return abs(frequency), direction, fb_ratio, fundamental


def _crossings_per_cycle(
    z: NDArray[np.complex128], dt: float, *, f_rot: float, cycle_revs: float, clearance: float
) -> tuple[float, float]:
    """Mean transversal self-crossings per window of about ``cycle_revs`` revolutions.

    Returns the mean count per window and the window length actually used, in revolutions.
    """
    n = z.size
    cutoff = CROSSING_CUTOFF_HARMONIC * f_rot * max(1.0, 1.0 / cycle_revs)
    duration = dt * (n - 1)
    n_dec = max(int(round(duration * cutoff * CROSSING_POINTS_PER_CUTOFF)) + 1, 3)
    if n_dec < n:
        # Decimate by averaging over each new interval (a boxcar anti-alias filter, exact for
        # any ratio of rates, via the running integral), so that the Butterworth filter below
        # always runs at a well-conditioned normalised cutoff of 2 / CROSSING_POINTS_PER_CUTOFF;
        # filtering at the original rate would be ill-conditioned for fast sampling.
        step = duration / (n_dec - 1)
        t = np.arange(n) * dt
        running = np.concatenate(([0.0], np.cumsum(0.5 * (z[1:] + z[:-1]) * dt)))
        lo = np.clip(np.arange(n_dec) * step - 0.5 * step, 0.0, duration)
        hi = np.clip(np.arange(n_dec) * step + 0.5 * step, 0.0, duration)
        integral = (np.interp(hi, t, running.real) - np.interp(lo, t, running.real)) + 1j * (
            np.interp(hi, t, running.imag) - np.interp(lo, t, running.imag)
        )
        smooth = integral / (hi - lo)
    else:
        step, smooth = dt, z
    wn = 2.0 * cutoff * step  # cutoff over the Nyquist frequency of the (decimated) series
    if wn < 1.0 and smooth.size > 3:
        from scipy.signal import butter, sosfiltfilt

        sos = butter(CROSSING_FILTER_ORDER, wn, output="sos")
        padlen = min(3 * (2 * sos.shape[0] + 1), smooth.size - 1)
        smooth = sosfiltfilt(sos, smooth.real, padlen=padlen) + 1j * sosfiltfilt(
            sos, smooth.imag, padlen=padlen
        )
    segments_per_window = max(int(round(cycle_revs / (f_rot * step))), 3)
    n_windows = (smooth.size - 1) // segments_per_window
    if n_windows == 0:  # record shorter than one cycle: count the whole of it
        n_windows, segments_per_window = 1, smooth.size - 1
    min_sin = math.sin(math.radians(CROSSING_MIN_ANGLE_DEG))
    min_loop = CROSSING_MIN_LOOP_OVER_C * clearance
    total = 0
    for w in range(n_windows):
        start = w * segments_per_window
        piece = smooth[start : start + segments_per_window + 1]
        total += _count_crossings(piece.real, piece.imag, min_sin=min_sin, min_loop=min_loop)
    return total / n_windows, segments_per_window * step * f_rot


def _count_crossings(px: FloatArray, py: FloatArray, *, min_sin: float, min_loop: float) -> int:
    """Proper crossings of non-adjacent segments of the polyline (px, py), shape (m + 1,).

    Vectorised over all O(m^2) segment pairs; m is small (one counting window).
    """
    ax, ay, ux, uy = px[:-1], py[:-1], np.diff(px), np.diff(py)
    m = ax.size
    if m < 3:
        return 0
    i, j = np.triu_indices(m, k=2)  # adjacent segments share a point and never cross properly
    wx, wy = ax[j] - ax[i], ay[j] - ay[i]
    d1 = ux[i] * wy - uy[i] * wx  # side of A_j relative to segment i
    d2 = ux[i] * (wy + uy[j]) - uy[i] * (wx + ux[j])  # side of B_j
    d3 = -(ux[j] * wy - uy[j] * wx)  # side of A_i relative to segment j
    d4 = ux[j] * (uy[i] - wy) - uy[j] * (ux[i] - wx)  # side of B_i
    hit = (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
    i, j, wx, wy = i[hit], j[hit], wx[hit], wy[hit]
    cross = ux[i] * uy[j] - uy[i] * ux[j]
    steep = np.abs(cross) >= min_sin * np.hypot(ux[i], uy[i]) * np.hypot(ux[j], uy[j])
    i, j, wx, wy, cross = i[steep], j[steep], wx[steep], wy[steep], cross[steep]
    if i.size == 0:
        return 0
    s = (wx * uy[j] - wy * ux[j]) / cross
    cx, cy = ax[i] + s * ux[i], ay[i] + s * uy[i]
    k = np.arange(m + 1)
    inside = (k[None, :] > i[:, None]) & (k[None, :] <= j[:, None])
    reach = np.where(inside, np.hypot(px[None, :] - cx[:, None], py[None, :] - cy[:, None]), 0.0)
    return int(np.count_nonzero(reach.max(axis=1) >= min_loop))


_HEADER_FIELD = re.compile(r"^\s*(?P<name>[A-Za-z]+)(?P<rest>.*)$")
_TIME_NAMES = ("t", "time")


def read_trajectory_csv(path: str | PathLike[str]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Read a trajectory from a plain CSV file of time, x and y, as a laser sensor writes it.

    Parameters
    ----------
    path
        The file. Comma, semicolon, tab or whitespace separated; blank lines and lines starting
        with ``#`` are skipped. An optional header row names the columns ``t``/``time``, ``x``
        and ``y`` in any order, each with an optional unit hint: ``t_s``, ``x_mm``,
        ``x [mm]``, ``x (mm)``, ``x/mm`` or ``x mm`` (any length or time unit pint knows).
        Without a unit hint, and without a header, values are SI (s and m) and the file must
        have exactly three columns, t, x, y.

    Returns
    -------
    t, x, y
        Arrays of shape (n,): time in s, position in m.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        On an empty file, a header without t, x and y columns, an unknown unit, a row with
        the wrong number of fields, a value that is not a number, or fewer than two rows.
    """
    from bhadyn.model import UnitError, to_si

    with open(path, newline="", encoding="utf-8-sig") as handle:
        lines = [
            (number, line.strip())
            for number, line in enumerate(handle, start=1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
    if not lines:
        raise ValueError(f"{path}: no data (the file is empty or has only comments)")
    first = lines[0][1]
    delimiter = next((d for d in (",", ";", "\t") if d in first), None)

    def split(line: str) -> list[str]:
        if delimiter is None:
            return line.split()
        return [field.strip() for field in next(csv.reader([line], delimiter=delimiter))]

    header = split(first)
    columns = (0, 1, 2)
    scales = (1.0, 1.0, 1.0)
    if any(not _is_number(field) for field in header):
        columns, scales = _parse_header(header, path, to_si, UnitError)
        lines = lines[1:]
        width = len(header)
    else:
        width = len(header)
        if width != 3:
            raise ValueError(
                f"{path}: expected 3 columns (t, x, y) without a header, found {width}; "
                "add a header row naming the t, x and y columns"
            )
    rows = []
    for number, line in lines:
        fields = split(line)
        if len(fields) != width:
            raise ValueError(f"{path}, line {number}: expected {width} fields, found {len(fields)}")
        try:
            rows.append([float(fields[c]) for c in columns])
        except ValueError:
            raise ValueError(f"{path}, line {number}: not a number in {line!r}") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: need at least two data rows, found {len(rows)}")
    data = np.asarray(rows, dtype=np.float64) * np.asarray(scales)
    return data[:, 0].copy(), data[:, 1].copy(), data[:, 2].copy()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _parse_header(
    header: list[str], path: Any, to_si: Any, unit_error: type[Exception]
) -> tuple[tuple[int, int, int], tuple[float, float, float]]:
    """Column indices and SI scale factors of t, x and y from a header row."""
    found: dict[str, tuple[int, float]] = {}
    for index, field in enumerate(header):
        match = _HEADER_FIELD.match(field)
        if match is None:
            continue
        name = match["name"].lower()
        unit = match["rest"].strip().strip("_/[]() ").strip()
        key = "t" if name in _TIME_NAMES else name
        if key not in ("t", "x", "y"):
            continue  # other columns (sensor status, a z channel ...) are ignored
        if key in found:
            raise ValueError(f"{path}: header names the {key} column twice: {header}")
        target = "s" if key == "t" else "m"
        scale = 1.0
        if unit:
            try:
                scale = to_si(f"1 {unit}", target)
            except unit_error as exc:
                raise ValueError(f"{path}: unit {unit!r} of column {field!r}: {exc}") from None
        found[key] = (index, scale)
    missing = [key for key in ("t", "x", "y") if key not in found]
    if missing:
        raise ValueError(
            f"{path}: header {header} has no column for {', '.join(missing)} "
            "(expected names like t_s, x_mm, y_mm or time, x, y)"
        )
    return (
        (found["t"][0], found["x"][0], found["y"][0]),
        (found["t"][1], found["x"][1], found["y"][1]),
    )
