"""The compiled step under the engine's contract: :class:`CompiledStepper` is a drop-in for
:class:`~bhadyn.solve.transient.newton.NewtonStepper` (same ``attempt(state, h)``), running
each step in :func:`~bhadyn.solve.transient.compiled_step.newton_kernel`.

It keeps the system in node blocks (:func:`bhadyn.fe.blocks.to_blocks`) over all DOFs, with
the fixed ones held by unit rows; the engine's states stay on the free DOFs. The constant
part of the iteration matrix is kept per (step, spin). With modified Newton on
(``solver.newton = "modified"``) the factors are kept from step to step while the step, the
spin and the set of contact nodes stay the same and the iterations contract.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System, to_blocks
from bhadyn.model import DOF_PER_NODE
from bhadyn.physics import ContactForces
from bhadyn.solve.transient.compiled_step import constant_matrix, newton_kernel
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.newton import Attempt, NewtonPolicy, Stepper
from bhadyn.solve.transient.scheme import GeneralizedAlpha, State

FloatArray = NDArray[np.float64]

__all__ = ["SPIN_TOLERANCE", "CompiledStepper"]

#: Modified Newton keeps its factors while the spin differs by less than this (relative) from
#: the spin they were made at (the start-up ramp changes it every step).
SPIN_TOLERANCE = 0.02


class CompiledStepper(Stepper):
    """Solves the steps of a scheme on a system in compiled code (SI, as NewtonStepper); the
    kernel estimates each step's local error too."""

    def __init__(
        self,
        scheme: GeneralizedAlpha,
        dyn: Dynamics,
        drive: Drive,
        policy: NewtonPolicy,
        scale: FloatArray,
        force_scale: float,
        *,
        modified: bool = False,
        error_control: bool = False,
    ):
        super().__init__(
            scheme, dyn, drive, policy, scale, force_scale, error_control=error_control
        )
        system: System = dyn.system
        self.modified = modified
        n_node, n_dof = system.mesh.n_node, system.n_dof
        self.free = np.ascontiguousarray(system.free, dtype=np.int64)
        mask = np.zeros(n_dof, dtype=bool)
        mask[system.free] = True
        self.free_f = mask.astype(float)
        self.fixed = (~mask).astype(float).reshape(n_node, DOF_PER_NODE)
        zero = system.K * 0.0
        circ = (
            system.model.damping.beta * system.K_turned
            if dyn.K_circ is not None and system.K_turned is not None
            else zero
        )
        blocks = [
            to_blocks(A, n_node, mask) for A in (system.M, system.K, system.C, system.G, circ)
        ]
        self.MD = np.ascontiguousarray(np.stack([b.D for b in blocks]))
        self.MU = np.ascontiguousarray(np.stack([b.U for b in blocks]))
        self.ML = np.ascontiguousarray(np.stack([b.L for b in blocks]))
        self.m_rot = system.drive_inertia * self.free_f
        self.f_static = system.f_static * self.free_f
        c = system.contact
        self.active = c.active.copy()
        self.clearance, self.radius = c.clearance.copy(), c.radius.copy()
        self.stiffness, self.damping = c.stiffness.copy(), c.damping.copy()
        self.bow = np.ascontiguousarray(
            system.bow_load if system.bow_load.size else np.zeros((n_node, 4))
        )
        self.me = (system.mass_eccentricity if dyn.me is not None else np.zeros(n_node)).astype(
            float
        )
        self.psi0 = np.asarray(
            system.eccentricity_phase if system.eccentricity_phase.size else np.zeros(n_node),
            dtype=float,
        )
        self.drag = dyn.drag if dyn.drag is not None else np.zeros(n_node)
        full_scale = np.ones(n_dof)
        full_scale[system.free] = scale
        self.full_scale = full_scale  # all DOFs, for the kernel; self.scale: free DOFs
        self.coeffs = np.array([scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma])
        self.JD = np.zeros((n_node, 6, 6))
        self.JU = np.zeros((max(n_node - 1, 0), 6, 6))
        self.JL = np.zeros_like(self.JU)
        self.SD = np.zeros((2, n_node, 6, 6))
        self.SU = np.zeros((2, max(n_node - 1, 0), 6, 6))
        self.SL = np.zeros_like(self.SU)
        self.key: tuple[float, float] | None = None
        self.factors = np.zeros((n_node, 6, 6))
        self.W = np.zeros_like(self.JU)
        self.have_factors = np.zeros(1, dtype=bool)
        self.factored_contact = np.zeros(n_node, dtype=bool)
        self.factor_key: tuple[float, float] | None = None
        self.act_idx = np.flatnonzero(self.active)
        idx = self.act_idx
        contiguous = idx.size > 0 and bool(np.all(np.diff(idx) == 1))
        # a slice when the contact nodes are a contiguous run (cheaper than fancy indexing)
        self.act_slice: slice | NDArray[np.int64] = (
            slice(int(idx[0]), int(idx[-1]) + 1) if contiguous else idx
        )
        self._no_force = np.zeros((self.act_idx.size, 4))
        self.counts = np.zeros(2, dtype=np.int64)
        self.error = np.zeros(1)
        self.work = np.zeros((13, n_dof))
        self.blocks = np.zeros((4, n_node, 6, 6))
        self._nodes = [np.zeros(n_node) for _ in range(2)]
        self._flags = [np.zeros(n_node, dtype=bool) for _ in range(2)]

    def _constant(self, h: float, rate: float) -> None:
        """The constant matrices for a step ``h`` (s) at spin ``rate`` (rad/s). Modified Newton
        keeps its factors through a change of spin of less than ``SPIN_TOLERANCE`` (relative)
        since they were made, and through step changes at rounding level."""
        key = (h, rate)
        if key != self.key:
            if self.modified and self.factor_key is not None:
                h0, rate0 = self.factor_key
                same_h = abs(h - h0) <= 1e-9 * h0
                same_rate = abs(rate - rate0) <= SPIN_TOLERANCE * max(abs(rate0), 1e-300)
                if not (same_h and same_rate):
                    self.have_factors[0] = False
            else:
                self.have_factors[0] = False
            ca, cv, ck = self.scheme.matrix_coefficients(h)
            constant_matrix(
                self.MD,
                self.MU,
                self.ML,
                ca,
                cv,
                ck,
                rate,
                self.fixed,
                self.JD,
                self.JU,
                self.JL,
                self.SD,
                self.SU,
                self.SL,
            )
            self.key = key

    def _contact(
        self, normal: FloatArray, gap: FloatArray, flags: NDArray[np.bool_]
    ) -> ContactForces:
        """The contact state on the contact nodes (the forces themselves are not kept)."""
        act = self.act_slice
        return ContactForces(
            self._no_force, normal[act].copy(), gap[act].copy(), flags[act].copy(), None, None
        )

    def _iterate(self, state: State, h: float) -> Attempt:
        t1 = state.t + h
        rate, psi, accel = self.drive.rate(t1), self.drive.angle(t1), self.drive.accel(t1)
        self._constant(h, rate)
        n_free = self.free.size
        qn, vn, an, gn = np.empty((4, n_free))
        normal, gap = self._nodes
        flags, iterate = self._flags
        had = bool(self.have_factors[0])
        ok = newton_kernel(
            state.q,
            state.v,
            state.a,
            state.g,
            self.free,
            h,
            rate,
            psi,
            accel,
            self.coeffs,
            self.MD,
            self.MU,
            self.ML,
            self.JD,
            self.JU,
            self.JL,
            self.SD,
            self.SU,
            self.SL,
            self.free_f,
            self.f_static,
            self.m_rot,
            self.active,
            self.clearance,
            self.radius,
            self.stiffness,
            self.damping,
            self.dyn.mu,
            self.dyn.v_reg,
            self.bow,
            self.me,
            self.psi0,
            self.dyn.g_perp,
            self.drag,
            self.full_scale,
            self.policy.tolerance,
            self.force_scale,
            self.policy.max_iterations,
            self.modified,
            self.factors,
            self.W,
            self.have_factors,
            self.factored_contact,
            qn,
            vn,
            an,
            gn,
            normal,
            gap,
            flags,
            iterate,
            self.counts,
            self.work,
            self.blocks,
            self.error,
        )
        if self.modified and self.have_factors[0] and not had:
            self.factor_key = self.key
        iterations, factorisations = int(self.counts[0]), int(self.counts[1])
        # the end state's contact is the last iterate's (see GeneralizedAlpha.correct)
        contact = self._contact(normal, gap, iterate) if self.act_idx.size else None
        end = State(t1, qn, vn, an, gn, contact) if ok else None
        err = float(self.error[0]) if ok and self.controlled else 0.0
        return Attempt(h, qn, ok, contact, iterations, factorisations, state=end, error_norm=err)
