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

__all__ = ["OutputPolicy", "Recorder"]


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
    """Stores the recorded states of a run on a system."""

    def __init__(self, system: System, dyn: Dynamics, drive: Drive):
        self.system = system
        self.dyn = dyn
        self.drive = drive
        self.t: list[float] = []
        self.u: list[FloatArray] = []
        self.v: list[FloatArray] = []
        self.contact_force: list[FloatArray] = []

    def record(self, state: State) -> None:
        """Store ``state``: node DOFs (total θz), velocities (total spin) and wall forces."""
        system, mesh, drive = self.system, self.system.mesh, self.drive
        full_q = np.zeros(system.n_dof)
        full_q[system.free] = state.q
        full_v = np.zeros(system.n_dof)
        full_v[system.free] = state.v
        uq = full_q.reshape(mesh.n_node, DOF_PER_NODE).copy()
        uv = full_v.reshape(mesh.n_node, DOF_PER_NODE).copy()
        uq[:, TZ] += drive.angle(state.t)
        uv[:, TZ] += drive.rate(state.t)
        fc = np.zeros(mesh.n_node)
        if state.contact is not None:
            fc[self.dyn.active] = state.contact.normal
        self.t.append(state.t)
        self.u.append(uq)
        self.v.append(uv)
        self.contact_force.append(fc)

    def solution(self, status: Status, message: str, stats: Stats) -> Solution:
        """The solution of what was recorded."""
        system = self.system
        return Solution(
            model=system.model,
            s=system.mesh.s.copy(),
            t=np.asarray(self.t),
            u=np.asarray(self.u),
            v=np.asarray(self.v),
            contact_force=np.asarray(self.contact_force),
            clearance=system.contact.clearance.copy(),
            status=status,
            message=message,
            stats=stats,
        )
