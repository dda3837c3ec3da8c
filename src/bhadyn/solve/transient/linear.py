"""The linear algebra of a Newton step: the banded iteration matrix and its solve.

The constant part of the iteration matrix, c_M M + c_C (C + Ω G) + c_K (K − Ω K_circ), is kept
in LAPACK banded storage per (step, spin) and reused; each Newton iteration adds the nodes'
6×6 tangent blocks to a copy and solves it by banded LU (``scipy.linalg.solve_banded``).
A compiled solver replaces :class:`BandedSolver` without touching the loop.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from bhadyn.fe import to_banded
from bhadyn.solve.transient.dynamics import BANDWIDTH, Dynamics
from bhadyn.solve.transient.scheme import GeneralizedAlpha

FloatArray = NDArray[np.float64]

__all__ = ["BandedSolver", "LinearSolveError"]

#: Cached constant matrices before the cache is cleared (the ramp changes the spin each step).
CACHE_SIZE = 64


class LinearSolveError(RuntimeError):
    """The iteration matrix is singular or the solve failed."""


class BandedSolver:
    """Iteration matrices of a scheme on a system, in banded storage, and their solves."""

    def __init__(self, scheme: GeneralizedAlpha, dyn: Dynamics):
        self.scheme = scheme
        self.dyn = dyn
        self._cache: dict[tuple[float, float], FloatArray] = {}

    def constant(self, h: float, rate: float) -> FloatArray:
        """The part of the iteration matrix that does not depend on the state, banded, for a
        step ``h`` (s) at the spin ``rate`` (rad/s). Do not modify it: copy first."""
        key = (h, rate)
        ab = self._cache.get(key)
        if ab is None:
            if len(self._cache) > CACHE_SIZE:
                self._cache.clear()
            dyn = self.dyn
            ca, cv, ck = self.scheme.matrix_coefficients(h)
            J = ca * dyn.M + cv * (dyn.C + rate * dyn.G) + ck * dyn.K
            if dyn.K_circ is not None:
                J = J - ck * rate * dyn.K_circ
            ab = to_banded(J, BANDWIDTH, BANDWIDTH)
            self._cache[key] = ab
        return ab

    def solve(self, ab: FloatArray, r: FloatArray) -> FloatArray:
        """x with A x = r for the banded matrix ``ab``; raises :class:`LinearSolveError`."""
        try:
            x: FloatArray = sla.solve_banded((BANDWIDTH, BANDWIDTH), ab, r, check_finite=False)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise LinearSolveError(str(exc)) from exc
        return x
