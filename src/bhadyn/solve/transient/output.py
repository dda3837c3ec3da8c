"""What a run stores: the output times, and the node fields recorded at them.

:class:`OutputPolicy` decides when a state is stored (every ``interval`` s of simulated time
and at the end); :class:`Recorder` stores the full node fields of those states in the
convention of :class:`~bhadyn.solve.transient.solution.Solution` (θz as the total rotation,
drive included) and builds the solution.

:class:`StreamRecorder` keeps a run's memory bounded by what it keeps instead of by how long
it runs: it holds the node fields of one chunk of :data:`CHUNK` states, and when the chunk is
full it reduces it to the centre's path at the measuring positions (kept in memory, 8 bytes
per position and coordinate per output) and appends the fields of the nodes a result file
keeps to a :class:`NodeStream` file, then reuses the chunk. It builds a
:class:`~bhadyn.solve.transient.solution.RunRecord`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System, interpolate_lateral
from bhadyn.model import DOF_PER_NODE, TZ, nearest_node
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.scheme import State
from bhadyn.solve.transient.solution import RunRecord, Solution, Status
from bhadyn.solve.transient.stats import Stats

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "CHUNK",
    "INITIAL_BYTES",
    "NodeStream",
    "OutputPolicy",
    "Recorder",
    "StreamRecorder",
    "stream_dtype",
]

#: The most a recorder allocates before the first step, bytes (the default run needs 52 MB).
INITIAL_BYTES = 256 * 2**20
#: States a :class:`StreamRecorder` holds in full before it reduces and streams them (the
#: default model: 1.4 MB of node fields).
CHUNK = 128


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
        self._store(self.n, state)
        self.n += 1

    def _store(self, k: int, state: State) -> None:
        """Write ``state`` into slot ``k`` (whatever it held before: fixed DOFs and nodes off
        the wall are zero)."""
        free, drive = self.system.free, self.drive
        uq, uv, fc = self._u[k], self._v[k], self._fc[k]
        uq[...] = 0.0
        uv[...] = 0.0
        fc[...] = 0.0
        uq.reshape(-1)[free] = state.q
        uv.reshape(-1)[free] = state.v
        uq[:, TZ] += drive.angle(state.t)
        uv[:, TZ] += drive.rate(state.t)
        if state.contact is not None:
            fc[self.dyn.active] = state.contact.normal
        self._t[k] = state.t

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


def stream_dtype(n_nodes: int, velocity: type[np.floating[Any]] = np.float64) -> np.dtype[Any]:
    """The record of one output time in a :class:`NodeStream` of ``n_nodes`` nodes: ``t``
    (s), ``u`` (n_nodes, 6; m and rad, θz total), ``v`` (n_nodes, 6; m/s and rad/s, in
    ``velocity``: the precision the result file stores them in) and ``contact_force``
    (n_nodes,; N); native byte order, no padding."""
    return np.dtype(
        [
            ("t", np.float64),
            ("u", np.float64, (n_nodes, DOF_PER_NODE)),
            ("v", velocity, (n_nodes, DOF_PER_NODE)),
            ("contact_force", np.float64, (n_nodes,)),
        ]
    )


class NodeStream:
    """The node fields of a run appended to a file as it goes, one :func:`stream_dtype` record
    per output time; :meth:`blocks` reads them back in blocks of bounded size."""

    def __init__(
        self, path: str | Path, n_nodes: int, velocity: type[np.floating[Any]] = np.float64
    ):
        self.path = Path(path)
        self.dtype = stream_dtype(n_nodes, velocity)
        self.count = 0
        self._fh: BinaryIO | None = open(self.path, "wb")  # noqa: SIM115 - closed by close()

    def append(self, t: FloatArray, u: FloatArray, v: FloatArray, fc: FloatArray) -> None:
        """Append ``t.size`` records: times (s), u and v (n, n_nodes, 6), wall forces
        (n, n_nodes, N). The velocities are cast to the stream's precision here."""
        if self._fh is None:
            raise ValueError(f"{self.path}: the stream is closed")
        rec = np.empty(t.size, dtype=self.dtype)
        rec["t"], rec["u"], rec["v"], rec["contact_force"] = t, u, v, fc
        rec.tofile(self._fh)
        self.count += t.size

    def close(self) -> None:
        """Flush and close the file (twice is harmless)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    @staticmethod
    def blocks(
        path: str | Path, dtype: np.dtype[Any], rows: int
    ) -> Iterator[NDArray[Any]]:
        """The records of the stream at ``path`` in blocks of at most ``rows`` records each
        (each block a fresh array: memory holds one block at a time)."""
        with open(path, "rb") as fh:
            while True:
                block = np.fromfile(fh, dtype=dtype, count=max(int(rows), 1))
                if block.size == 0:
                    return
                yield block


class StreamRecorder(Recorder):
    """Records a run in chunks of ``chunk`` states (module docstring): the centre's path at
    the model's measuring positions in memory, the fields of the mesh nodes ``nodes`` to
    ``stream`` (dropped when it is None). ``capacity`` is the expected number of output
    times; the paths grow past it by doubling."""

    def __init__(
        self,
        system: System,
        dyn: Dynamics,
        drive: Drive,
        capacity: int,
        stream: NodeStream | None,
        nodes: IntArray | None = None,
        chunk: int = CHUNK,
    ):
        super().__init__(system, dyn, drive, chunk)
        s = system.mesh.s
        self.stream = stream
        self.nodes = np.arange(s.size, dtype=np.int64) if nodes is None else np.asarray(nodes)
        self.positions = np.asarray(system.model.numerics.measuring_positions, dtype=float)
        self._near = [nearest_node(s, float(p)) for p in self.positions]
        self.kept = 0
        cap, n_pos = max(int(capacity), 1), self.positions.size
        self._kt = np.zeros(cap)
        self._kx, self._ky, self._kf = (np.zeros((cap, n_pos)) for _ in range(3))

    @property
    def chunk_bytes(self) -> int:
        """Bytes of the chunk of full node fields (fixed for the run)."""
        return int(sum(a.nbytes for a in (self._t, self._u, self._v, self._fc)))

    def record(self, state: State) -> None:
        """Store ``state`` in the chunk, reducing and streaming the chunk first when full."""
        if self.n == self._t.shape[0]:
            self.flush()
        self._store(self.n, state)
        self.n += 1

    def flush(self) -> None:
        """Reduce the states in the chunk to the paths, stream their kept nodes, empty it."""
        n, k = self.n, self.kept
        if n == 0:
            return
        if k + n > self._kt.shape[0]:
            self._kt, self._kx, self._ky, self._kf = (
                _doubled(a, k + n) for a in (self._kt, self._kx, self._ky, self._kf)
            )
        s, u, rows = self.system.mesh.s, self._u[:n], slice(k, k + n)
        for j, (p, node) in enumerate(zip(self.positions, self._near, strict=True)):
            self._kx[rows, j], self._ky[rows, j] = interpolate_lateral(s, u, float(p))
            self._kf[rows, j] = self._fc[:n, node]
        self._kt[rows] = self._t[:n]
        if self.stream is not None:
            keep = self.nodes
            self.stream.append(self._t[:n], u[:, keep], self._v[:n, keep], self._fc[:n, keep])
        self.kept, self.n = k + n, 0

    def run_record(self, status: Status, message: str, stats: Stats) -> RunRecord:
        """The record of the run: everything flushed, the stream closed."""
        self.flush()
        if self.stream is not None:
            self.stream.close()
        system, k = self.system, self.kept
        return RunRecord(
            model=system.model,
            s=system.mesh.s.copy(),
            clearance=system.contact.clearance.copy(),
            t=self._kt[:k],
            positions=self.positions,
            x=self._kx[:k],
            y=self._ky[:k],
            contact_force=self._kf[:k],
            status=status,
            message=message,
            stats=stats,
            nodes=self.nodes,
            nodes_file=None if self.stream is None else self.stream.path,
        )


def _doubled(a: FloatArray, needed: int) -> FloatArray:
    """``a`` in an array of at least ``needed`` rows (twice as many), its rows kept."""
    out = np.zeros((max(2 * a.shape[0], needed), *a.shape[1:]))
    out[: a.shape[0]] = a
    return out
