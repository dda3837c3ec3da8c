"""Thinning curves for interactive pages: fewer points, the same picture.

A browser draws a few thousand points per curve without effort, but a study of a dozen runs at
thousands of samples each makes a page of tens of MB that opens slowly. Two rules keep what the
eye reads:

* a **path** (an orbit x(t), y(t)) keeps every k-th sample, plus the first, the last and the
  samples where x and y reach their extremes, so the drawn peak-to-peak ranges are the
  computed ones (:func:`path_indices`);
* a **time series** keeps, per bucket of consecutive samples, the smallest and the largest
  value (min-max decimation), so every peak and the envelope survive (:func:`envelope_indices`).

Numbers are then rounded to the digits a screen can show (:func:`rounded`). Units pass through
unchanged.

>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 10001)
>>> idx = envelope_indices(np.sin(40 * t), 200)
>>> idx.size <= 400, float(np.sin(40 * t)[idx].max()) == float(np.sin(40 * t).max())
(True, True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["envelope_indices", "path_indices", "rounded"]

IntArray = NDArray[np.int64]


def path_indices(series: Sequence[ArrayLike], max_points: int) -> IntArray:
    """Indices of at most about ``max_points`` samples of a path: every k-th one, the first,
    the last, and the argmin and argmax of each array of ``series`` (all of one length).

    >>> path_indices([np.arange(10.0)], 4).tolist()
    [0, 3, 6, 9]
    """
    arrays = [np.asarray(a, dtype=float) for a in series]
    n = arrays[0].size if arrays else 0
    if n <= max(max_points, 2):
        return np.arange(n, dtype=np.int64)
    step = math.ceil((n - 1) / max(max_points - 1, 1))
    keep = [np.arange(0, n, step, dtype=np.int64), np.array([n - 1], dtype=np.int64)]
    for a in arrays:
        finite = np.where(np.isfinite(a), a, np.nan)
        if np.any(np.isfinite(finite)):
            keep.append(np.array([np.nanargmin(finite), np.nanargmax(finite)], dtype=np.int64))
    return np.unique(np.concatenate(keep))


def envelope_indices(values: ArrayLike, buckets: int) -> IntArray:
    """Indices of the smallest and largest value in each of ``buckets`` runs of consecutive
    samples of ``values``, in time order (all indices when there are few samples)."""
    v = np.asarray(values, dtype=float)
    n = v.size
    if n <= 2 * max(buckets, 1):
        return np.arange(n, dtype=np.int64)
    size = math.ceil(n / buckets)
    pad = size * math.ceil(n / size) - n
    filled = np.where(np.isfinite(v), v, np.nan)
    low = np.concatenate([filled, np.full(pad, np.inf)]).reshape(-1, size)
    high = np.concatenate([filled, np.full(pad, -np.inf)]).reshape(-1, size)
    low = np.where(np.isnan(low), np.inf, low)
    high = np.where(np.isnan(high), -np.inf, high)
    base = np.arange(low.shape[0], dtype=np.int64) * size
    idx = np.concatenate([base + np.argmin(low, axis=1), base + np.argmax(high, axis=1)])
    idx = idx[idx < n]
    return np.unique(np.concatenate([idx, np.array([0, n - 1], dtype=np.int64)]))


def rounded(values: ArrayLike, digits: int = 5) -> list[float | None]:
    """``values`` as a list of floats rounded to ``digits`` significant digits of the largest
    magnitude among them (NaN and infinities become None), for compact JSON.

    >>> rounded([0.123456, 12.3456789, float("nan")], 4)
    [0.12, 12.35, None]
    """
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    if not np.any(finite):
        return [None] * v.size
    top = float(np.max(np.abs(v[finite])))
    decimals = digits - 1 - (math.floor(math.log10(top)) if top > 0 else 0)
    r = np.round(v, max(decimals, 0)) if decimals >= 0 else np.round(v, decimals)
    return [float(x) if ok else None for x, ok in zip(r.tolist(), finite.tolist(), strict=True)]
