r"""Transient dynamics: the time loop of docs/theory.md.

Solves, on the free DOFs,

.. math::

    M \ddot q + (C + \Omega_z(t) G)\dot q + K q = f_s + f_e(q, t) + f_c(q, \dot q, t)
        + f_d(\dot q) - M r\,\ddot\varphi(t),

where ``q`` is the motion *relative to the rigid rotation* φ(t) of the drive: the total
rotation of a section is :math:`\varphi(t) + q_{\theta z}`. φ is negative for the clockwise
rotation of docs/model.md, conventions and follows the start-up ramp :math:`\dot\varphi =
-\Omega\,\tfrac12(1 -
\cos(\pi t / T))` for t < T, −Ω afterwards. Writing the motion relative to φ keeps the
Rayleigh damping ``C = αM + βK`` off the rigid spin (it would otherwise brake the string as a
fluid would), and makes the top's prescribed rotation a homogeneous constraint. ``r`` has 1 on
every θz DOF. ``G`` is the gyroscopic matrix at the nominal spin :math:`\Omega_z = \dot\varphi`.

Loads: :math:`f_s` buoyed weight and WOB; :math:`f_e` the centrifugal load of the mass
eccentricity, :math:`m_i e_i \dot\varphi^2 (\cos\psi_i, \sin\psi_i)` with the section angle
:math:`\psi_i = \psi_{0,i} + \varphi + q_{\theta z,i}`; :math:`f_c` wall contact and friction
(:mod:`bhadyn.physics.contact`, with the total spin :math:`\dot\varphi + \dot q_{\theta z}`);
:math:`f_d`
quadratic fluid drag :math:`-\tfrac12\rho_f C_d D\,|\dot u|\dot u` per unit length.

Each step of the generalised-α scheme (:mod:`bhadyn.solve.integrators`) is solved by Newton's method
with the consistent tangent; the linear systems are banded (half-bandwidth 11 with the DOF
order of :mod:`bhadyn.model.mesh`) and solved by LAPACK's banded LU. A step whose Newton iterations
fail, or in which too many nodes change contact state, is retried at half the step; the step
grows back after a run of good steps. Below ``solver.dt_min`` the run stops with a
:class:`Status` that says what failed and when, keeping everything computed so far.
All values SI.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from bhadyn.fe import System, build_system, interpolate_lateral
from bhadyn.model import DOF_PER_NODE, GRAVITY, TX, TY, TZ, UX, UY, UZ, BHAModel
from bhadyn.physics import wall_contact
from bhadyn.physics.imperfections import rotate_pairs
from bhadyn.solve.integrators import GeneralizedAlpha, integrator
from bhadyn.solve.statics import solve_static

FloatArray = NDArray[np.float64]

__all__ = [
    "Drive",
    "NewtonPolicy",
    "StepPolicy",
    "Status",
    "Solution",
    "simulate",
    "SimulationError",
]

#: Half-bandwidth of the system matrices (two nodes of 6 DOFs per element).
BANDWIDTH = 2 * DOF_PER_NODE - 1
#: Successful steps at a reduced step before it is doubled again.
GROW_AFTER = 8
#: A node's local DOFs, in the order of bhadyn.model.mesh.
LOCAL = np.array([UX, UY, UZ, TX, TY, TZ])
#: Local DOFs that carry wall forces, in the order of bhadyn.physics.contact: ux, uy, uz, θz.
C4 = np.array([0, 1, 2, 5])
#: Local DOFs of the bow's load pairs: ux, uy, θx, θy.
BOW = np.array([0, 1, 3, 4])


class Status(enum.Enum):
    """How a run ended; ``.message`` explains."""

    SUCCESS = "completed"
    STEP_TOO_SMALL = "time step fell below solver.dt_min"
    DIVERGED = "the solution diverged"
    INTERRUPTED = "interrupted by the caller"

    @property
    def message(self) -> str:
        return self.value


class SimulationError(RuntimeError):
    """Raised by ``simulate(..., raise_on_failure=True)``; ``.solution`` keeps the partial run."""

    def __init__(self, message: str, solution: Solution):
        super().__init__(message)
        self.solution = solution


@dataclass(frozen=True)
class Drive:
    """Prescribed rotation of the top: speed Ω (rad/s, clockwise from surface) and ramp T (s)."""

    speed: float
    ramp: float

    def rate(self, t: float) -> float:
        """φ̇ about +z, rad/s (negative: clockwise)."""
        if self.ramp > 0 and t < self.ramp:
            return -self.speed * 0.5 * (1.0 - math.cos(math.pi * t / self.ramp))
        return -self.speed

    def angle(self, t: float) -> float:
        """φ about +z, rad."""
        T = self.ramp
        if T > 0 and t < T:
            return -self.speed * 0.5 * (t - T / math.pi * math.sin(math.pi * t / T))
        return -self.speed * (t - 0.5 * T)

    def accel(self, t: float) -> float:
        """φ̈, rad/s²."""
        T = self.ramp
        if T > 0 and t < T:
            return -self.speed * 0.5 * math.pi / T * math.sin(math.pi * t / T)
        return 0.0


@dataclass(frozen=True)
class NewtonPolicy:
    """Newton stops when the scaled increment and the residual fall below ``tolerance``."""

    tolerance: float = 1e-6
    max_iterations: int = 12


@dataclass(frozen=True)
class StepPolicy:
    """Nominal step ``dt``, floor ``dt_min`` (s) and the tolerated share of nodes that change
    contact state in one step before it is retried at half the step."""

    dt: float = 1e-3
    dt_min: float = 1e-6
    max_contact_change: float = 0.25


@dataclass(frozen=True)
class Solution:
    """A transient run (SI).

    t : output times, shape (n_out,), s
    u : node DOFs at the output times, shape (n_out, n_node, 6), m and rad; θz is the
        *total* rotation of the section (drive plus twist)
    v : node velocities, shape (n_out, n_node, 6), m/s and rad/s (θz: total spin)
    contact_force : wall normal force per node, shape (n_out, n_node), N
    status : how the run ended; ``message`` says more
    stats : steps, rejected steps, Newton iterations, factorisations, wall time
    """

    model: BHAModel
    s: FloatArray
    t: FloatArray
    u: FloatArray
    v: FloatArray
    contact_force: FloatArray
    clearance: FloatArray
    status: Status
    message: str
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    def trajectory(self, s: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(t, x, y) of the centre at ``s`` m from the bit (Hermite interpolation), s and m."""
        x, y = interpolate_lateral(self.s, self.u, s)
        return self.t, x, y


class _Dynamics:
    """The model's maths on the free DOFs, for the time loop (internal)."""

    def __init__(self, system: System):
        self.system = system
        mdl = system.model
        mesh = system.mesh
        free = system.free
        n_free = free.size
        self.n_free = n_free
        # Map global DOF → free index, with fixed DOFs sent to a dummy slot n_free.
        gmap = np.full(system.n_dof, n_free, dtype=np.int64)
        gmap[free] = np.arange(n_free)
        self.gmap = gmap
        nodes = np.arange(mesh.n_node)
        self.node_local = gmap[DOF_PER_NODE * nodes[:, None] + LOCAL[None, :]]  # (n_node, 6)
        self.M = system.reduce(system.M)
        self.K = system.reduce(system.K)
        self.C = system.reduce(system.C)
        self.G = system.reduce(system.G)
        beta = mdl.damping.beta
        self.K_circ = (
            beta * system.reduce(system.K_turned)
            if mdl.damping.internal and beta > 0 and system.K_turned is not None
            else None
        )
        self.f_static = system.f_static[free]
        r = np.zeros(system.n_dof)
        r[TZ::DOF_PER_NODE] = 1.0
        self.m_rot = (system.M @ r)[free]
        c = system.contact
        self.active = np.flatnonzero(c.active)
        self.c_clear = c.clearance[self.active]
        self.c_radius = c.radius[self.active]
        self.c_k = c.stiffness[self.active]
        self.c_d = c.damping[self.active]
        self.mu = mdl.wellbore.friction
        self.v_reg = mdl.wellbore.friction_velocity
        self.me = system.mass_eccentricity if np.any(system.mass_eccentricity) else None
        self.psi0 = system.eccentricity_phase
        self.g_perp = GRAVITY * math.sin(mdl.wellbore.inclination)
        self.bow = system.bow_load if np.any(system.bow_load) else None
        fl = mdl.fluid
        self.drag = (
            0.5 * fl.density * fl.drag_coefficient * mesh.contact_diameter * mesh.tributary_length
            if fl.density > 0 and fl.drag_coefficient > 0
            else None
        )
        # banded positions of each node's local 6×6 block
        i = self.node_local[:, :, None]
        j = self.node_local[:, None, :]
        self.block_valid = (i < n_free) & (j < n_free)
        self.block_rows = np.where(self.block_valid, BANDWIDTH + i - j, 0)
        self.block_cols = np.where(self.block_valid, j, 0)

    def ext(self, x: FloatArray) -> FloatArray:
        out = np.empty(self.n_free + 1)
        out[:-1] = x
        out[-1] = 0.0
        return out

    def forces(
        self,
        q: FloatArray,
        v: FloatArray,
        a: FloatArray | None,
        t: float,
        drive: Drive,
        tangent: bool,
    ) -> tuple[FloatArray, Any, Any, Any, Any]:
        """Nonlinear and time-dependent loads on the free DOFs, and their local tangents
        ∂f/∂q, ∂f/∂q̇, ∂f/∂q̈ as node blocks (n_node, 6, 6); ∂f/∂q̈ is None without mass
        eccentricity."""
        n_node = self.node_local.shape[0]
        qe, ve = self.ext(q), self.ext(v)
        loc_q = qe[self.node_local]  # (n_node, 6): ux, uy, uz, θx, θy, θz(rel)
        loc_v = ve[self.node_local]
        fl = np.zeros((n_node, 6))
        dq = np.zeros((n_node, 6, 6)) if tangent else None
        dv = np.zeros((n_node, 6, 6)) if tangent else None
        da = np.zeros((n_node, 6, 6)) if tangent and self.me is not None else None
        rate = drive.rate(t)
        psi_drive = drive.angle(t)
        res = None
        if self.active.size:
            act = self.active
            res = wall_contact(
                loc_q[act, 0],
                loc_q[act, 1],
                loc_v[act, 0],
                loc_v[act, 1],
                loc_v[act, 2],
                loc_v[act, 5] + rate,
                clearance=self.c_clear,
                radius=self.c_radius,
                stiffness=self.c_k,
                damping=self.c_d,
                friction=self.mu,
                v_reg=self.v_reg,
                tangent=tangent,
            )
            fl[act[:, None], C4[None, :]] += res.force
            if tangent:
                assert dq is not None and dv is not None
                blk = (act[:, None, None], C4[None, :, None], C4[None, None, :])
                dq[blk] += res.d_dq
                dv[blk] += res.d_dv
        if self.bow is not None:
            # f_b(ψ) = R(ψ) f_b(0) on [ux, uy, θx, θy]. The bow's reaction torque on θz (the
            # weight of a bowed rod acting off the axis) is not applied: a node-wise torque
            # f_b'(ψ)·q is not mesh-consistent (docs/theory.md, "Bow").
            psi = psi_drive + loc_q[:, 5]
            fl[:, BOW] += rotate_pairs(self.bow, psi)
            if tangent:
                assert dq is not None
                dq[:, BOW, 5] += rotate_pairs(self.bow, psi + 0.5 * math.pi)
        if self.me is not None:
            me = self.me
            loc_a = self.ext(a)[self.node_local] if a is not None else np.zeros((n_node, 6))
            psi = self.psi0 + psi_drive + loc_q[:, 5]
            w = rate + loc_v[:, 5]
            wdot = drive.accel(t) + loc_a[:, 5]
            cs, sn = np.cos(psi), np.sin(psi)
            ax, ay = loc_a[:, 0], loc_a[:, 1]
            fl[:, 0] += me * (w * w * cs + wdot * sn)
            fl[:, 1] += me * (w * w * sn - wdot * cs)
            fl[:, 5] += me * (ax * sn - ay * cs) - me * self.g_perp * cs
            if tangent:
                assert dq is not None and dv is not None and da is not None
                dq[:, 0, 5] += me * (-w * w * sn + wdot * cs)
                dq[:, 1, 5] += me * (w * w * cs + wdot * sn)
                dq[:, 5, 5] += me * (ax * cs + ay * sn) + me * self.g_perp * sn
                dv[:, 0, 5] += 2 * me * w * cs
                dv[:, 1, 5] += 2 * me * w * sn
                da[:, 0, 5] += me * sn
                da[:, 1, 5] -= me * cs
                da[:, 5, 0] += me * sn
                da[:, 5, 1] -= me * cs
        if self.drag is not None:
            vx, vy = loc_v[:, 0], loc_v[:, 1]
            speed = np.hypot(vx, vy)
            fl[:, 0] -= self.drag * speed * vx
            fl[:, 1] -= self.drag * speed * vy
            if tangent:
                assert dv is not None
                inv = np.where(speed > 0, 1.0 / np.maximum(speed, 1e-300), 0.0)
                cxy = self.drag * inv
                dv[:, 0, 0] -= self.drag * speed + cxy * vx * vx
                dv[:, 0, 1] -= cxy * vx * vy
                dv[:, 1, 0] -= cxy * vx * vy
                dv[:, 1, 1] -= self.drag * speed + cxy * vy * vy
        f = np.zeros(self.n_free + 1)
        np.add.at(f, self.node_local.ravel(), fl.ravel())
        out = f[:-1] + self.f_static - self.m_rot * drive.accel(t)
        return out, dq, dv, da, res

    def loads(
        self,
        q: FloatArray,
        v: FloatArray,
        a: FloatArray | None,
        t: float,
        drive: Drive,
        tangent: bool,
    ) -> tuple[FloatArray, Any, Any, Any, Any]:
        """:meth:`forces` plus the internal damping's circulatory force +βΩ K J q, the
        −βK(q̇ − Ω J q) of the rotating frame seen in fixed axes (its −βK q̇ part is in C,
        its stiffness in the time loop's constant banded matrix): what the time loop needs."""
        out, dq, dv, da, res = self.forces(q, v, a, t, drive, tangent)
        if self.K_circ is not None:
            out = out + drive.rate(t) * (self.K_circ @ q)
        return out, dq, dv, da, res

    def add_blocks(self, ab: FloatArray, block: FloatArray) -> None:
        """ab += local node blocks (n_node, 6, 6), in banded storage."""
        valid = self.block_valid
        ab[self.block_rows[valid], self.block_cols[valid]] += block[valid]


def _settings(model: BHAModel) -> tuple[GeneralizedAlpha, NewtonPolicy, StepPolicy, float]:
    sv = model.solver
    scheme = integrator(sv.integrator, sv.rho_inf)
    return (
        scheme,
        NewtonPolicy(sv.newton_tolerance, sv.newton_max_iterations),
        StepPolicy(sv.dt, sv.dt_min),
        sv.output_interval,
    )


def duration_of(model: BHAModel) -> float:
    """Simulated time of a run, s: ``solver.duration`` or ``solver.revolutions`` turns."""
    sv = model.solver
    if sv.duration is not None:
        return sv.duration
    omega = model.operation.rotary_speed
    if omega <= 0:
        return 2.0
    return model.operation.ramp_time + (sv.revolutions or 10.0) * 2 * math.pi / omega


def simulate(
    model: BHAModel | System,
    *,
    duration: float | None = None,
    scheme: GeneralizedAlpha | None = None,
    newton: NewtonPolicy | None = None,
    steps: StepPolicy | None = None,
    output_interval: float | None = None,
    q0: FloatArray | None = None,
    v0: FloatArray | None = None,
    start_static: bool = True,
    callback: Callable[[float, float, int], bool | None] | None = None,
    raise_on_failure: bool = False,
) -> Solution:
    """Integrate the equations of motion of a model in time.

    Parameters
    ----------
    model : a model or an assembled system
    duration : simulated time, s (default: from ``model.solver``)
    scheme, newton, steps, output_interval : override the model's solver settings
    q0, v0 : initial DOFs and velocities (relative to the drive), shape (n_dof,)
    start_static : start from the static equilibrium (when q0 is None)
    callback : called as ``callback(t, t_end, steps)`` after each output; returning True
        stops the run (``Status.INTERRUPTED``)
    raise_on_failure : raise :class:`SimulationError` instead of returning a failed run

    Returns
    -------
    Solution
        With ``status`` telling how it ended; a failed run keeps what it computed.
    """
    system = model if isinstance(model, System) else build_system(model)
    mdl = system.model
    d_scheme, d_newton, d_steps, d_out = _settings(mdl)
    scheme = scheme or d_scheme
    newton = newton or d_newton
    steps = steps or d_steps
    out_dt = output_interval or d_out
    t_end = duration if duration is not None else duration_of(mdl)
    drive = Drive(mdl.operation.rotary_speed, mdl.operation.ramp_time)
    dyn = _Dynamics(system)
    mesh = system.mesh
    free = system.free
    n_free = free.size
    wall_start = time.perf_counter()

    if q0 is None:
        q0 = solve_static(system).q if start_static else np.zeros(system.n_dof)
    q = np.asarray(q0, dtype=float)[free].copy()
    v = np.zeros(n_free) if v0 is None else np.asarray(v0, dtype=float)[free].copy()
    f_n, _, _, _, res0 = dyn.loads(q, v, None, 0.0, drive, tangent=False)
    Ct = dyn.C + drive.rate(0.0) * dyn.G
    a = spla.splu(dyn.M.tocsc()).solve(f_n - dyn.K @ q - Ct @ v)
    g_n = dyn.K @ q + Ct @ v - f_n  # internal minus external at t_n

    # characteristic scales for the convergence test
    clear = float(np.max(system.contact.clearance)) if system.contact.clearance.size else 0.0
    length_scale = max(clear, 1e-6 * float(mesh.s[-1]))
    local = free % DOF_PER_NODE
    h_min = float(np.min(mesh.length))
    scale = np.where(np.isin(local, [UX, UY, UZ]), length_scale, length_scale / h_min)
    # force scale of the residual test: the static loads, the bow's, or (for a weightless
    # string) the elastic force of a clearance-sized displacement
    k_diag = float(np.max(np.abs(dyn.K.diagonal()))) if n_free else 0.0
    f_ref = max(
        float(np.max(np.abs(dyn.f_static))),
        float(np.max(np.abs(system.bow_load))) if system.bow_load.size else 0.0,
        1e-9 * k_diag * length_scale,
        1e-12,
    )

    t_out: list[float] = []
    u_out: list[FloatArray] = []
    v_out: list[FloatArray] = []
    fc_out: list[FloatArray] = []

    def record(t: float, qf: FloatArray, vf: FloatArray, contact: Any) -> None:
        full_q = np.zeros(system.n_dof)
        full_q[free] = qf
        full_v = np.zeros(system.n_dof)
        full_v[free] = vf
        uq = full_q.reshape(mesh.n_node, DOF_PER_NODE).copy()
        uv = full_v.reshape(mesh.n_node, DOF_PER_NODE).copy()
        uq[:, TZ] += drive.angle(t)
        uv[:, TZ] += drive.rate(t)
        fc = np.zeros(mesh.n_node)
        if contact is not None:
            fc[dyn.active] = contact.normal
        t_out.append(t)
        u_out.append(uq)
        v_out.append(uv)
        fc_out.append(fc)

    record(0.0, q, v, res0)
    t = 0.0
    dt_nom = min(steps.dt, out_dt)
    dt = dt_nom
    next_out = out_dt
    good = 0
    n_steps = n_rejected = n_newton = n_factor = 0
    status = Status.SUCCESS
    message = "completed"
    band_cache: dict[tuple[float, float], FloatArray] = {}
    from bhadyn.fe import to_banded

    def const_band(h: float, rate: float) -> FloatArray:
        key = (h, rate)
        ab = band_cache.get(key)
        if ab is None:
            if len(band_cache) > 64:
                band_cache.clear()
            ca = (1 - scheme.alpha_m) / (scheme.beta * h * h)
            cv = (1 - scheme.alpha_f) * scheme.gamma / (scheme.beta * h)
            J = ca * dyn.M + cv * (dyn.C + rate * dyn.G) + (1 - scheme.alpha_f) * dyn.K
            if dyn.K_circ is not None:
                J = J - (1 - scheme.alpha_f) * rate * dyn.K_circ
            ab = to_banded(J, BANDWIDTH, BANDWIDTH)
            band_cache[key] = ab
        return ab

    prev_contact = res0.in_contact.copy() if res0 is not None else None
    be, ga, am, af = scheme.beta, scheme.gamma, scheme.alpha_m, scheme.alpha_f
    while t < t_end - 1e-12 * t_end:
        h = min(dt, next_out - t, t_end - t)
        if h <= 0:
            h = dt
        t1 = t + h
        rate1 = drive.rate(t1)
        ab0 = const_band(h, rate1)
        # predictor: constant acceleration
        qn = q + h * v + 0.5 * h * h * a
        converged = False
        res = None
        for _it in range(newton.max_iterations):
            n_newton += 1
            an = (qn - q - h * v) / (be * h * h) - (0.5 - be) / be * a
            vn = v + h * ((1 - ga) * a + ga * an)
            f1, dq, dv, da, res = dyn.loads(qn, vn, an, t1, drive, tangent=True)
            r = (
                (1 - am) * (dyn.M @ an)
                + am * (dyn.M @ a)
                + (1 - af) * (dyn.K @ qn + dyn.C @ vn + rate1 * (dyn.G @ vn) - f1)
                + af * g_n
            )
            assert dq is not None and dv is not None
            block = dq + (ga / (be * h)) * dv
            if da is not None:
                block += da / (be * h * h)
            ab = ab0.copy()
            dyn.add_blocks(ab, -(1 - af) * block)
            try:
                dx = -sla.solve_banded((BANDWIDTH, BANDWIDTH), ab, r, check_finite=False)
            except (np.linalg.LinAlgError, ValueError):
                break
            n_factor += 1
            if not np.all(np.isfinite(dx)):
                break
            qn = qn + dx
            if (
                np.max(np.abs(dx) / scale) < newton.tolerance
                and np.max(np.abs(r)) < 1e3 * newton.tolerance * f_ref
            ):
                converged = True
                break
        if converged and not np.all(np.isfinite(qn)):
            converged = False
        if converged and res is not None and prev_contact is not None:
            changed = int(np.count_nonzero(res.in_contact != prev_contact))
            if (
                changed > max(2, steps.max_contact_change * dyn.active.size)
                and h > 4 * steps.dt_min
            ):
                converged = False
        if not converged:
            n_rejected += 1
            dt = h / 2
            good = 0
            if dt < steps.dt_min:
                status = Status.STEP_TOO_SMALL
                message = (
                    f"Newton did not converge at t = {t:.6g} s even with a step of {h:.3g} s "
                    f"(below solver.dt_min = {steps.dt_min:g} s); results up to t = {t:.6g} s "
                    "are kept"
                )
                break
            continue
        # accept
        an = (qn - q - h * v) / (be * h * h) - (0.5 - be) / be * a
        vn = v + h * ((1 - ga) * a + ga * an)
        f1, _, _, _, res = dyn.loads(qn, vn, an, t1, drive, tangent=False)
        g_n = dyn.K @ qn + dyn.C @ vn + rate1 * (dyn.G @ vn) - f1
        q, v, a, t = qn, vn, an, t1
        prev_contact = res.in_contact.copy() if res is not None else None
        n_steps += 1
        if res is not None and np.any(res.gap > np.maximum(dyn.c_clear, 1e-3 * mesh.s[-1])):
            status = Status.DIVERGED
            worst = int(dyn.active[int(np.argmax(res.gap))])
            message = (
                f"diverged at t = {t:.6g} s: node at s = {mesh.s[worst]:.4g} m is "
                f"{res.gap.max():.3g} m into the wall (more than its clearance); the contact "
                "stiffness or the time step may be too large/small — results are kept up to "
                "this time"
            )
            record(t, q, v, res)
            break
        good += 1
        if dt < dt_nom and good >= GROW_AFTER:
            dt = min(dt_nom, 2 * dt)
            good = 0
        if t >= next_out - 1e-9 * out_dt or t >= t_end - 1e-12 * t_end:
            record(t, q, v, res)
            next_out = t + out_dt
            if callback is not None and callback(t, t_end, n_steps):
                status = Status.INTERRUPTED
                message = f"interrupted at t = {t:.6g} s"
                break

    sol = Solution(
        model=mdl,
        s=mesh.s.copy(),
        t=np.asarray(t_out),
        u=np.asarray(u_out),
        v=np.asarray(v_out),
        contact_force=np.asarray(fc_out),
        clearance=system.contact.clearance.copy(),
        status=status,
        message=message,
        stats={
            "steps": n_steps,
            "rejected_steps": n_rejected,
            "newton_iterations": n_newton,
            "factorisations": n_factor,
            "wall_time_s": time.perf_counter() - wall_start,
            "simulated_time_s": t,
            "integrator": scheme.name,
            "alpha_m": scheme.alpha_m,
            "alpha_f": scheme.alpha_f,
            "beta": scheme.beta,
            "gamma": scheme.gamma,
            "dt": steps.dt,
            "dt_min": steps.dt_min,
            "newton_tolerance": newton.tolerance,
            "newton_max_iterations": newton.max_iterations,
            "output_interval": out_dt,
        },
    )
    if raise_on_failure and status is not Status.SUCCESS:
        raise SimulationError(message, sol)
    return sol
