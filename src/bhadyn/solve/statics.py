r"""Static equilibrium of the string under gravity, buoyancy and WOB, against the wall.

Solves :math:`K q = f + f_c(q)` for the free DOFs, with ``K`` the elastic plus geometric
stiffness, ``f`` the buoyed weight, the WOB and the bow's load, and :math:`f_c` the
frictionless wall (nothing slides in a static state). Two walls (``numerics.static_wall``):

``rigid`` (default)
    the exact gap constraint :math:`|u_i| \le c_i` with complementary side forces,
    :mod:`bhadyn.solve.static_wall` (interior point, then an active-set Newton polish). Side
    forces, touchdown points and the modes about the wall state need no tuning of a stiffness.
``penalty``
    the one-sided penalty contact of :mod:`bhadyn.physics.contact` with
    ``wellbore.contact_stiffness``: the transient's wall, whose rest state starts a run. The
    equilibrium is the minimum of the convex potential

    .. math::

        \Pi(q) = \tfrac12 q^T K q - f^T q + \sum_i \tfrac12 k_i \langle r_i - c_i\rangle_+^2,

    found by Newton's method with a backtracking (Armijo) line search on Π, started from the
    rigid-wall state with each contact node pushed into the wall by its side force over
    :math:`k_i` (from the straight string, the line search moves the contact front by about a
    node per iteration: hundreds of iterations on fine meshes).

A string whose ``K`` is not positive definite (buckled by WOB, or a mechanism) and that no wall
holds is reported, not hidden. Each result says whether it is a minimum (``stable``): above
the string's buckling load on the wall an equilibrium may balance and still be a saddle (the
string flat in the vertical plane of a horizontal hole), which
:func:`bhadyn.analysis.static_problem` reports.

All values SI; lateral displacements in the docs/model.md, conventions view (x right, y up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from bhadyn.fe import System, build_system
from bhadyn.model import DOF_PER_NODE, TX, TY, UX, UY, BHAModel
from bhadyn.physics import bow_force, wall_contact
from bhadyn.solve.mechanism import MECHANISM_RTOL, is_mechanism
from bhadyn.solve.static_wall import RigidWallError, RigidWallState, solve_rigid_wall
from bhadyn.solve.touchdown import TouchdownRefinement, refine_at_touchdowns
from bhadyn.solve.wall_algebra import is_definite

FloatArray = NDArray[np.float64]
WallModel = Literal["rigid", "penalty", "none"]

__all__ = ["SolverError", "StaticResult", "solve_static", "contact_intervals"]

#: Armijo sufficient-decrease constant and the smallest line-search step.
ARMIJO_C = 1e-4
MIN_STEP = 1e-10


class SolverError(RuntimeError):
    """A solver could not produce a result; the message says what failed and where."""


@dataclass(frozen=True)
class StaticResult:
    """Static equilibrium (SI).

    q : all DOFs, shape (n_dof,), m and rad
    s : node positions from the bit, m
    x, y : lateral displacement per node (docs/model.md, conventions view), m
    side_force : wall normal force per node, N
    side_force_per_length : the same per unit length, N/m
    in_contact : nodes pressed on the wall
    contact_intervals : [from, to] along s of each run of contact nodes, m
    touchdown_from_bit, touchdown_from_top : first and last point in contact, m (None: none)
    reactions : force (N) and moment (N·m) of each support, in x, y, z
    iterations : Newton iterations (interior-point and polish iterations for the rigid wall;
        for the penalty wall, those of its rigid-wall start plus its own)
    wall_model : the wall used: ``rigid``, ``penalty`` or ``none`` (no wall contact possible)
    stable : whether the equilibrium is a minimum of the potential (its stiffness on the DOFs
        free of the wall positive definite); False: it balances but the string does not rest
        there (the axial load exceeds its buckling load, on the wall or off it)
    refinement : how the mesh was refined round the touchdown points on the rigid wall, the
        error left (None: not refined); coarser: the state one halving coarser there
    """

    system: System
    q: FloatArray
    s: FloatArray
    x: FloatArray
    y: FloatArray
    side_force: FloatArray
    side_force_per_length: FloatArray
    in_contact: NDArray[np.bool_]
    contact_intervals: list[tuple[float, float]]
    touchdown_from_bit: float | None
    touchdown_from_top: float | None
    reactions: dict[str, dict[str, list[float]]]
    iterations: int
    wall_model: WallModel = "penalty"
    stable: bool = True
    refinement: TouchdownRefinement | None = None
    coarser: StaticResult | None = None

    @property
    def clearance(self) -> FloatArray:
        return self.system.contact.clearance

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with the keys of ``bhadyn static --json``."""
        return {
            "s_m": self.s.tolist(),
            "x_m": self.x.tolist(),
            "y_m": self.y.tolist(),
            "contact_intervals_m": [list(iv) for iv in self.contact_intervals],
            "touchdown_from_bit_m": self.touchdown_from_bit,
            "touchdown_from_top_m": self.touchdown_from_top,
            "side_force_N": self.side_force.tolist(),
            "side_force_per_length_N_m": self.side_force_per_length.tolist(),
            "reactions": self.reactions,
            "iterations": self.iterations,
            "wall_model": self.wall_model,
            "stable": self.stable,
            "refinement": None if self.refinement is None else self.refinement.to_dict(),
        }


def contact_intervals(s: FloatArray, mask: NDArray[np.bool_]) -> list[tuple[float, float]]:
    """Runs of consecutive True nodes as (s_first, s_last), m."""
    out = []
    i = 0
    n = mask.size
    while i < n:
        if mask[i]:
            j = i
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((float(s[i]), float(s[j])))
            i = j + 1
        else:
            i += 1
    return out


def _contact_terms(
    system: System, q: FloatArray, tangent: bool
) -> tuple[FloatArray, sp.csr_matrix | None, float, Any]:
    """Global contact force, its stiffness (−∂f_c/∂q) and penalty energy at ``q``."""
    c = system.contact
    nodes = np.flatnonzero(c.active)
    n_dof = system.n_dof
    f = np.zeros(n_dof)
    if nodes.size == 0:
        return f, (sp.csr_matrix((n_dof, n_dof)) if tangent else None), 0.0, None
    ux = q[DOF_PER_NODE * nodes + UX]
    uy = q[DOF_PER_NODE * nodes + UY]
    zero = np.zeros(nodes.size)
    res = wall_contact(
        ux,
        uy,
        zero,
        zero,
        zero,
        zero,
        clearance=c.clearance[nodes],
        radius=c.radius[nodes],
        stiffness=c.stiffness[nodes],
        damping=zero,
        friction=0.0,
        v_reg=1.0,
        tangent=tangent,
    )
    f[DOF_PER_NODE * nodes + UX] = res.force[:, 0]
    f[DOF_PER_NODE * nodes + UY] = res.force[:, 1]
    energy = 0.5 * float(np.sum(c.stiffness[nodes] * np.maximum(res.gap, 0.0) ** 2))
    Kc = None
    if tangent:
        assert res.d_dq is not None
        rows = DOF_PER_NODE * nodes[:, None, None] + np.array([UX, UY])[None, :, None]
        cols = DOF_PER_NODE * nodes[:, None, None] + np.array([UX, UY])[None, None, :]
        rows = np.broadcast_to(rows, (nodes.size, 2, 2))
        cols = np.broadcast_to(cols, (nodes.size, 2, 2))
        Kc = sp.coo_matrix(
            (-res.d_dq[:, 0:2, 0:2].ravel(), (rows.ravel(), cols.ravel())), shape=(n_dof, n_dof)
        ).tocsr()
    return f, Kc, energy, res


def solve_static(
    model: BHAModel | System,
    *,
    wall: bool = True,
    q0: FloatArray | None = None,
    wall_model: Literal["rigid", "penalty"] | None = None,
) -> StaticResult:
    """Static equilibrium of a model against the wellbore wall.

    Parameters
    ----------
    model : a model (its mesh refined round the touchdown points on the rigid wall,
        :mod:`bhadyn.solve.touchdown`), or a :class:`~bhadyn.fe.assembly.System` (its own mesh)
    wall : include wall contact
    q0 : initial guess, shape (n_dof,), m and rad; the straight string (rigid wall) or the
        rigid-wall state (penalty wall) when None
    wall_model : ``rigid`` (exact gap constraint) or ``penalty`` (``wellbore.contact_stiffness``,
        the transient's wall); None: ``numerics.static_wall``

    Raises
    ------
    SolverError
        When the stiffness is singular (a mechanism) or Newton does not converge.

    Examples
    --------
    >>> from bhadyn import default_model
    >>> res = solve_static(default_model())
    >>> 0.2 < res.touchdown_from_bit < 0.5
    True
    """
    system = model if isinstance(model, System) else build_system(model, wall=wall)
    mdl = system.model
    kind = mdl.numerics.static_wall if wall_model is None else wall_model
    f_full = system.f_static + bow_force(system, 0.0)  # the bow at its phase at t = 0
    if not (system.wall and np.any(system.contact.active)):
        if is_mechanism(system):  # no wall holds it: refuse before Newton, on any processor
            raise SolverError(
                f"static solve: the supports (boundary.top = {mdl.boundary.top!r}, "
                f"boundary.bit = {mdl.boundary.bit!r}, boundary.bit_axial = "
                f"{mdl.boundary.bit_axial!r}) leave the string free to move as a rigid body "
                "(a mechanism: its stiffness, geometric stiffness of the axial force included, "
                f"holds a rigid motion to less than {MECHANISM_RTOL:g} of its elastic scale), "
                "and no wall holds it; clamp the top or hold the bit"
            )
        q = np.zeros(system.n_dof) if q0 is None else np.array(q0, dtype=float)
        q, iterations = _penalty_newton(system, f_full, q)
        return _static_result(system, q, iterations, "none")
    if kind == "rigid":
        q = np.zeros(system.n_dof) if q0 is None else np.array(q0, dtype=float)
        try:
            state = _rigid(system, f_full, q)
            if isinstance(model, System):  # a system passed in keeps its mesh
                return _rigid_result(system, state)
            system, state, ref = refine_at_touchdowns(system, state, _rigid_from)
            coarser = None if ref is None else _rigid_result(ref.previous, ref.previous_state)
            return replace(_rigid_result(system, state), refinement=ref, coarser=coarser)
        except SolverError:
            # An equilibrium off the wall (a straight string standing in a vertical hole
            # above its buckling load, which the interior point cannot reach) is the same on
            # any wall: the penalty Newton finds it, and the caller judges its stability
            # (bhadyn.analysis.static_problem). Anything touching the wall, or unstable under
            # a lateral load (which pushes it to the wall), keeps the error.
            off_wall = _off_wall_equilibrium(system, f_full)
            if off_wall is None:
                raise
            return off_wall
    iterations = 0
    if q0 is None:
        try:
            start = _rigid(system, f_full, np.zeros(system.n_dof))
        except SolverError:
            q = np.zeros(system.n_dof)  # the penalty Newton may still get there
        else:
            q, iterations = _pressed_in(system, start), start.iterations
    else:
        q = np.array(q0, dtype=float)
    q, more = _penalty_newton(system, f_full, q)
    return _static_result(system, q, iterations + more, "penalty")


def _off_wall_equilibrium(system: System, f_full: FloatArray) -> StaticResult | None:
    """The penalty equilibrium from the straight string when it touches no wall and is either
    stable or under weight and WOB with no lateral part (a vertical hole: the string standing
    straight, or as its bows make it, whose instability the caller reports), else None.

    Unstable under a lateral weight (an inclined or horizontal hole above the buckling load),
    the string does not stay off the wall: the state Newton finds there is a saddle that the
    weight pushes it away from, not a rest state.
    """
    try:
        q, iterations = _penalty_newton(system, f_full, np.zeros(system.n_dof))
    except SolverError:
        return None
    res = _static_result(system, q, iterations, "rigid")
    if np.any(res.in_contact):
        return None
    if not res.stable and _has_lateral_load(system, system.f_static):
        return None
    return res


def _has_lateral_load(system: System, f: FloatArray) -> bool:
    """Whether the load ``f`` (N, N·m) has a lateral part (forces or moments across the hole
    axis) on the free DOFs, beyond round-off of its whole."""
    free = np.zeros(system.n_dof, dtype=bool)
    free[system.free] = True
    local = np.arange(system.n_dof) % DOF_PER_NODE
    lateral = free & np.isin(local, (UX, UY, TX, TY))
    scale = float(np.max(np.abs(f[free]), initial=0.0))
    return bool(np.any(np.abs(f[lateral]) > 1e-12 * scale))


def _rigid(
    system: System, f_full: FloatArray, q0: FloatArray, active0: NDArray[np.bool_] | None = None
) -> RigidWallState:
    mdl = system.model
    try:
        return solve_rigid_wall(
            system,
            f_full,
            q0,
            tol=mdl.numerics.static_tolerance,
            max_iterations=mdl.numerics.static_max_iterations,
            active0=active0,
        )
    except RigidWallError as exc:
        raise SolverError(
            f"static solve on the rigid wall did not converge: {exc} (WOB "
            f"{mdl.operation.wob} N; boundary.top = {mdl.boundary.top!r}, boundary.bit = "
            f"{mdl.boundary.bit!r}). The WOB may exceed the string's buckling load on the "
            "wall, where it has no rest state near the one sought (check with bhadyn "
            "buckling); else raise numerics.static_max_iterations or check the model"
        ) from None


def _rigid_from(system: System, q0: FloatArray, on: NDArray[np.bool_]) -> RigidWallState | None:
    """The rigid-wall state of a refined ``system`` from its coarser mesh's (``q0``, the
    nodes ``on`` the wall), or None where that fails."""
    try:
        return _rigid(system, system.f_static + bow_force(system, 0.0), q0, on)
    except SolverError:
        return None


def _pressed_in(system: System, state: RigidWallState) -> FloatArray:
    """The rigid-wall state with each contact node moved into the wall by F_n / k_i along its
    normal: the penalty equilibrium to first order, m and rad."""
    q = state.q.copy()
    nodes = np.flatnonzero(system.contact.active & state.in_contact)
    k = system.contact.stiffness[nodes]
    for d in (UX, UY):
        q[DOF_PER_NODE * nodes + d] -= state.wall_force[DOF_PER_NODE * nodes + d] / k
    return q


def _penalty_newton(system: System, f_full: FloatArray, q: FloatArray) -> tuple[FloatArray, int]:
    """Newton with an Armijo line search on the penalty potential Π, from ``q``: (q, iterations)."""
    mdl = system.model
    free = system.free
    Kf = system.reduce(system.K)
    ff = f_full[free]
    tol = mdl.numerics.static_tolerance
    f_scale = max(float(np.linalg.norm(ff)), 1e-30)
    length_scale = max(float(np.max(system.contact.clearance)), 1e-6 * mdl.length)

    def potential(qq: FloatArray) -> float:
        qf = qq[free]
        _, _, e_c, _ = _contact_terms(system, qq, tangent=False)
        return float(0.5 * qf @ (Kf @ qf) - ff @ qf + e_c)

    diag_scale = sp.diags(np.abs(Kf.diagonal()) + 1e-30)
    iterations = 0
    converged = False
    step = resid = math.inf
    for iterations in range(1, mdl.numerics.static_max_iterations + 1):  # noqa: B007
        fc, Kc, _, _ = _contact_terms(system, q, tangent=True)
        qf = q[free]
        g = Kf @ qf - ff - fc[free]
        assert Kc is not None
        H = (Kf + system.reduce(Kc)).tocsc()
        # A pivot that is exactly zero (a rigid motion the wall does not hold yet) and a tiny
        # one alike go to the regularised step below: whether the factorisation notices one
        # depends on the processor, so neither may decide the outcome (a mechanism that no
        # wall holds was refused before Newton, bhadyn.solve.mechanism).
        try:
            dq = -spla.splu(H).solve(g)
        except RuntimeError:
            dq = np.full(g.shape, math.nan)
        slope = float(g @ dq) if np.all(np.isfinite(dq)) else math.inf
        # Under a WOB above the free string's Euler load, H is indefinite until the wall takes
        # hold: regularise (Levenberg–Marquardt) until the step descends; the wall bounds Π.
        lam = 0.0
        while slope >= 0:
            if not np.any(system.contact.active) or lam > 1e8:
                raise SolverError(
                    "static solve: the stiffness is not positive definite — the axial load "
                    f"(WOB {mdl.operation.wob} N) exceeds the buckling load of this string, "
                    f"or its supports (boundary.top = {mdl.boundary.top!r}, boundary.bit = "
                    f"{mdl.boundary.bit!r}) leave it free to move as a rigid body"
                    + ("" if np.any(system.contact.active) else ", and no wall holds it")
                )
            lam = 1e-6 if lam == 0.0 else 10.0 * lam
            H_reg = (H + lam * diag_scale).tocsc()
            dq = -spla.splu(H_reg).solve(g)
            slope = float(g @ dq) if np.all(np.isfinite(dq)) else math.inf
        pi0 = potential(q)
        alpha = 1.0
        while True:
            trial = q.copy()
            trial[free] += alpha * dq
            if potential(trial) <= pi0 + ARMIJO_C * alpha * slope or alpha < MIN_STEP:
                break
            alpha *= 0.5
        q = trial
        step = alpha * float(np.max(np.abs(dq)))
        fc_new, _, _, _ = _contact_terms(system, q, tangent=False)
        resid = float(np.linalg.norm(Kf @ q[free] - ff - fc_new[free]))
        if step < tol * length_scale and resid < max(tol, 1e-8) * f_scale * 1e3:
            converged = True
            break
        if resid < 1e-13 * f_scale and alpha == 1.0:
            converged = True
            break
    if not converged:
        raise SolverError(
            f"static solve did not converge in {iterations} Newton iterations "
            f"(last step {step:.3e} m, residual {resid:.3e} N); raise "
            "numerics.static_max_iterations or check the model"
        )
    return q, iterations


def _static_result(
    system: System, q: FloatArray, iterations: int, wall_model: WallModel
) -> StaticResult:
    """The result of a penalty-wall (or wall-free) equilibrium ``q``; stable where the
    Hessian of Π there (K plus the penalty wall's tangent) is positive definite."""
    fc, Kc, _, res = _contact_terms(system, q, tangent=True)
    side = np.zeros(system.mesh.n_node)
    in_contact = np.zeros(system.mesh.n_node, dtype=bool)
    nodes = np.flatnonzero(system.contact.active)
    if res is not None:
        side[nodes] = res.normal
        in_contact[nodes] = res.in_contact
    assert Kc is not None
    stable = is_definite(system.reduce(system.K + Kc))
    return _result(system, q, iterations, wall_model, fc, side, in_contact, stable)


def _rigid_result(system: System, state: RigidWallState) -> StaticResult:
    return _result(
        system,
        state.q,
        state.iterations,
        "rigid",
        state.wall_force,
        state.normal,
        state.in_contact,
        state.stable,
    )


def _result(
    system: System,
    q: FloatArray,
    iterations: int,
    wall_model: WallModel,
    fc: FloatArray,
    side: FloatArray,
    in_contact: NDArray[np.bool_],
    stable: bool,
) -> StaticResult:
    """Assemble the result from the state ``q`` (m, rad), the wall's force on the string ``fc``
    (shape (n_dof,), N) and the side force per node ``side`` (N)."""
    mesh = system.mesh
    per_length = side / mesh.tributary_length
    intervals = contact_intervals(mesh.s, in_contact)
    s_c = mesh.s[in_contact]
    total = float(mesh.s[-1])
    # Reactions: what the supports must supply, R = K q − f − f_c at the constrained DOFs.
    r_full = system.K @ q - system.f_static - bow_force(system, 0.0) - fc
    reactions: dict[str, dict[str, list[float]]] = {}
    for name, node in (("bit", 0), ("top", mesh.n_node - 1)):
        block = r_full[DOF_PER_NODE * node : DOF_PER_NODE * node + 6]
        mask = np.isin(np.arange(DOF_PER_NODE * node, DOF_PER_NODE * node + 6), system.fixed)
        vals = np.where(mask, block, 0.0)
        reactions[name] = {"force_N": vals[:3].tolist(), "moment_Nm": vals[3:].tolist()}
    return StaticResult(
        system=system,
        q=q,
        s=mesh.s.copy(),
        x=q[DOF_PER_NODE * np.arange(mesh.n_node) + UX].copy(),
        y=q[DOF_PER_NODE * np.arange(mesh.n_node) + UY].copy(),
        side_force=side,
        side_force_per_length=per_length,
        in_contact=in_contact,
        contact_intervals=intervals,
        touchdown_from_bit=float(s_c.min()) if s_c.size else None,
        touchdown_from_top=float(total - s_c.max()) if s_c.size else None,
        reactions=reactions,
        iterations=iterations,
        wall_model=wall_model,
        stable=stable,
    )
