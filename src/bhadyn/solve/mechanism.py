r"""Whether a string is a mechanism on its supports: a rank test of the tangent stiffness.

A beam's elastic stiffness is singular exactly on the rigid-body motions

.. math::

    u(s) = t + \theta \times s\,e_z, \qquad \vartheta(s) = \theta,

six of them (three translations :math:`t`, three rotations :math:`\theta`; nodes on the hole
axis at :math:`z = s`, DOF order as in :mod:`bhadyn.model.mesh`). The supports remove those
that move a constrained DOF; the rest, the columns of :math:`Q`, are the string's candidate
mechanisms. The elastic stiffness does nothing to them, the geometric stiffness of the axial
force may: a string hanging in tension from a pinned top is held as a pendulum by its
tension, one in a horizontal hole is not. So the string is a mechanism when the smallest
eigenvalue of the small matrix :math:`Q^T K Q` (``K`` elastic plus geometric) is, in size,
below :data:`MECHANISM_RTOL` times the elastic scale :math:`Q^T \operatorname{diag}(K_e) Q` of
the same motions.

The test is a stated tolerance on a quantity that round-off changes only in its last digits
(the elastic part of :math:`Q^T K Q` is zero to about 1e-15 of the scale): unlike a
factorisation that may or may not notice a zero pivot, its verdict does not depend on the
processor. It costs a few sparse products, whatever the mesh.

All values SI.
"""

from __future__ import annotations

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

#: A candidate rigid motion whose stiffness (geometric, from the axial force) is below this
#: fraction of its elastic scale is free: a mechanism. Round-off leaves about 1e-15 there;
#: the tension of the 2 m PMMA rod of ``lab-rig`` hanging from a pinned top in a vertical hole
#: gives 5.0e-9 on the default mesh (4.7e-9 at 0.3 rad from vertical): a margin of 50 on that
#: side and of 1e5 on the round-off side. The scale grows as the elements shorten (12 EI/le³),
#: so a string whose tension is that small on a very fine mesh is called a mechanism.
MECHANISM_RTOL = 1e-10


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
    """The stiffness of each free rigid motion relative to its elastic scale: the eigenvalues
    of :math:`Q^T K Q` over the largest of :math:`Q^T \\operatorname{diag}(K_e) Q`,
    dimensionless, shape (k,), ascending; a value below :data:`MECHANISM_RTOL` in size is a
    mechanism, a negative one beyond it a string that its axial load buckles.
    """
    Q = free_rigid_modes(system)
    if Q.shape[1] == 0:
        return np.zeros(0)
    K = system.reduce(system.K)
    diag = np.abs(system.reduce(system.K_elastic).diagonal())
    scale = float(np.max(np.sum(diag[:, None] * Q**2, axis=0)))
    S = Q.T @ (K @ Q)
    lam = np.linalg.eigvalsh(0.5 * (S + S.T))
    return np.asarray(lam / max(scale, 1e-300), dtype=float)


def is_mechanism(system: System) -> bool:
    """Whether the supports leave a rigid motion that no stiffness holds (see the module)."""
    rel = mechanism_stiffness(system)
    return bool(np.any(np.abs(rel) < MECHANISM_RTOL))
