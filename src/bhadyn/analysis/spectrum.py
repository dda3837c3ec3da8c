"""The spectrum of a lateral trajectory: dominant whirl frequency, its sense and the fundamental.

A position is the complex number :math:`z = x + i y` (seen from the surface looking downhole,
x right, y up; the string turns clockwise), so a clockwise orbit has a *negative* frequency:
forward whirl (same sense as the string) lives at negative frequencies of the two-sided
spectrum of :math:`z`, backward whirl at positive ones. Frequencies in Hz, times in s.

The spectrum is taken with a periodic Hann window after subtracting the window-weighted mean,
so that the DC bin is empty; the dominant frequency is refined between bins by Gaussian
(log-parabolic) interpolation. The *fundamental* is the lowest frequency whose spectral power
reaches :data:`FUNDAMENTAL_MIN_POWER_FRACTION` of the dominant peak: it sets the counting window
of :mod:`bhadyn.analysis.crossings`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FUNDAMENTAL_MIN_POWER_FRACTION",
    "WHIRL_DIRECTION_MIN_RATIO",
    "spectrum_measures",
]

WHIRL_DIRECTION_MIN_RATIO = 2.0
"""The dominant spectral peak gives a whirl direction only when its power (three bins around it)
is at least this many times the power at the mirrored frequency; below that the motion is a
back-and-forth oscillation (equal peaks at +f and -f) and the direction is ``"none"``."""

FUNDAMENTAL_MIN_POWER_FRACTION = 0.1
"""A spectral peak (a local maximum) is a candidate fundamental when its power is at least this
fraction of the dominant peak's (a component of a third of the dominant amplitude still counts)."""


def spectrum_measures(z: NDArray[np.complex128], dt: float) -> tuple[float, str, float, float]:
    """Measures of the two-sided spectrum of a uniformly sampled centre path z = x + i y.

    Parameters
    ----------
    z
        Centre positions x + i y, shape (n,), m, sampled every ``dt``.
    dt
        Sampling interval, s.

    Returns
    -------
    frequency, direction, forward_backward_ratio, fundamental
        The dominant frequency, Hz (>= 0); its sense, ``"forward"``, ``"backward"`` or
        ``"none"``; the spectral energy at forward (negative) over backward (positive)
        frequencies, dimensionless; the fundamental, Hz. All NaN (and ``"none"``) when the
        path does not move.
    """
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
