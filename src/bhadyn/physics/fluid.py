r"""Quadratic fluid drag on the lateral motion: :math:`f = -c\,|\dot u|\,\dot u` per node, with
:math:`c = \tfrac12 \rho_f C_d D\,\ell` (density kg/m³, drag coefficient, diameter m and the
node's tributary length m)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["add_drag"]


def add_drag(
    drag: FloatArray, vx: FloatArray, vy: FloatArray, force: FloatArray, d_dv: FloatArray | None
) -> None:
    """Add the drag of lateral velocities (vx, vy) (m/s) with coefficients ``drag`` (kg/m per
    node) into ``force`` (n_node, 6), N, and its tangent into ``d_dv`` (n_node, 6, 6), in place.
    """
    speed = np.hypot(vx, vy)
    force[:, 0] -= drag * speed * vx
    force[:, 1] -= drag * speed * vy
    if d_dv is None:
        return
    inv = np.where(speed > 0, 1.0 / np.maximum(speed, 1e-300), 0.0)
    cxy = drag * inv
    d_dv[:, 0, 0] -= drag * speed + cxy * vx * vx
    d_dv[:, 0, 1] -= cxy * vx * vy
    d_dv[:, 1, 0] -= cxy * vx * vy
    d_dv[:, 1, 1] -= drag * speed + cxy * vy * vy
