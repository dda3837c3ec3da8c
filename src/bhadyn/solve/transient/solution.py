"""The result of a transient run, and how it ended.

:class:`Solution` holds the node fields of every output time in memory. :class:`RunRecord` is
what a run that streams its node fields to a file (:func:`~bhadyn.solve.transient.engine.record`)
keeps in memory: the centre's path at the measuring positions. Both give a position's
:class:`Track`, which the summary and the figures read.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import interpolate_lateral
from bhadyn.model import BHAModel, nearest_node
from bhadyn.solve.transient.stats import Stats

FloatArray = NDArray[np.float64]

IntArray = NDArray[np.int64]

__all__ = ["Recorded", "RunRecord", "SimulationError", "Solution", "Status", "Track"]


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
class Track:
    """The centre's path at one position from the bit.

    t : output times, shape (n_out,), s
    x, y : the centre (x right, y high side), shape (n_out,), m
    contact_force : wall normal force at the node nearest the position, shape (n_out,), N
    clearance : radial clearance at that node, m
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    contact_force: FloatArray
    clearance: float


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

    def track(self, s: float) -> Track:
        """The centre's path at ``s`` m from the bit, with the wall force and clearance of the
        nearest node."""
        node = self.nearest_node(s)
        t, x, y = self.trajectory(s)
        return Track(t, x, y, self.contact_force[:, node], float(self.clearance[node]))


@dataclass(frozen=True)
class RunRecord:
    """What a run that streamed its node fields to a file keeps in memory (SI).

    s : node positions of the mesh, shape (n_node,), m
    clearance : radial clearance per node, shape (n_node,), m
    t : output times, shape (n_out,), s
    positions : the measuring positions, shape (n_pos,), m from the bit
    x, y : the centre at each measuring position, shape (n_out, n_pos), m (the same numbers as
        :meth:`Solution.trajectory` of the run's node fields)
    contact_force : wall normal force at each position's nearest node, shape (n_out, n_pos), N
    status, message, stats : as in :class:`Solution`
    nodes : the mesh nodes whose fields were streamed, shape (n_kept,)
    nodes_file : the file they were streamed to
        (:class:`~bhadyn.solve.transient.output.NodeStream`), None when none was kept
    """

    model: BHAModel
    s: FloatArray
    clearance: FloatArray
    t: FloatArray
    positions: FloatArray
    x: FloatArray
    y: FloatArray
    contact_force: FloatArray
    status: Status
    message: str
    stats: Stats = field(default_factory=Stats)
    nodes: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    nodes_file: Path | None = None

    @property
    def success(self) -> bool:
        """Whether the run completed."""
        return self.status is Status.SUCCESS

    def nearest_node(self, s: float) -> int:
        """Index of the mesh node nearest to ``s`` m from the bit."""
        return nearest_node(self.s, s)

    def column(self, s: float) -> int:
        """The column of ``x``, ``y`` and ``contact_force`` of the measuring position ``s`` m
        (within 1e-12 of the string's length, round-off of the same number).

        Raises
        ------
        KeyError
            When ``s`` is not a measuring position of the run.
        """
        tol = 1e-12 * max(1.0, float(self.s[-1]) if self.s.size else 1.0)
        hits = np.flatnonzero(np.abs(self.positions - s) <= tol)
        if hits.size == 0:
            raise KeyError(
                f"{s:g} m is not a measuring position of this run "
                f"({', '.join(f'{p:g}' for p in self.positions)} m are)"
            )
        return int(hits[0])

    def trajectory(self, s: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(t, x, y) of the centre at the measuring position ``s`` m from the bit, s and m."""
        j = self.column(s)
        return self.t, self.x[:, j], self.y[:, j]

    def track(self, s: float) -> Track:
        """The centre's path at the measuring position ``s`` m (:class:`Track`)."""
        j = self.column(s)
        node = self.nearest_node(s)
        return Track(
            self.t, self.x[:, j], self.y[:, j], self.contact_force[:, j],
            float(self.clearance[node]),
        )


#: A run as the summary and the figures read it: all node fields, or the streamed record.
Recorded = Solution | RunRecord


class SimulationError(RuntimeError):
    """Raised by ``simulate(..., raise_on_failure=True)``; ``.solution`` keeps the partial run."""

    def __init__(self, message: str, solution: Solution):
        super().__init__(message)
        self.solution = solution
