r"""Static equilibrium against a rigid wall: the gap constraint held exactly.

At each contact node ``i`` the wall is the circle of radius :math:`c_i` (the radial
clearance) about the hole axis, and the lateral displacement :math:`u_i = (u_x, u_y)` must
stay inside it. Frictionless, the equilibrium is the minimiser of

.. math::

    \min_q\ \Pi(q) = \tfrac12 q^T K q - f^T q \quad\text{s.t.}\quad
    h_i(q) = \frac{|u_i|^2 - c_i^2}{2 c_i} \le 0,

whose Karush–Kuhn–Tucker conditions are equilibrium and complementarity:

.. math::

    K q - f + \sum_i z_i \nabla h_i = 0,\qquad h_i \le 0,\quad z_i \ge 0,\quad z_i h_i = 0.

:math:`\nabla h_i = u_i / c_i` on the node's ``(ux, uy)``, so on the wall (:math:`|u_i| = c_i`)
the wall's force on the string is :math:`-z_i n_i` and :math:`z_i = F_n` is the side force, N.
The squared form of the gap is smooth at the axis (:math:`|u_i| - c_i` is not), convex, and
within :math:`O(\delta^2/c)` of the radial gap :math:`\delta = |u_i| - c_i` near the wall.

Two stages:

1. a primal–dual interior-point method with Mehrotra's predictor–corrector ([1], §14.2 and
   §19; [2]) drives the barrier parameter :math:`\mu = \overline{z_i s_i}` (slack
   :math:`s_i = -h_i > 0`) to zero. Its iteration count hardly depends on the mesh (tens of
   iterations for 100 to 2,000 elements, docs/static_wall.md), where Newton on a penalty
   potential moves the contact front by about a node per iteration;
2. an active-set Newton polish ([3]: the primal–dual active-set method as a semismooth Newton
   method) on the nodes the interior point found on the wall: Newton on the equality
   constrained problem :math:`h_i = 0` (i in the set), then the set is corrected (drop
   :math:`z_i < 0`, add :math:`h_i > 0`) until complementarity holds exactly.

Each interior-point step solves one banded symmetric system (the beam's stiffness plus 2×2
blocks at the contact nodes) by Cholesky. Where it is not positive definite (WOB above the
free string's buckling load, before the wall takes hold) a multiple of its diagonal is added
until it is (the inertia correction of [1], §19.3). The shift hides an indefinite system, so
the converged state is tested apart: it is a minimum (``stable``) only where the reduced
Hessian :math:`T^T(K + \sum_i z_i/c_i)T` on the final active set is positive definite (the
nodes on the wall held radially, each with the tangential pendulum stiffness :math:`z_i/c_i`
of its side force). Above the string's buckling load on the wall it is not: the state found
(e.g. the string flat in the vertical plane of a horizontal hole) balances but is a saddle,
and the string rests buckled elsewhere. Nodes of zero clearance (a full-gauge bit free
laterally) are held on the axis, and their side force is the lateral force the wall must
supply there.

References: [1] J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer (2006).
[2] S. Mehrotra, On the implementation of a primal-dual interior point method, *SIAM J. Optim.*
2 (1992) 575–601. [3] M. Hintermüller, K. Ito, K. Kunisch, The primal-dual active set strategy
as a semismooth Newton method, *SIAM J. Optim.* 13 (2002) 865–888.

All values SI: displacements m and rad, forces N and N·m.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import cho_solve_banded

from bhadyn.fe import System
from bhadyn.model import DOF_PER_NODE, UX, UY
from bhadyn.solve.wall_algebra import _upper_banded, banded_cholesky, is_definite, tangent_map

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["FORCE_RTOL", "RigidWallState", "solve_rigid_wall"]

#: Fraction of the distance to the boundary (s = 0 or z = 0) an interior-point step may go.
BOUNDARY_FRACTION = 0.995
#: The interior point hands over to the active-set polish once μ falls below this share of
#: (side force scale × clearance). Near a touchdown point the gap grows as the cube of the
#: distance, so the node just short of it has a gap of ~1e-7 c at 1,000 elements: only a μ
#: far below that separates it from the nodes on the wall (at 1e-12 the polish needed up to
#: 60 iterations to correct the set at 2,000 elements, at 1e-18 at most 6).
HANDOVER_MU = 1e-18
#: ... with the equilibrium and gap residuals below this share of the loads and clearances
#: (the polish makes them exact).
HANDOVER_RESIDUAL = 1e-6
#: Smallest and largest diagonal shift (× |diag K|) of the inertia correction.
SHIFT_MIN, SHIFT_MAX = 1e-10, 1e4
#: Most corrections of the active set in the polish.
MAX_SET_CHANGES = 30
#: Largest polish step (× clearance) that may count as round-off (it stopped shrinking).
ROUNDOFF_STEP = 1e-6
#: A node is in contact where its side force exceeds this share of the side force scale (the
#: RMS lateral load per contact node) and its own round-off; a node on the wall with less is
#: free, its force zero. A millionth of a node's share of the weight: far above round-off
#: (1e-14 of it), far below any force the string's weight or WOB puts on a node.
FORCE_RTOL = 1e-6


class RigidWallError(RuntimeError):
    """The rigid-wall solve failed; the message says how (turned into a SolverError)."""


@dataclass(frozen=True)
class RigidWallState:
    """Equilibrium against the rigid wall.

    q : all DOFs, shape (n_dof,), m and rad
    wall_force : force of the wall on the string, shape (n_dof,), N (on ux, uy only)
    normal : side force per node, shape (n_node,), N (≥ 0)
    in_contact : nodes pressed on the wall, shape (n_node,)
    iterations : interior-point plus polish iterations
    stable : whether the state is a minimum (the reduced Hessian on its active set is
        positive definite); False above the string's buckling load on the wall
    """

    q: FloatArray
    wall_force: FloatArray
    normal: FloatArray
    in_contact: NDArray[np.bool_]
    iterations: int
    stable: bool = True


@dataclass(frozen=True)
class _Problem:
    """The reduced problem: unknowns W (free DOFs less those held on the axis)."""

    W: IntArray
    H0: sp.csr_matrix
    b: FloatArray
    ring: IntArray  # contact nodes with clearance > 0
    ix: IntArray  # their ux, uy positions in W
    iy: IntArray
    c: FloatArray  # their clearances, m
    held: IntArray  # contact nodes of zero clearance (held on the axis)
    z_ref: float  # side force scale, N
    f_scale: float  # residual scale, N

    @property
    def c_max(self) -> float:
        return float(np.max(self.c))


def _problem(system: System, K: sp.csr_matrix, f: FloatArray) -> _Problem:
    con = system.contact
    nodes = np.flatnonzero(con.active) if system.wall else np.zeros(0, dtype=np.int64)
    held = nodes[con.clearance[nodes] <= 0.0]
    drop = np.r_[DOF_PER_NODE * held + UX, DOF_PER_NODE * held + UY]
    W = np.setdiff1d(system.free, drop).astype(np.int64)
    pos = np.full(system.n_dof, -1, dtype=np.int64)
    pos[W] = np.arange(W.size)
    ring = nodes[con.clearance[nodes] > 0.0]
    ix, iy = pos[DOF_PER_NODE * ring + UX], pos[DOF_PER_NODE * ring + UY]
    keep = (ix >= 0) & (iy >= 0)  # a node whose lateral DOFs are supported cannot touch
    ring, ix, iy = ring[keep], ix[keep], iy[keep]
    H0 = K.tocsr()[W][:, W].tocsr()
    b = f[W]
    lateral = np.hypot(b[ix], b[iy]) if ring.size else np.zeros(0)
    b_norm = float(np.linalg.norm(b))
    z_ref = float(np.sqrt(np.mean(lateral**2))) if ring.size else 0.0
    z_ref = max(z_ref, 1e-9 * b_norm / max(np.sqrt(ring.size), 1.0), 1e-30)
    return _Problem(W, H0, b, ring, ix, iy, con.clearance[ring], held, z_ref, max(b_norm, z_ref))


class _Banded:
    """Upper banded storage of H0 plus the contact blocks, factorised by Cholesky."""

    def __init__(self, H0: sp.csr_matrix, ix: IntArray, iy: IntArray) -> None:
        pair = int(np.max(np.abs(iy - ix))) if ix.size else 0
        self.base, width = _upper_banded(H0, min_width=pair)
        self.u = width
        self.diag = np.abs(H0.diagonal()) + 1e-300
        lo, hi = np.minimum(ix, iy), np.maximum(ix, iy)
        self.off = (width + lo - hi, hi)
        self.ix, self.iy = ix, iy

    def factor(
        self, dxx: FloatArray, dxy: FloatArray, dyy: FloatArray, shifts: bool = True
    ) -> FloatArray:
        """Cholesky factor of H0 + the blocks [[dxx, dxy], [dxy, dyy]], shifted if needed
        (``shifts``; without, an indefinite matrix raises)."""
        ab = self.base.copy()
        u = self.u
        ab[u, self.ix] += dxx
        ab[u, self.iy] += dyy
        ab[self.off] += dxy
        return _shifted_cholesky(
            ab,
            u,
            self.diag,
            shifts=shifts,
            message="the stiffness is singular or not positive definite even with the wall "
            "holding the string (a mechanism, or an axial load above the buckling load "
            "of the string on the wall)",
        )

    def solve(self, cb: FloatArray, rhs: FloatArray) -> FloatArray:
        return np.asarray(cho_solve_banded((cb, False), rhs, check_finite=False))


def _max_step(v: FloatArray, dv: FloatArray) -> float:
    """Largest α ≤ 1 with v + α dv ≥ 0 (v > 0)."""
    neg = dv < 0
    return float(min(1.0, np.min(-v[neg] / dv[neg]))) if np.any(neg) else 1.0


def _interior_point(
    p: _Problem, x: FloatArray, max_iterations: int
) -> tuple[FloatArray, FloatArray, FloatArray, int]:
    """Mehrotra predictor–corrector to μ ≤ HANDOVER_MU·z_ref·c̄: returns x, s, z, iterations."""
    band = _Banded(p.H0, p.ix, p.iy)
    c = p.c
    ux, uy = x[p.ix], x[p.iy]
    h = (ux * ux + uy * uy - c * c) / (2 * c)
    s = np.maximum(-h, 1e-2 * c)
    z = np.full(c.size, p.z_ref)
    mu_goal = HANDOVER_MU * p.z_ref * float(np.mean(c))
    for it in range(1, max_iterations + 1):
        rd = p.H0 @ x - p.b
        rd[p.ix] += z * ux / c
        rd[p.iy] += z * uy / c
        rp = h + s
        mu = float(np.mean(z * s))
        if (
            mu <= mu_goal
            and np.linalg.norm(rd) <= HANDOVER_RESIDUAL * p.f_scale
            and np.max(np.abs(rp) / c) <= HANDOVER_RESIDUAL
        ):
            return x, s, z, it - 1
        if not mu > 0.0:  # z s underflowed (or is NaN) short of equilibrium: no way on
            raise RigidWallError(f"the interior-point iteration stalled after {it - 1}")
        w = z / s  # the barrier's weight on the linearised gap
        cb = band.factor(
            z / c + w * ux * ux / (c * c), w * ux * uy / (c * c), z / c + w * uy * uy / (c * c)
        )

        state = (x, s, z)
        _, ds_a, dz_a = _direction(p, band, cb, state, rd, rp, z * s)
        a_aff = min(_max_step(s, ds_a), _max_step(z, dz_a))
        mu_aff = float(np.mean((s + a_aff * ds_a) * (z + a_aff * dz_a)))
        sigma = min(1.0, (mu_aff / mu) ** 3)
        dx, ds, dz = _direction(p, band, cb, state, rd, rp, z * s + ds_a * dz_a - sigma * mu)
        alpha = BOUNDARY_FRACTION * min(_max_step(s, ds), _max_step(z, dz))
        alpha = min(alpha, 1.0)
        x = x + alpha * dx
        s = s + alpha * ds
        z = z + alpha * dz
        ux, uy = x[p.ix], x[p.iy]
        h = (ux * ux + uy * uy - c * c) / (2 * c)
    raise RigidWallError(f"the interior-point iteration did not converge in {max_iterations}")


def _direction(
    p: _Problem,
    band: _Banded,
    cb: FloatArray,
    state: tuple[FloatArray, FloatArray, FloatArray],
    rd: FloatArray,
    rp: FloatArray,
    rc: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Newton direction (dx, ds, dz) of the interior point for the complementarity residual
    ``rc`` = z s − σμ (+ the corrector), with dz and ds eliminated ([1], §19.1)."""
    x, s, z = state
    c, ux, uy = p.c, x[p.ix], x[p.iy]
    coef = (z * rp - rc) / s
    rhs = -rd
    rhs[p.ix] -= coef * ux / c
    rhs[p.iy] -= coef * uy / c
    dx = band.solve(cb, rhs)
    gdx = (ux * dx[p.ix] + uy * dx[p.iy]) / c
    return dx, -rp - gdx, (z / s) * (gdx + rp) - rc / s


def _shifted_cholesky(
    ab: FloatArray, u: int, diag: FloatArray, *, shifts: bool, message: str
) -> FloatArray:
    """Banded Cholesky factor of ``ab`` (upper storage, half-bandwidth ``u``), adding
    SHIFT_MIN, 10 SHIFT_MIN, … times ``diag`` to the diagonal until it succeeds (``shifts``;
    without, or past SHIFT_MAX, :class:`RigidWallError` with ``message``)."""
    shift = 0.0
    while True:
        trial = ab if shift == 0.0 else ab + 0.0
        if shift:
            trial[u] += shift * diag
        if (factor := banded_cholesky(trial)) is not None:
            return factor
        shift = SHIFT_MIN if shift == 0.0 else 10.0 * shift
        if shift > SHIFT_MAX or not shifts:
            raise RigidWallError(message)


def _factor_sparse(H: sp.spmatrix) -> tuple[FloatArray, int]:
    """Banded Cholesky factor of the symmetric sparse ``H`` (diagonal shift as in _Banded)."""
    ab, width = _upper_banded(H)
    diag = np.abs(ab[width]) + 1e-300
    message = "the stiffness on the active set is not positive definite"
    return _shifted_cholesky(ab, width, diag, shifts=True, message=message), width


def _on_wall(p: _Problem, x: FloatArray, A: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Move the nodes ``A`` radially onto the wall; returns x and their normals (nx, ny)."""
    ux, uy = x[p.ix[A]], x[p.iy[A]]
    r = np.hypot(ux, uy)
    down = r <= 0.0  # on the axis: any normal will do, the Newton step turns it
    r = np.where(down, 1.0, r)
    nx, ny = np.where(down, 0.0, ux / r), np.where(down, -1.0, uy / r)
    x = x.copy()
    x[p.ix[A]], x[p.iy[A]] = p.c[A] * nx, p.c[A] * ny
    return x, nx, ny


def _wall_forces(
    p: _Problem, x: FloatArray, A: IntArray, nx: FloatArray, ny: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Side forces z = −n·(H0 x − b) of the nodes ``A`` (N), and their round-off (N)."""
    r = p.H0 @ x - p.b
    ia, ja = p.ix[A], p.iy[A]
    # Round-off of a computed residual: ε × Σ|H_ij x_j| (the terms 12 EI/h³ × c cancel).
    scale = abs(p.H0) @ np.abs(x) + np.abs(p.b)
    noise = 64 * np.finfo(float).eps * np.hypot(scale[ia], scale[ja])
    return -(nx * r[ia] + ny * r[ja]), noise


def _tangent_system(
    p: _Problem, x: FloatArray, A: IntArray, nx: FloatArray, ny: FloatArray
) -> tuple[sp.csr_matrix, sp.csr_matrix, FloatArray]:
    """At ``x`` with the nodes ``A`` on the wall (normals nx, ny): the map T from the reduced
    coordinates (one tangential coordinate per active node, at its ux place), the reduced
    Hessian Tᵀ(K + Σ z_i/c_i I)T and gradient Tᵀ(K x − b)."""
    n = p.W.size
    ia, ja = p.ix[A], p.iy[A]
    z, _ = _wall_forces(p, x, A, nx, ny)
    T = tangent_map(n, ia, ja, nx, ny)
    curv = np.zeros(n)
    curv[ia], curv[ja] = z / p.c[A], z / p.c[A]
    Hr = (T.T @ (p.H0 + sp.diags(curv)) @ T).tocsr()
    return T, Hr, np.asarray(T.T @ (p.H0 @ x - p.b))


def _set_newton(
    p: _Problem, x: FloatArray, A: IntArray, tol: float, budget: int
) -> tuple[FloatArray, int]:
    """Newton on the manifold |u_i| = c_i (i in A), in the tangential coordinates of the
    active nodes (null-space method, [1] §15.2): each step solves the banded reduced system
    Tᵀ(K + Σ z_i/c_i I)T d = −Tᵀ(K x − b) and moves the nodes back onto the wall."""
    x, nx, ny = _on_wall(p, x, A)
    used = 0
    previous = np.inf
    for used in range(1, budget + 1):  # noqa: B007
        T, Hr, gr = _tangent_system(p, x, A, nx, ny)
        cb, _ = _factor_sparse(Hr)
        d = T @ np.asarray(cho_solve_banded((cb, False), -gr, check_finite=False))
        x, nx, ny = _on_wall(p, x + d, A)
        step = float(np.max(np.abs(np.r_[d[p.ix], d[p.iy]]), initial=0.0)) / p.c_max
        # Converged below the tolerance, or at round-off: a step that no longer shrinks
        # (Newton's steps fall quadratically until the round-off of K x, ~1e-8 of the
        # clearance at 2,000 elements, where each step is noise of the same size).
        if step <= tol or (step <= ROUNDOFF_STEP and step >= 0.5 * previous):
            return x, used
        previous = step
    raise RigidWallError("the active-set Newton iteration did not converge")


def _polish(
    p: _Problem, x: FloatArray, active: NDArray[np.bool_], tol: float, budget: int
) -> tuple[FloatArray, FloatArray, int, bool]:
    """Active-set Newton: exact KKT point. Returns x, z (0 off the set), iterations and
    whether it is a minimum (the reduced Hessian on the final set positive definite)."""
    used = 0
    seen: set[bytes] = set()
    for _ in range(MAX_SET_CHANGES):
        seen.add(active.tobytes())
        A = np.flatnonzero(active)
        x, it = _set_newton(p, x, A, tol, max(budget - used, 1))
        used += it
        _, nx, ny = _on_wall(p, x, A)
        zA, noise = _wall_forces(p, x, A, nx, ny)
        z = np.zeros(p.c.size)
        z[A] = zA
        gap = (np.hypot(x[p.ix], x[p.iy]) - p.c) / p.c
        wrong_sign = np.zeros(p.c.size, dtype=bool)
        wrong_sign[A] = zA < -np.maximum(noise, tol * p.z_ref)
        through = ~active & (gap > tol)
        if not np.any(wrong_sign) and not np.any(through):
            stable = is_definite(_tangent_system(p, x, A, nx, ny)[1])
            # In contact: a side force above its round-off and FORCE_RTOL of the force scale;
            # a node on the wall below that is free, its force zero (not a bare z > 0).
            carried = np.zeros(p.c.size, dtype=bool)
            carried[A] = zA > np.maximum(noise, FORCE_RTOL * p.z_ref)
            return x, np.where(carried, z, 0.0), used, stable
        # The primal–dual active-set rule [3] (keep z + ρ h > 0) adds every node through the
        # wall, but drops a node pulling on the wall only at an end of a run of nodes on the
        # wall: a beam held at a node short of its touchdown point pulls there and pushes and
        # pulls, alternating and decaying, at the nodes beyond, which stay in contact once
        # the end node goes.
        ends = active & ~(np.r_[active[1:], False] & np.r_[False, active[:-1]])
        drop = wrong_sign & ends
        if not np.any(drop):
            drop = np.zeros_like(active)
            drop[np.argmin(np.where(wrong_sign, z / np.maximum(p.z_ref, 1e-300), np.inf))] = True
            drop &= wrong_sign
        new = (active & ~drop) | through
        if new.tobytes() in seen:
            raise RigidWallError("the active set cycles")
        active = new
    raise RigidWallError("the active set did not settle")


def solve_rigid_wall(
    system: System,
    f: FloatArray,
    q0: FloatArray,
    *,
    tol: float,
    max_iterations: int,
    active0: NDArray[np.bool_] | None = None,
) -> RigidWallState:
    """Equilibrium of ``K q = f + f_wall`` with the rigid, frictionless wall.

    Parameters
    ----------
    system : the assembled system (its ``K`` and contact nodes)
    f : external load, shape (n_dof,), N and N·m (weight, WOB, bow)
    q0 : initial guess, shape (n_dof,), m and rad (may lie outside the wall)
    tol : relative tolerance of the equilibrium and of the gap (× clearance)
    max_iterations : bound on interior-point plus polish iterations
    active0 : nodes on the wall at the start, shape (n_node,), with ``q0`` near the
        equilibrium (a refined mesh started from its coarser one's state): where the
        interior point fails (elements far shorter than the rest, where the node short of a
        touchdown point lies within ~1e-9 of the clearance of the wall), the active-set
        polish alone from there (None: the interior point's failure is the error)

    Raises
    ------
    RigidWallError
        When an iteration does not converge or the stiffness is not definite.
    """
    p = _problem(system, system.K, f)
    n_node = system.mesh.n_node
    x = np.asarray(q0, dtype=float)[p.W].copy()
    if p.ring.size:
        try:
            # with a fallback, an interior point that breaks down (z / s overflowing) fails
            # quietly into it
            with np.errstate(all="ignore") if active0 is not None else nullcontext():
                x_ip, s, z, it_ip = _interior_point(p, x, max_iterations)
        except RigidWallError:
            if active0 is None:
                raise
            # on a fine refined mesh: the polish alone, from the coarser mesh's state
            x, z, iterations, stable = _polish(
                p, x, np.asarray(active0)[p.ring].copy(), tol, max_iterations
            )
        else:
            active = s * p.z_ref < z * p.c
            x, z, it_pol, stable = _polish(p, x_ip, active, tol, max(max_iterations - it_ip, 1))
            iterations = it_ip + it_pol
    else:
        band = _Banded(p.H0, p.ix, p.iy)
        cb = band.factor(np.zeros(0), np.zeros(0), np.zeros(0), shifts=False)
        x = band.solve(cb, p.b)
        z = np.zeros(0)
        iterations, stable = 1, True  # factorised without a shift: definite
    q = np.asarray(q0, dtype=float).copy()
    q[p.W] = x
    q[np.r_[DOF_PER_NODE * p.held + UX, DOF_PER_NODE * p.held + UY]] = 0.0
    wall_force = np.zeros(system.n_dof)
    normal = np.zeros(n_node)
    ux, uy = x[p.ix], x[p.iy]
    r = np.hypot(ux, uy)
    wall_force[p.W[p.ix]] = -z * ux / p.c
    wall_force[p.W[p.iy]] = -z * uy / p.c
    normal[p.ring] = z * r / p.c
    if p.held.size:
        hx, hy = DOF_PER_NODE * p.held + UX, DOF_PER_NODE * p.held + UY
        resid = system.K @ q - f  # what the wall must supply where it holds the node
        scale = abs(system.K) @ np.abs(q) + np.abs(f)  # its round-off, as in _wall_forces
        noise = 64 * np.finfo(float).eps * np.hypot(scale[hx], scale[hy])
        force = np.hypot(resid[hx], resid[hy])
        carried = force > np.maximum(noise, FORCE_RTOL * p.z_ref)
        wall_force[hx] = np.where(carried, resid[hx], 0.0)
        wall_force[hy] = np.where(carried, resid[hy], 0.0)
        normal[p.held] = np.where(carried, force, 0.0)
    # z is zero off contact (below its tolerance too, _polish): in contact is z > 0 exactly
    return RigidWallState(q, wall_force, normal, normal > 0.0, iterations, stable)
