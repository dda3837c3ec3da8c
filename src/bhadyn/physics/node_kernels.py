"""The node loads of :mod:`bhadyn.physics` in one compiled loop over the nodes.

The same laws as :func:`~bhadyn.physics.wall_contact` (contact and regularised Coulomb
friction), :func:`~bhadyn.physics.bow_nodal_forces`, :func:`~bhadyn.physics.add_eccentric_loads`
and :func:`~bhadyn.physics.add_drag`, written as scalar arithmetic per node so that numba
compiles them into one kernel with no temporary arrays. The NumPy functions stay the reference;
``tests/test_compiled.py`` holds this kernel to them. All values SI.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bhadyn.jit import jit

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["node_loads"]


@jit
def _contact(
    node: int,
    ux: float,
    uy: float,
    vx: float,
    vy: float,
    vz: float,
    wz: float,
    clearance: float,
    radius: float,
    k: float,
    cd: float,
    mu: float,
    v_reg: float,
    tangent: bool,
    force: FloatArray,
    dq: FloatArray,
    dv: FloatArray,
    normal: FloatArray,
    gap_out: FloatArray,
    in_contact: BoolArray,
) -> None:
    """Wall contact and friction on one node, added into its rows (local DOFs 0, 1, 2, 5)."""
    r = math.hypot(ux, uy)
    gap = r - clearance
    gap_out[node] = gap
    in_contact[node] = False
    normal[node] = 0.0
    if not gap > 0.0:
        return
    rr = max(r, 1e-300)
    nx, ny = ux / rr, uy / rr
    tx, ty = -ny, nx
    rdot = nx * vx + ny * vy
    fn = k * gap + cd * rdot
    pressing = fn > 0.0
    if not pressing:
        fn = 0.0
    vt = vx * tx + vy * ty + radius * wz
    va = vz
    S = math.sqrt(vt * vt + va * va + v_reg * v_reg)
    gt, ga = vt / S, va / S
    ft = -mu * fn * gt
    fa = -mu * fn * ga
    force[node, 0] += -fn * nx + ft * tx
    force[node, 1] += -fn * ny + ft * ty
    force[node, 2] += fa
    force[node, 5] += radius * ft
    normal[node] = fn
    in_contact[node] = pressing
    if not tangent:
        return
    p = 1.0 if pressing else 0.0
    inv_r = 1.0 / rr
    n = (nx, ny)
    t = (tx, ty)
    # ∂n/∂u = (I − n nᵀ)/r; ∂t/∂u = J ∂n/∂u with J = [[0, −1], [1, 0]]
    dn00, dn01 = (1 - nx * nx) * inv_r, -nx * ny * inv_r
    dn10, dn11 = -nx * ny * inv_r, (1 - ny * ny) * inv_r
    dn = ((dn00, dn01), (dn10, dn11))
    dt = ((-dn10, -dn11), (dn00, dn01))
    S3 = S**3
    dgt_dvt = (va * va + v_reg * v_reg) / S3
    dgt_dva = -vt * va / S3
    dga_dvt = dgt_dva
    dga_dva = (vt * vt + v_reg * v_reg) / S3
    dft_dva = -mu * fn * dgt_dva
    dft_dwz = -mu * fn * dgt_dvt * radius
    dfa_dva = -mu * fn * dga_dva
    dfa_dwz = -mu * fn * dga_dvt * radius
    for j in range(2):
        dfn_du = p * (k * n[j] + cd * (vx * dn[0][j] + vy * dn[1][j]))
        dfn_dv = p * cd * n[j]
        dvt_du = vx * dt[0][j] + vy * dt[1][j]
        dft_du = -mu * (gt * dfn_du + fn * dgt_dvt * dvt_du)
        dft_dv = -mu * (gt * dfn_dv + fn * dgt_dvt * t[j])
        dfa_du = -mu * (ga * dfn_du + fn * dga_dvt * dvt_du)
        dfa_dv = -mu * (ga * dfn_dv + fn * dga_dvt * t[j])
        for i in range(2):
            dq[node, i, j] += -n[i] * dfn_du - fn * dn[i][j] + t[i] * dft_du + ft * dt[i][j]
            dv[node, i, j] += -n[i] * dfn_dv + t[i] * dft_dv
        dq[node, 2, j] += dfa_du
        dq[node, 5, j] += radius * dft_du
        dv[node, 2, j] += dfa_dv
        dv[node, 5, j] += radius * dft_dv
    for i in range(2):
        dv[node, i, 2] += t[i] * dft_dva
        dv[node, i, 5] += t[i] * dft_dwz
    dv[node, 2, 2] += dfa_dva
    dv[node, 2, 5] += dfa_dwz
    dv[node, 5, 2] += radius * dft_dva
    dv[node, 5, 5] += radius * dft_dwz


@jit
def _clear_tangent(i: int, dq: FloatArray, dv: FloatArray, da: FloatArray) -> None:
    """Zero the entries of node i's tangent blocks that the loads write (the others are never
    written and stay as the caller made them: zero)."""
    for r in (0, 1, 2, 5):
        for c in (0, 1, 2, 5):
            dv[i, r, c] = 0.0
        dq[i, r, 0] = 0.0
        dq[i, r, 1] = 0.0
        dq[i, r, 5] = 0.0
    dq[i, 3, 5] = 0.0
    dq[i, 4, 5] = 0.0
    da[i, 0, 5] = 0.0
    da[i, 1, 5] = 0.0
    da[i, 5, 0] = 0.0
    da[i, 5, 1] = 0.0


@jit
def node_loads(
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    rate: float,
    psi_drive: float,
    accel: float,
    active: BoolArray,
    clearance: FloatArray,
    radius: FloatArray,
    stiffness: FloatArray,
    damping: FloatArray,
    mu: float,
    v_reg: float,
    bow: FloatArray,
    me: FloatArray,
    psi0: FloatArray,
    g_perp: float,
    drag: FloatArray,
    tangent: bool,
    force: FloatArray,
    dq: FloatArray,
    dv: FloatArray,
    da: FloatArray,
    normal: FloatArray,
    gap: FloatArray,
    in_contact: BoolArray,
) -> None:
    """Loads of the wall, the bow, the eccentricity and the fluid on every node.

    q, v, a : node DOFs (relative to the drive), velocities and accelerations, shape
        (6 n_node,), node-major; rate, psi_drive, accel : the drive's φ̇ (rad/s), φ (rad),
        φ̈ (rad/s²). Per-node parameters as in :class:`bhadyn.solve.transient.dynamics.Dynamics`
        (zeros where a load is absent). Writes ``force`` (n_node, 6), N and N·m, the tangent
        blocks ∂f/∂q, ∂f/∂q̇, ∂f/∂q̈ (n_node, 6, 6) when ``tangent``, and the contact state.
    """
    n_node = force.shape[0]
    force[:] = 0.0
    for i in range(n_node):
        b = 6 * i
        if tangent:
            _clear_tangent(i, dq, dv, da)
        if active[i]:
            _contact(
                i,
                q[b],
                q[b + 1],
                v[b],
                v[b + 1],
                v[b + 2],
                v[b + 5] + rate,
                clearance[i],
                radius[i],
                stiffness[i],
                damping[i],
                mu,
                v_reg,
                tangent,
                force,
                dq,
                dv,
                normal,
                gap,
                in_contact,
            )
        else:
            normal[i] = 0.0
            gap[i] = 0.0
            in_contact[i] = False
        psi = psi_drive + q[b + 5]
        if bow[i, 0] != 0.0 or bow[i, 1] != 0.0 or bow[i, 2] != 0.0 or bow[i, 3] != 0.0:
            c, s = math.cos(psi), math.sin(psi)
            force[i, 0] += c * bow[i, 0] - s * bow[i, 1]
            force[i, 1] += s * bow[i, 0] + c * bow[i, 1]
            force[i, 3] += c * bow[i, 2] - s * bow[i, 3]
            force[i, 4] += s * bow[i, 2] + c * bow[i, 3]
            if tangent:
                c2, s2 = math.cos(psi + 0.5 * math.pi), math.sin(psi + 0.5 * math.pi)
                dq[i, 0, 5] += c2 * bow[i, 0] - s2 * bow[i, 1]
                dq[i, 1, 5] += s2 * bow[i, 0] + c2 * bow[i, 1]
                dq[i, 3, 5] += c2 * bow[i, 2] - s2 * bow[i, 3]
                dq[i, 4, 5] += s2 * bow[i, 2] + c2 * bow[i, 3]
        m_e = me[i]
        if m_e != 0.0:
            ps = psi0[i] + psi
            w = rate + v[b + 5]
            wdot = accel + a[b + 5]
            cs, sn = math.cos(ps), math.sin(ps)
            ax, ay = a[b], a[b + 1]
            force[i, 0] += m_e * (w * w * cs + wdot * sn)
            force[i, 1] += m_e * (w * w * sn - wdot * cs)
            force[i, 5] += m_e * (ax * sn - ay * cs) - m_e * g_perp * cs
            if tangent:
                dq[i, 0, 5] += m_e * (-w * w * sn + wdot * cs)
                dq[i, 1, 5] += m_e * (w * w * cs + wdot * sn)
                dq[i, 5, 5] += m_e * (ax * cs + ay * sn) + m_e * g_perp * sn
                dv[i, 0, 5] += 2 * m_e * w * cs
                dv[i, 1, 5] += 2 * m_e * w * sn
                da[i, 0, 5] += m_e * sn
                da[i, 1, 5] -= m_e * cs
                da[i, 5, 0] += m_e * sn
                da[i, 5, 1] -= m_e * cs
        c_d = drag[i]
        if c_d != 0.0:
            vx, vy = v[b], v[b + 1]
            speed = math.hypot(vx, vy)
            force[i, 0] -= c_d * speed * vx
            force[i, 1] -= c_d * speed * vy
            if tangent:
                cxy = c_d / speed if speed > 0 else 0.0
                dv[i, 0, 0] -= c_d * speed + cxy * vx * vx
                dv[i, 0, 1] -= cxy * vx * vy
                dv[i, 1, 0] -= cxy * vx * vy
                dv[i, 1, 1] -= c_d * speed + cxy * vy * vy
