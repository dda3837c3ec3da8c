"""What a run stores: the output times, and the node fields recorded at them.

:class:`OutputPolicy` decides when a state is stored (every ``interval`` s of simulated time
and at the end); :class:`Recorder` stores the full node fields of those states in the
convention of :class:`~bhadyn.solve.transient.solution.Solution` (θz as the total rotation,
drive included) and builds the solution.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System
from bhadyn.model import DOF_PER_NODE, TZ
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.scheme import State
from bhadyn.solve.transient.solution import Solution, Status
from bhadyn.solve.transient.stats import Stats

FloatArray = NDArray[np.float64]

__all__ = ["INITIAL_BYTES", "OutputPolicy", "Recorder"]

#: The most a recorder allocates before the first step, bytes (the default run needs 52 MB).
INITIAL_BYTES = 256 * 2**20


@dataclass
class OutputPolicy:
    """Store every ``interval`` s of a run of ``t_end`` s, and its last state."""

    interval: float
    t_end: float
    next_time: float = field(init=False)

    def __post_init__(self) -> None:
        self.next_time = self.interval

    def finished(self, t: float) -> bool:
        """Whether the run has reached its end at ``t`` s."""
        return not t < self.t_end - 1e-12 * self.t_end

    def due(self, t: float) -> bool:
        """Whether the state at ``t`` s is stored; advances the next output time if so."""
        if t >= self.next_time - 1e-9 * self.interval or t >= self.t_end - 1e-12 * self.t_end:
            self.next_time = t + self.interval
            return True
        return False


class Recorder:
    """Stores the recorded states of a run on a system, in arrays of ``capacity`` states
    (the expected number, at most :data:`INITIAL_BYTES` of them at first) that grow by
    doubling; the solution's fields are views of them."""

    def __init__(self, system: System, dyn: Dynamics, drive: Drive, capacity: int = 64):
        self.system = system
        self.dyn = dyn
        self.drive = drive
        self.n = 0
        n_node = system.mesh.n_node
        # at most INITIAL_BYTES at first: a long run grows its storage as it goes
        per_state = 8 * n_node * (2 * DOF_PER_NODE + 1)
        cap = max(min(int(capacity), INITIAL_BYTES // per_state), 1)
        self._t = np.zeros(cap)
        self._u = np.zeros((cap, n_node, DOF_PER_NODE))
        self._v = np.zeros((cap, n_node, DOF_PER_NODE))
        self._fc = np.zeros((cap, n_node))

    def _grow(self) -> None:
        """Double the capacity, keeping what was stored (fixed DOFs stay zero)."""

        def doubled(a: FloatArray) -> FloatArray:
            out = np.zeros((2 * a.shape[0], *a.shape[1:]))
            out[: a.shape[0]] = a
            return out

        self._t, self._u, self._v, self._fc = (
            doubled(a) for a in (self._t, self._u, self._v, self._fc)
        )

    def record(self, state: State) -> None:
        """Store ``state``: node DOFs (total θz), velocities (total spin) and wall forces."""
        if self.n == self._t.shape[0]:
            self._grow()
        k, free, drive = self.n, self.system.free, self.drive
        uq, uv = self._u[k], self._v[k]
        uq.reshape(-1)[free] = state.q
        uv.reshape(-1)[free] = state.v
        uq[:, TZ] += drive.angle(state.t)
        uv[:, TZ] += drive.rate(state.t)
        if state.contact is not None:
            self._fc[k, self.dyn.active] = state.contact.normal
        self._t[k] = state.t
        self.n = k + 1

    def solution(self, status: Status, message: str, stats: Stats) -> Solution:
        """The solution of what was recorded."""
        system, n = self.system, self.n
        return Solution(
            model=system.model,
            s=system.mesh.s.copy(),
            t=self._t[:n],
            u=self._u[:n],
            v=self._v[:n],
            contact_force=self._fc[:n],
            clearance=system.contact.clearance.copy(),
            status=status,
            message=message,
            stats=stats,
        )
