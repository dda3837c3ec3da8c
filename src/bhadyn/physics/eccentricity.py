r"""Loads of a mass eccentricity on the node's centre DOFs, with their tangents.

The mass centre of a section of mass m sits e from its geometric centre at the angle ψ. From
the kinetic energy of the rigid section, the loads (moved to the right-hand side) are

.. math::

    f_x + i f_y = m e\,(\dot\psi^2 - i\ddot\psi)\,e^{i\psi},\qquad
    M_z = m e\,(\ddot u_x \sin\psi - \ddot u_y \cos\psi) - m g_\perp e \cos\psi,

with :math:`\dot\psi` the section's actual spin (drive plus twist rate) and :math:`g_\perp =
g \sin i` the gravity across the hole. The added polar inertia m e² is in the mass matrix.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["add_eccentric_loads"]


def add_eccentric_loads(
    me: FloatArray,
    psi: FloatArray,
    spin: FloatArray,
    spin_rate: FloatArray,
    accel: FloatArray,
    g_perp: float,
    force: FloatArray,
    d_dq: FloatArray | None,
    d_dv: FloatArray | None,
    d_da: FloatArray | None,
) -> None:
    """Add the eccentric loads into the node arrays, in place.

    me : m e per node, kg·m; psi : angle of the offset, rad; spin, spin_rate : ψ̇ (rad/s) and
    ψ̈ (rad/s²); accel : the node's lateral accelerations (n_node, 2), m/s²; g_perp : gravity
    across the hole, m/s². ``force`` (n_node, 6) takes the loads on the local DOFs
    [ux, uy, uz, θx, θy, θz] (N, N·m); the tangent blocks (n_node, 6, 6) ∂f/∂q, ∂f/∂q̇ and
    ∂f/∂q̈ are added to when given.
    """
    w, wdot = spin, spin_rate
    cs, sn = np.cos(psi), np.sin(psi)
    ax, ay = accel[:, 0], accel[:, 1]
    force[:, 0] += me * (w * w * cs + wdot * sn)
    force[:, 1] += me * (w * w * sn - wdot * cs)
    force[:, 5] += me * (ax * sn - ay * cs) - me * g_perp * cs
    if d_dq is None or d_dv is None or d_da is None:
        return
    d_dq[:, 0, 5] += me * (-w * w * sn + wdot * cs)
    d_dq[:, 1, 5] += me * (w * w * cs + wdot * sn)
    d_dq[:, 5, 5] += me * (ax * cs + ay * sn) + me * g_perp * sn
    d_dv[:, 0, 5] += 2 * me * w * cs
    d_dv[:, 1, 5] += 2 * me * w * sn
    d_da[:, 0, 5] += me * sn
    d_da[:, 1, 5] -= me * cs
    d_da[:, 5, 0] += me * sn
    d_da[:, 5, 1] -= me * cs
