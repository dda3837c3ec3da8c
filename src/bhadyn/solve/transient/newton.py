"""Newton's method on one implicit step, with the consistent tangent.

Iterates on the end-of-step positions from the scheme's predictor until both the scaled
increment and the residual fall below the tolerance (:class:`NewtonPolicy`). A singular
matrix or a non-finite increment ends the attempt unconverged; the step controller decides
what follows.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from bhadyn.physics import ContactForces
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.linear import BandedSolver, LinearSolveError
from bhadyn.solve.transient.scheme import GeneralizedAlpha, State

FloatArray = NDArray[np.float64]

__all__ = ["STEP_ERRORS", "Attempt", "NewtonPolicy", "NewtonStepper", "Stepper"]

#: Errors of the numerics inside a step that end the run with ``Status.FAILED`` (what was
#: computed is kept); anything else is a bug and propagates.
STEP_ERRORS = (ArithmeticError, ValueError, np.linalg.LinAlgError)


@dataclass(frozen=True)
class NewtonPolicy:
    """Newton stops when the scaled increment and the residual fall below ``tolerance``."""

    tolerance: float = 1e-6
    max_iterations: int = 12


@dataclass(frozen=True)
class Attempt:
    """One try at a step of ``h`` s: the end positions ``q``, whether Newton converged, the
    contact forces of the last iterate, and the work done."""

    h: float
    q: FloatArray
    converged: bool
    contact: ContactForces | None
    iterations: int
    factorisations: int
    #: Why the numerics of the step failed (an arithmetic or value error), else None.
    error: str | None = None
    #: The state at the end of the step when Newton converged (the corrector's), else None.
    state: State | None = None
    #: Estimated local error of the step, max |e| / scale over the free DOFs (0 unknown).
    error_norm: float = 0.0


class Stepper:
    """What every stepper shares, the engine's contract ``attempt(state, h) -> Attempt``:
    an error of the numerics (:data:`STEP_ERRORS`) comes back as ``Attempt.error``, and under
    error control the attempt carries its local error estimate. A stepper implements
    :meth:`_iterate` (predictor, Newton iterations, corrector; the estimate of a converged
    step when ``controlled``)."""

    def __init__(
        self,
        scheme: GeneralizedAlpha,
        dyn: Dynamics,
        drive: Drive,
        policy: NewtonPolicy,
        scale: FloatArray,
        force_scale: float,
        *,
        error_control: bool = False,
    ):
        self.scheme = scheme
        self.dyn = dyn
        self.drive = drive
        self.policy = policy
        self.scale = scale
        self.force_scale = force_scale
        self.controlled = error_control

    def attempt(self, state: State, h: float) -> Attempt:
        """Newton iterations for a step of ``h`` s from ``state``, and the corrected end state
        when they converge."""
        try:
            attempt = self._iterate(state, h)
        except STEP_ERRORS as exc:
            why = f"the step from t = {state.t:.6g} s failed: {exc!r}"
            return Attempt(h, state.q, False, None, 0, 0, error=why)
        return attempt

    def _iterate(self, state: State, h: float) -> Attempt:
        raise NotImplementedError


class NewtonStepper(Stepper):
    """Solves the steps of a scheme on a system in NumPy, over the sparse system and banded
    LU (the reference). ``scale`` (per free DOF, m or rad) and ``force_scale`` (N) set the
    convergence test."""

    @cached_property
    def linear(self) -> BandedSolver:
        """The banded iteration matrix and its LU (made at the first step)."""
        return BandedSolver(self.scheme, self.dyn)

    def _iterate(self, state: State, h: float) -> Attempt:
        scheme, dyn, drive, tol = self.scheme, self.dyn, self.drive, self.policy.tolerance
        t1 = state.t + h
        rate1 = drive.rate(t1)
        ab0 = self.linear.constant(h, rate1)
        qn = scheme.predict(state, h)
        converged = False
        res = None
        iterations = factorisations = 0
        for _ in range(self.policy.max_iterations):
            iterations += 1
            an, vn = scheme.kinematics(state, qn, h)
            f1, dq, dv, da, res = dyn.loads(qn, vn, an, t1, drive, tangent=True)
            r = scheme.residual(dyn, state, qn, an, vn, f1, rate1)
            assert dq is not None and dv is not None
            ab = ab0.copy()
            dyn.add_blocks(ab, scheme.block_tangent(h, dq, dv, da))
            try:
                dx = -self.linear.solve(ab, r)
            except LinearSolveError:
                break
            factorisations += 1
            if not np.all(np.isfinite(dx)):
                break
            qn = qn + dx
            if (
                np.max(np.abs(dx) / self.scale) < tol
                and np.max(np.abs(r)) < 1e3 * tol * self.force_scale
            ):
                converged = True
                break
        if converged and not np.all(np.isfinite(qn)):
            converged = False
        end = scheme.correct(dyn, state, qn, h, res) if converged else None
        err = scheme.error_norm(state, end, h, self.scale) if end and self.controlled else 0.0
        return Attempt(
            h, qn, converged, res, iterations, factorisations, state=end, error_norm=err
        )
