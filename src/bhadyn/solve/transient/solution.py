"""The result of a transient run, and how it ended."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import interpolate_lateral
from bhadyn.model import BHAModel, nearest_node
from bhadyn.solve.transient.stats import Stats

FloatArray = NDArray[np.float64]

__all__ = ["SimulationError", "Solution", "Status"]


class Status(enum.Enum):
    """How a run ended; ``.message`` explains."""

    SUCCESS = "completed"
    STEP_TOO_SMALL = "time step fell below solver.dt_min"
    DIVERGED = "the solution diverged"
    INTERRUPTED = "interrupted by the caller"
    FAILED = "the run failed (the initial static state, or an error in a step)"

    @property
    def message(self) -> str:
        return self.value


@dataclass(frozen=True)
class Solution:
    """A transient run (SI).

    t : output times, shape (n_out,), s
    u : node DOFs at the output times, shape (n_out, n_node, 6), m and rad; θz is the
        *total* rotation of the section (drive plus twist)
    v : node velocities, shape (n_out, n_node, 6), m/s and rad/s (θz: total spin)
    contact_force : wall normal force per node, shape (n_out, n_node), N
    clearance : radial clearance per node, shape (n_node,), m
    status : how the run ended; ``message`` says more
    stats : steps, rejected steps, Newton iterations, factorisations, wall time, settings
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
    stats: Stats = field(default_factory=Stats)

    @property
    def success(self) -> bool:
        """Whether the run completed."""
        return self.status is Status.SUCCESS

    def nearest_node(self, s: float) -> int:
        """Index of the node nearest to ``s`` m from the bit."""
        return nearest_node(self.s, s)

    def trajectory(self, s: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(t, x, y) of the centre at ``s`` m from the bit (Hermite interpolation), s and m."""
        x, y = interpolate_lateral(self.s, self.u, s)
        return self.t, x, y


class SimulationError(RuntimeError):
    """Raised by ``simulate(..., raise_on_failure=True)``; ``.solution`` keeps the partial run."""

    def __init__(self, message: str, solution: Solution):
        super().__init__(message)
        self.solution = solution
