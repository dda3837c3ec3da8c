r"""Wellbore-wall contact and friction at the nodes: forces and consistent tangents.

Each node that may touch the wall carries, on its DOFs ``[ux, uy, uz, θz]``, the force of the
wall on the string. With the lateral displacement :math:`u = (u_x, u_y)`, :math:`r = |u|`,
the outward normal :math:`n = u/r`, the tangent :math:`t = e_z \times n = (-n_y, n_x)` and
the gap (positive = penetration, docs/theory.md) :math:`\delta = r - c`:

.. math::

    F_n &= \max(0,\ k\,\delta + c_d\,\dot r) \quad (\delta > 0;\ 0 \text{ otherwise}),\\
    v_t &= \dot u\cdot t + R\,\omega_z, \qquad v_a = \dot u_z,\qquad
    S = \sqrt{v_t^2 + v_a^2 + v_\varepsilon^2},\\
    F &= -F_n\,n - \mu F_n \frac{v_t}{S}\, t - \mu F_n \frac{v_a}{S}\, e_z,\qquad
    M_z = -\mu F_n R \frac{v_t}{S}.

``k`` and ``c_d`` are the contact stiffness and damping per unit length times the node's
tributary length (so results do not depend on the mesh), ``R`` the contact radius and
:math:`\omega_z` the total spin of the section about +z. The friction law is Coulomb's,
regularised so that the force grows linearly through zero slip over the velocity scale
:math:`v_\varepsilon` (``wellbore.friction_velocity``); for :math:`|v| \gg v_\varepsilon`
it is :math:`\mu F_n` opposing the slip of the contact point. The friction moment about the
section axis is :math:`R F_t` (the study's ½·F_τ·d). The small bending moment of the axial
friction force about the section centre is neglected.

All values SI. Arrays have shape (n,) over the contact nodes; tangents (n, 4, 4) over the local
DOFs [ux, uy, uz, θz] (rows: force components; columns: displacement or velocity DOFs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["ContactForces", "wall_contact"]


@dataclass(frozen=True)
class ContactForces:
    """Wall forces on the nodes (N, N·m) and their derivatives.

    force : shape (n, 4), on [ux, uy, uz, θz]
    normal : normal force F_n ≥ 0, shape (n,), N
    gap : δ = r − c, shape (n,), m (positive: pressed into the wall)
    in_contact : shape (n,), bool
    d_dq : ∂force/∂[ux, uy, uz, θz], shape (n, 4, 4) (None unless asked)
    d_dv : ∂force/∂[u̇x, u̇y, u̇z, θ̇z], shape (n, 4, 4) (None unless asked)
    """

    force: FloatArray
    normal: FloatArray
    gap: FloatArray
    in_contact: NDArray[np.bool_]
    d_dq: FloatArray | None
    d_dv: FloatArray | None


def wall_contact(
    ux: FloatArray,
    uy: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    vz: FloatArray,
    wz: FloatArray,
    *,
    clearance: FloatArray,
    radius: FloatArray,
    stiffness: FloatArray,
    damping: FloatArray,
    friction: float,
    v_reg: float,
    tangent: bool = True,
) -> ContactForces:
    """Contact and friction forces of the wall on each node.

    Parameters
    ----------
    ux, uy : lateral displacement, m, shape (n,)
    vx, vy, vz : centre velocity, m/s, shape (n,)
    wz : total spin of the section about +z, rad/s, shape (n,)
    clearance : radial clearance c, m; radius : contact radius R, m
    stiffness : k, N/m; damping : c_d, N·s/m (per node)
    friction : Coulomb coefficient μ
    v_reg : friction regularisation velocity, m/s
    tangent : also return the derivatives
    """
    n_nodes = ux.shape[0]
    force = np.zeros((n_nodes, 4))
    r = np.hypot(ux, uy)
    gap = r - clearance
    touching = gap > 0.0
    normal = np.zeros(n_nodes)
    d_dq = np.zeros((n_nodes, 4, 4)) if tangent else None
    d_dv = np.zeros((n_nodes, 4, 4)) if tangent else None
    if not np.any(touching):
        return ContactForces(force, normal, gap, touching, d_dq, d_dv)

    idx = np.flatnonzero(touching)
    rr = np.maximum(r[idx], 1e-300)
    nx, ny = ux[idx] / rr, uy[idx] / rr
    tx, ty = -ny, nx
    vxi, vyi, vzi = vx[idx], vy[idx], vz[idx]
    k, cd, R = stiffness[idx], damping[idx], radius[idx]
    rdot = nx * vxi + ny * vyi
    fn = k * gap[idx] + cd * rdot
    pressing = fn > 0.0
    fn = np.where(pressing, fn, 0.0)
    vt = vxi * tx + vyi * ty + R * wz[idx]
    va = vzi
    S = np.sqrt(vt * vt + va * va + v_reg * v_reg)
    gt, ga = vt / S, va / S
    mu = friction
    ft = -mu * fn * gt
    fa = -mu * fn * ga

    force[idx, 0] = -fn * nx + ft * tx
    force[idx, 1] = -fn * ny + ft * ty
    force[idx, 2] = fa
    force[idx, 3] = R * ft
    normal[idx] = fn
    in_contact = np.zeros(n_nodes, dtype=bool)
    in_contact[idx] = pressing

    if tangent:
        assert d_dq is not None and d_dv is not None
        p = pressing.astype(float)
        inv_r = 1.0 / rr
        # P = I − n nᵀ; ∂n/∂u = P/r; ∂t/∂u = J P / r with J = [[0,−1],[1,0]].
        P = np.empty((idx.size, 2, 2))
        P[:, 0, 0] = 1 - nx * nx
        P[:, 0, 1] = -nx * ny
        P[:, 1, 0] = -nx * ny
        P[:, 1, 1] = 1 - ny * ny
        dn_du = P * inv_r[:, None, None]
        dt_du = np.stack([-dn_du[:, 1, :], dn_du[:, 0, :]], axis=1)
        v2 = np.stack([vxi, vyi], axis=1)
        n2 = np.stack([nx, ny], axis=1)
        t2 = np.stack([tx, ty], axis=1)
        # ∂F_n/∂u, ∂F_n/∂v (zero where the damping would pull)
        dfn_du = p[:, None] * (k[:, None] * n2 + cd[:, None] * np.einsum("ni,nij->nj", v2, dn_du))
        dfn_dv = p[:, None] * cd[:, None] * n2
        dvt_du = np.einsum("ni,nij->nj", v2, dt_du)
        S3 = S**3
        dgt_dvt = (va * va + v_reg * v_reg) / S3
        dgt_dva = -vt * va / S3
        dga_dvt = dgt_dva
        dga_dva = (vt * vt + v_reg * v_reg) / S3
        # friction force components
        dft_du = -mu * (gt[:, None] * dfn_du + (fn * dgt_dvt)[:, None] * dvt_du)
        dft_dv = -mu * (gt[:, None] * dfn_dv + (fn * dgt_dvt)[:, None] * t2)
        dft_dva = -mu * fn * dgt_dva
        dft_dwz = -mu * fn * dgt_dvt * R
        dfa_du = -mu * (ga[:, None] * dfn_du + (fn * dga_dvt)[:, None] * dvt_du)
        dfa_dv = -mu * (ga[:, None] * dfn_dv + (fn * dga_dvt)[:, None] * t2)
        dfa_dva = -mu * fn * dga_dva
        dfa_dwz = -mu * fn * dga_dvt * R

        # lateral force F = −F_n n + F_t t
        dF_du = (
            -n2[:, :, None] * dfn_du[:, None, :]
            - fn[:, None, None] * dn_du
            + t2[:, :, None] * dft_du[:, None, :]
            + ft[:, None, None] * dt_du
        )
        dF_dv = -n2[:, :, None] * dfn_dv[:, None, :] + t2[:, :, None] * dft_dv[:, None, :]
        d_dq[idx, 0:2, 0:2] = dF_du
        d_dq[idx, 2, 0:2] = dfa_du
        d_dq[idx, 3, 0:2] = R[:, None] * dft_du
        d_dv[idx, 0:2, 0:2] = dF_dv
        d_dv[idx, 0:2, 2] = t2 * dft_dva[:, None]
        d_dv[idx, 0:2, 3] = t2 * dft_dwz[:, None]
        d_dv[idx, 2, 0:2] = dfa_dv
        d_dv[idx, 2, 2] = dfa_dva
        d_dv[idx, 2, 3] = dfa_dwz
        d_dv[idx, 3, 0:2] = R[:, None] * dft_dv
        d_dv[idx, 3, 2] = R * dft_dva
        d_dv[idx, 3, 3] = R * dft_dwz
    return ContactForces(force, normal, gap, in_contact, d_dq, d_dv)
