"""Values between the nodes, by the element's own shape functions."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe.elements import plane_shape_functions
from bhadyn.model import TX, TY, UX, UY

FloatArray = NDArray[np.float64]

__all__ = ["interpolate_lateral"]


def interpolate_lateral(
    s_nodes: FloatArray, u: FloatArray, s: float
) -> tuple[FloatArray, FloatArray]:
    """x(t), y(t) at ``s`` m from the bit from node DOFs u (n_t, n_node, 6), by the element's
    cubic Hermite shape functions (x from ux, θy; y from uy, −θx). Returns m."""
    n_elem = s_nodes.size - 1
    e = int(np.clip(np.searchsorted(s_nodes, s, side="right") - 1, 0, n_elem - 1))
    L = s_nodes[e + 1] - s_nodes[e]
    xi = (s - s_nodes[e]) / L
    Nv, _, _, _ = plane_shape_functions(np.array([xi]), np.array([L]), np.array([0.0]))
    N = Nv[0, 0]
    x = N[0] * u[:, e, UX] + N[1] * u[:, e, TY] + N[2] * u[:, e + 1, UX] + N[3] * u[:, e + 1, TY]
    y = N[0] * u[:, e, UY] - N[1] * u[:, e, TX] + N[2] * u[:, e + 1, UY] - N[3] * u[:, e + 1, TX]
    return x, y
