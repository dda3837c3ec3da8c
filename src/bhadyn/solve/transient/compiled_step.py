"""The compiled Newton step: the whole of one implicit step of the generalised-α scheme in
one numba kernel, on the node-block storage of :mod:`bhadyn.fe.blocks`.

The algorithm is that of :class:`~bhadyn.solve.transient.newton.NewtonStepper` (predictor,
Newton iterations on the consistent tangent with the same convergence test, corrector), with
the loads of :func:`bhadyn.physics.node_kernels.node_loads` and the block LU of
:mod:`~bhadyn.solve.transient.block_lu`. With ``reuse`` on, it is a modified Newton method:
the factors of the iteration matrix are kept from one iteration and one step to the next and
refreshed when an iteration contracts the increment by less than ``REFRESH_RATIO``, when the
set of contact nodes changes, or when the step or the spin change (the safeguard).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bhadyn.jit import jit
from bhadyn.physics.node_kernels import node_loads
from bhadyn.solve.transient.block_lu import block_factor, block_matvec_add, block_solve

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["REFRESH_RATIO", "constant_matrix", "newton_kernel"]

#: Modified Newton refreshes its factors when an increment is more than this share of the one
#: before it (a contraction slower than this means the kept tangent is too far off).
REFRESH_RATIO = 0.25

M_, K_, C_, G_, X_ = 0, 1, 2, 3, 4


@jit
def constant_matrix(
    MD: FloatArray,
    MU: FloatArray,
    ML: FloatArray,
    ca: float,
    cv: float,
    ck: float,
    rate: float,
    fixed: FloatArray,
    JD: FloatArray,
    JU: FloatArray,
    JL: FloatArray,
    SD: FloatArray,
    SU: FloatArray,
    SL: FloatArray,
) -> None:
    """The state-independent part of the iteration matrix, c_M M + c_C (C + Ω G) + c_K (K −
    Ω K_circ), with 1 on the diagonal of the fixed DOFs (``fixed`` (n, 6), 1 where fixed);
    and the spin's matrices K − Ω K_circ and C + Ω G in ``SD``/``SU``/``SL`` (2, …)."""
    n = JD.shape[0]
    for i in range(n):
        for a in range(6):
            for b in range(6):
                SD[0, i, a, b] = MD[K_, i, a, b] - rate * MD[X_, i, a, b]
                SD[1, i, a, b] = MD[C_, i, a, b] + rate * MD[G_, i, a, b]
    for i in range(n - 1):
        for a in range(6):
            for b in range(6):
                SU[0, i, a, b] = MU[K_, i, a, b] - rate * MU[X_, i, a, b]
                SU[1, i, a, b] = MU[C_, i, a, b] + rate * MU[G_, i, a, b]
                SL[0, i, a, b] = ML[K_, i, a, b] - rate * ML[X_, i, a, b]
                SL[1, i, a, b] = ML[C_, i, a, b] + rate * ML[G_, i, a, b]
    for i in range(n):
        for a in range(6):
            for b in range(6):
                JD[i, a, b] = (
                    ca * MD[M_, i, a, b]
                    + cv * (MD[C_, i, a, b] + rate * MD[G_, i, a, b])
                    + ck * (MD[K_, i, a, b] - rate * MD[X_, i, a, b])
                )
            JD[i, a, a] += fixed[i, a]
    for i in range(n - 1):
        for a in range(6):
            for b in range(6):
                JU[i, a, b] = (
                    ca * MU[M_, i, a, b]
                    + cv * (MU[C_, i, a, b] + rate * MU[G_, i, a, b])
                    + ck * (MU[K_, i, a, b] - rate * MU[X_, i, a, b])
                )
                JL[i, a, b] = (
                    ca * ML[M_, i, a, b]
                    + cv * (ML[C_, i, a, b] + rate * ML[G_, i, a, b])
                    + ck * (ML[K_, i, a, b] - rate * ML[X_, i, a, b])
                )


@jit
def _balance(
    KD: FloatArray,
    KU: FloatArray,
    KL: FloatArray,
    q: FloatArray,
    v: FloatArray,
    force: FloatArray,
    f_static: FloatArray,
    m_rot: FloatArray,
    accel: float,
    free: FloatArray,
    out: FloatArray,
) -> None:
    """out = (K − Ω K_circ) q + (C + Ω G) v − (node loads + static − M r φ̈), the two matrices
    at the step's spin stacked in ``KD``/``KU``/``KL`` (2, …)."""
    n_node = force.shape[0]
    for i in range(n_node):
        for c in range(6):
            k = 6 * i + c
            out[k] = -(force[i, c] + f_static[k] - m_rot[k] * accel)
    block_matvec_add(KD[0], KU[0], KL[0], q, 1.0, out)
    block_matvec_add(KD[1], KU[1], KL[1], v, 1.0, out)
    for k in range(out.shape[0]):
        out[k] *= free[k]


@jit
def newton_kernel(
    q_free: FloatArray,
    v_free: FloatArray,
    a_free: FloatArray,
    g_free: FloatArray,
    free_idx: NDArray[np.int64],
    h: float,
    rate: float,
    psi: float,
    accel: float,
    scheme: FloatArray,
    MD: FloatArray,
    MU: FloatArray,
    ML: FloatArray,
    JD: FloatArray,
    JU: FloatArray,
    JL: FloatArray,
    SD: FloatArray,
    SU: FloatArray,
    SL: FloatArray,
    free: FloatArray,
    f_static: FloatArray,
    m_rot: FloatArray,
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
    scale: FloatArray,
    tol: float,
    f_ref: float,
    max_iterations: int,
    reuse: bool,
    factors: FloatArray,
    W: FloatArray,
    have_factors: BoolArray,
    factored_contact: BoolArray,
    qn_free: FloatArray,
    vn_free: FloatArray,
    an_free: FloatArray,
    gn_free: FloatArray,
    normal: FloatArray,
    gap: FloatArray,
    in_contact: BoolArray,
    iterate_contact: BoolArray,
    counts: NDArray[np.int64],
    work: FloatArray,
    blocks: FloatArray,
    error: FloatArray,
) -> bool:
    """One step of ``h`` s from (q, v, a, g) on the free DOFs ``free_idx`` (of the node-major
    DOFs, 6 n) to (qn, vn, an, gn) on the same DOFs.

    ``scheme`` holds (α_m, α_f, β, γ); rate, psi, accel are the drive's φ̇, φ, φ̈ at the end
    of the step. Returns whether Newton converged; ``counts`` gets (iterations,
    factorisations); the contact state of the last iterate goes to ``iterate_contact`` and that
    of the corrected end state to ``normal``, ``gap``, ``in_contact``; ``error[0]`` gets the
    step's local error estimate (as ``GeneralizedAlpha.error_norm``, max over the free DOFs of
    |β − 1/6| h² |a₁ − a₀| / scale). With ``reuse`` the
    factors in ``factors``/``W`` are kept between calls (``have_factors[0]`` says they hold).
    ``work`` (13, 6 n) and ``blocks`` (4, n, 6, 6) are workspaces, zeros before the first call.
    """
    am, af, be, ga = scheme[0], scheme[1], scheme[2], scheme[3]
    n_node = JD.shape[0]
    n_dof = 6 * n_node
    # the states over all DOFs: their fixed entries stay zero from call to call (only the
    # free ones are copied in, and the scheme keeps zeros zero)
    q, v, a, g = work[5], work[6], work[7], work[8]
    qn, vn, an, gn = work[9], work[10], work[11], work[12]
    for j in range(free_idx.shape[0]):
        k = free_idx[j]
        q[k] = q_free[j]
        v[k] = v_free[j]
        a[k] = a_free[j]
        g[k] = g_free[j]
    # workspaces kept by the caller: the tangent blocks must start as zeros (the loads reset
    # only the entries they write), the rest is overwritten before it is read
    r, dx, mix = work[0], work[1], work[2]
    force = work[3, :n_dof].reshape((n_node, 6))
    force_prev = work[4, :n_dof].reshape((n_node, 6))
    dq, dv, da, TD = blocks[0], blocks[1], blocks[2], blocks[3]
    c_a = 1.0 / (be * h * h)
    c_b = (0.5 - be) / be
    c_v = ga / (be * h)
    c_q = 1.0 / (be * h * h)
    for k in range(n_dof):
        qn[k] = q[k] + h * v[k] + 0.5 * h * h * a[k]
    converged = False
    iterations = 0
    factorisations = 0
    last = np.inf
    fresh = False
    for _ in range(max_iterations):
        iterations += 1
        for k in range(n_dof):
            an[k] = (qn[k] - q[k] - h * v[k]) * c_a - c_b * a[k]
            vn[k] = v[k] + h * ((1 - ga) * a[k] + ga * an[k])
        # the tangent blocks only when a factorisation will use them: with the kept factors
        # the loads alone, and the tangent after all if the contact set turns out changed
        with_tangent = not reuse or not have_factors[0]
        for _ in range(2):
            node_loads(
                qn,
                vn,
                an,
                rate,
                psi,
                accel,
                active,
                clearance,
                radius,
                stiffness,
                damping,
                mu,
                v_reg,
                bow,
                me,
                psi0,
                g_perp,
                drag,
                with_tangent,
                force,
                dq,
                dv,
                da,
                normal,
                gap,
                iterate_contact,
            )
            if with_tangent:
                break
            for i in range(n_node):
                if iterate_contact[i] != factored_contact[i]:
                    have_factors[0] = False  # the contact set changed: refresh the tangent
                    break
            if have_factors[0]:
                break
            with_tangent = True
        if reuse and iterations > 1:
            # modified Newton: the residual's linear part changes by J0 dx (J0 its exact
            # derivative), the loads' by their difference
            block_matvec_add(JD, JU, JL, dx, 1.0, r)
            for i in range(n_node):
                for c in range(6):
                    k = 6 * i + c
                    r[k] = (r[k] - (1 - af) * (force[i, c] - force_prev[i, c])) * free[k]
        else:
            _balance(SD, SU, SL, qn, vn, force, f_static, m_rot, accel, free, r)
            for k in range(n_dof):
                r[k] = (1 - af) * r[k] + af * g[k]
                mix[k] = (1 - am) * an[k] + am * a[k]
            block_matvec_add(MD[M_], MU[M_], ML[M_], mix, 1.0, r)
            for k in range(n_dof):
                r[k] *= free[k]
        for i in range(n_node):
            for c in range(6):
                force_prev[i, c] = force[i, c]
        if not reuse or not have_factors[0]:
            for i in range(n_node):
                for x in range(6):
                    for y in range(6):
                        blk = dq[i, x, y] + c_v * dv[i, x, y] + c_q * da[i, x, y]
                        mask = free[6 * i + x] * free[6 * i + y]
                        TD[i, x, y] = JD[i, x, y] - (1 - af) * blk * mask
            if not block_factor(TD, JU, JL, factors, W):
                have_factors[0] = False
                break
            have_factors[0] = True
            for i in range(n_node):
                factored_contact[i] = iterate_contact[i]
            factorisations += 1
            fresh = True
        block_solve(factors, W, JU, r, dx)
        finite = True
        for k in range(n_dof):
            dx[k] = -dx[k]
            if not np.isfinite(dx[k]):
                finite = False
        if not finite:
            break
        step_norm = 0.0
        res_norm = 0.0
        for k in range(n_dof):
            qn[k] += dx[k]
            if free[k] > 0.0:
                step_norm = max(step_norm, abs(dx[k]) / scale[k])
                res_norm = max(res_norm, abs(r[k]))
        if step_norm < tol and res_norm < 1e3 * tol * f_ref:
            converged = True
            break
        if reuse and not fresh and step_norm > REFRESH_RATIO * last:
            have_factors[0] = False  # the kept tangent is too far off: refresh it
        last = step_norm
        fresh = False
    counts[0] = iterations
    counts[1] = factorisations
    for j in range(free_idx.shape[0]):
        qn_free[j] = qn[free_idx[j]]
    if not converged:
        return False
    for k in range(n_dof):
        if not np.isfinite(qn[k]):
            return False
    # the corrector: no load evaluated again (see GeneralizedAlpha.correct)
    for k in range(n_dof):
        an[k] = (qn[k] - q[k] - h * v[k]) * c_a - c_b * a[k]
        vn[k] = v[k] + h * ((1 - ga) * a[k] + ga * an[k])
        mix[k] = (1 - am) * an[k] + am * a[k]
        gn[k] = af * g[k]
    block_matvec_add(MD[M_], MU[M_], ML[M_], mix, 1.0, gn)
    for k in range(n_dof):
        gn[k] *= -free[k] / (1 - af)
    for i in range(n_node):
        in_contact[i] = iterate_contact[i]
    c_err = abs(be - 1.0 / 6.0) * h * h
    err = 0.0
    for j in range(free_idx.shape[0]):
        k = free_idx[j]
        qn_free[j] = qn[k]
        vn_free[j] = vn[k]
        an_free[j] = an[k]
        gn_free[j] = gn[k]
        err = max(err, c_err * abs(an[k] - a[k]) / scale[k])
    error[0] = err
    return True
