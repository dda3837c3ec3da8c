r"""Whether a string is a mechanism on its supports: a rank test of the tangent stiffness.

A beam's elastic stiffness is singular exactly on the rigid-body motions

.. math::

    u(s) = t + \theta \times s\,e_z, \qquad \vartheta(s) = \theta,

six of them (three translations :math:`t`, three rotations :math:`\theta`; nodes on the hole
axis at :math:`z = s`, DOF order as in :mod:`bhadyn.model.mesh`). The supports remove those
that move a constrained DOF; the rest, the columns of :math:`Q`, are the string's candidate
mechanisms. On them the elastic stiffness is zero by construction (``K_e Q = 0``, tested), so
the tangent stiffness :math:`Q^T K Q` is the geometric stiffness of the axial force
:math:`Q^T K_g Q`, computed as such, without the round-off of the elastic part: a string
hanging in tension from a pinned top is held as a pendulum by its tension; one in a horizontal
hole, with no axial force, is not.

The measure is mesh-independent: the generalised eigenvalues :math:`\mu` of
:math:`Q^T K_g Q\, v = \mu\, Q^T K_{g1} Q\, v`, with :math:`K_{g1}` the geometric stiffness
of a unit tension, are the mean axial force (N, tension positive) that each free rigid motion
feels, :math:`\int N \theta'^2 ds / \int \theta'^2 ds`. The string is a mechanism when one is
below :data:`MECHANISM_RTOL` of the string's Euler load :math:`\pi^2 EI / L^2` in size; a
negative one beyond that is a string its axial load pushes over (unstable, not free).

Unlike a factorisation that may or may not notice a zero pivot, the verdict is a stated
tolerance on a quantity that round-off moves only in its last digits, the same on any
processor and any mesh. It costs a few sparse products.

All values SI.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System
from bhadyn.model import DOF_PER_NODE, TX, TY, TZ, UX, UY, UZ

FloatArray = NDArray[np.float64]

__all__ = [
    "MECHANISM_RTOL",
    "free_rigid_modes",
    "is_mechanism",
    "mechanism_stiffness",
    "rigid_body_modes",
]

#: A free rigid motion held by a mean axial force below this fraction of the string's Euler
#: load π² EI_max / L² is a mechanism. Round-off leaves about 1e-16 of it (a horizontal hole's
#: cos 90° = 6e-17 of the weight); ``lab-rig`` hanging from a pinned top in a vertical hole
#: feels 1.02 of it (its mean tension w L / 2), on any mesh.
MECHANISM_RTOL = 1e-9


def rigid_body_modes(s: FloatArray) -> FloatArray:
    """The six rigid-body motions of a straight string with nodes at ``s`` (m, on the z axis).

    Returns
    -------
    shape (6 n_node, 6): columns ux, uy, uz translations (1 m) and rotations about x, y, z
    (1 rad) through the bit's node, m and rad
    """
    n = s.size
    R = np.zeros((DOF_PER_NODE * n, 6))
    node = DOF_PER_NODE * np.arange(n)
    for k, d in enumerate((UX, UY, UZ)):
        R[node + d, k] = 1.0
    # θ × (s e_z): θx moves uy by −θx s, θy moves ux by +θy s; θz leaves the axis in place
    R[node + UY, 3], R[node + TX, 3] = -s, 1.0
    R[node + UX, 4], R[node + TY, 4] = s, 1.0
    R[node + TZ, 5] = 1.0
    return R


def free_rigid_modes(system: System) -> FloatArray:
    """The rigid-body motions that the supports leave free, on the free DOFs.

    Returns
    -------
    shape (n_free, k), orthonormal columns, k = 0 when the supports hold every rigid motion
    """
    R = rigid_body_modes(system.mesh.s)
    # combinations a with R[fixed] a = 0: the null space of a (n_fixed, 6) matrix of exact
    # geometry (ones and node positions), so a relative singular-value cut of 1e-12 is safe
    _, sv, vt = np.linalg.svd(R[system.fixed], full_matrices=True)
    rank = int(np.sum(sv > 1e-12 * max(float(sv[0]) if sv.size else 0.0, 1.0)))
    combos = vt[rank:].T
    if combos.shape[1] == 0:
        return np.zeros((system.free.size, 0))
    Q, _ = np.linalg.qr(R[system.free] @ combos)
    return np.asarray(Q, dtype=float)


def mechanism_stiffness(system: System) -> FloatArray:
    r"""The mean axial force each free rigid motion of the string feels, relative to the
    string's Euler load :math:`\pi^2 EI_{max} / L^2` (dimensionless, shape (k,), ascending;
    see the module): a value below :data:`MECHANISM_RTOL` in size is a mechanism, a negative
    one beyond it a string its axial load pushes over."""
    from bhadyn.fe import unit_geometric_stiffness

    Q = free_rigid_modes(system)
    if Q.shape[1] == 0:
        return np.zeros(0)
    mesh = system.mesh
    Kg = system.reduce(system.K_geometric)
    Kg1 = system.reduce(unit_geometric_stiffness(system.model, mesh))
    S = Q.T @ (Kg @ Q)
    B = Q.T @ (Kg1 @ Q)
    # B = ∫ θ'² ds of each motion, positive for the rotations that the top's fixed translation
    # leaves free (a free translation would have B = 0: nothing but an axial force's slope work
    # holds it, and there is none)
    b = np.linalg.eigvalsh(0.5 * (B + B.T))
    if b.size and b[0] <= 1e-12 * max(float(b[-1]), 1e-300):
        return np.zeros(Q.shape[1])  # a free rigid motion without slope: nothing holds it
    L_factor = np.linalg.cholesky(0.5 * (B + B.T))
    inv = np.linalg.inv(L_factor)
    mu = np.linalg.eigvalsh(inv @ (0.5 * (S + S.T)) @ inv.T)
    length = float(mesh.s[-1] - mesh.s[0])
    euler = math.pi**2 * float(np.max(mesh.youngs_modulus * mesh.second_moment)) / length**2
    return np.asarray(mu / euler, dtype=float)


def is_mechanism(system: System) -> bool:
    """Whether the supports leave a rigid motion that no stiffness holds (see the module)."""
    rel = mechanism_stiffness(system)
    return bool(np.any(np.abs(rel) < MECHANISM_RTOL))
