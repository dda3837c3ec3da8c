"""Turning nodal vector pairs with the sections (the frame of a rotating string)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["rotate_pairs"]


def rotate_pairs(vec: FloatArray, psi: FloatArray) -> FloatArray:
    """Turn the pairs (x, y) of ``vec`` (n, 2k) by ψ (n,) rad counterclockwise about +z.

    >>> rotate_pairs(np.array([[1.0, 0.0]]), np.array([np.pi / 2])).round(12)
    array([[0., 1.]])
    """
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    x, y = vec[:, 0::2], vec[:, 1::2]
    out = np.empty_like(vec)
    out[:, 0::2] = c * x - s * y
    out[:, 1::2] = s * x + c * y
    return out
