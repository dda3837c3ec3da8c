"""Writing a run's files: the summary, ``result.nc`` and the two figures, in order or beside
the solve.

A run's output costs mostly imports and first uses: xarray with h5netcdf (the result file)
and matplotlib (the figures, its fonts) take about a second together, more than the writing
itself. :class:`OutputWorkers` forks a worker before the solve, which imports those libraries
and does one tiny piece of the work on the other core while the solver runs. After it, the
run's record (:class:`~bhadyn.solve.RunRecord`: the paths at the measuring positions; the node
fields are in the run's node stream, a file in the run folder) goes to the worker
(:mod:`bhadyn.studies.handover`: the paths through a file in shared memory, the rest as a
pickle), which forks once more: one half writes ``result.nc`` from the node stream
(:func:`bhadyn.io.save_record`) and draws the time series; the other waits for the summary,
which the command computes and writes meanwhile, and draws the trajectories.
Where fork is not available (not Linux, or ``BHADYN_SERIAL_OUTPUT=1``), or a worker fails,
:func:`write_outputs` (or the part that failed) runs in the calling process instead: the same
files and the same summary either way.
"""

from __future__ import annotations

import importlib
import io
import json
import multiprocessing
import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from bhadyn.analysis import summarize
from bhadyn.io import save_figure, save_record, write_text
from bhadyn.jsonable import json_ready
from bhadyn.plot import plot_timeseries, plot_trajectories
from bhadyn.solve import RunRecord
from bhadyn.studies.handover import pack, unpack

__all__ = ["FIGURES", "RESULT", "SUMMARY", "OutputWorkers", "write_outputs"]

RESULT = "result.nc"
SUMMARY = "summary.json"
#: The run's figures in a run folder, with their resolution (dots per inch).
FIGURES = {"trajectories.png": 130, "timeseries.png": 110}
#: What the worker imports while the solver runs: xarray and h5netcdf (result.nc) and
#: matplotlib (the figures).
_WARM = ("xarray", "h5netcdf", "matplotlib", "matplotlib.figure")


def run_summary(sol: RunRecord, t_end: float) -> dict[str, Any]:
    """The contents of ``summary.json`` for ``sol``, a run asked for ``t_end`` s."""
    summary: dict[str, Any] = json_ready(summarize(sol))
    summary["duration_s"] = t_end
    return summary


def write_summary(out: Path, summary: dict[str, Any]) -> None:
    """Write ``summary`` to ``out``/summary.json (atomically)."""
    write_text(out / SUMMARY, json.dumps(summary, indent=2) + "\n")


def draw_figures(sol: RunRecord, summary: dict[str, Any], out: Path) -> str | None:
    """Write the two figures into ``out``; the error as text when drawing failed, else None."""
    return _draw(lambda: (_trajectories(sol, summary, out), _timeseries(sol, out)))


def write_outputs(
    sol: RunRecord, out: Path, t_end: float, *, figures: bool, result: bool
) -> dict[str, Any]:
    """Summarise ``sol`` and write its files into ``out`` in this process; the summary."""
    summary = run_summary(sol, t_end)
    if result and sol.s.size:
        save_record(sol, out / RESULT)
    write_summary(out, summary)
    if figures and sol.t.size >= 2:
        error = draw_figures(sol, summary, out)
        if error is not None:
            summary["figures_error"] = error
            write_summary(out, summary)
    return summary


def _warm_up() -> None:  # pragma: no cover - runs in the child
    """Import the output libraries and do one tiny piece of the work in memory (xarray finds
    its backends and h5py loads HDF5, matplotlib loads its fonts on first use), so that none
    of it waits for the solution. Nothing is written to disk: a worker that is not needed is
    stopped."""
    for name in _WARM:
        importlib.import_module(name)
    import matplotlib

    matplotlib.use("Agg", force=False)
    import numpy as np
    import xarray as xr
    from matplotlib.figure import Figure

    fig = Figure(figsize=(1, 1))
    fig.add_subplot().set_title("warm-up")
    fig.savefig(io.BytesIO(), format="png")
    xr.Dataset({"a": ("n", np.zeros(2))}).to_netcdf(
        io.BytesIO(), engine="h5netcdf", encoding={"a": {"zlib": True}}
    )


def _stop(signum: int, frame: Any) -> None:  # pragma: no cover - runs in the child
    """SIGTERM in a worker: unwind (``finally`` blocks remove an atomic write's temporary
    file and matplotlib's cache lock) instead of dying on the spot."""
    raise SystemExit(128 + signum)


def _serve(
    summary_conn: Connection, files_conn: Connection, inherited: tuple[Connection, ...]
) -> None:  # pragma: no cover - runs in the child
    """The worker's life (in the child): warm up, wait for a solution, then fork once more so
    that the two halves run side by side, each reporting on its own pipe. The command's ends
    of the pipes (``inherited`` by the fork) are closed first, so that a command that closes
    them or dies is seen here as the end of the pipe. The worker leads its own process group,
    so that the command can stop both halves with one signal."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command stops the run, not its worker
    child = 0
    try:
        signal.signal(signal.SIGTERM, _stop)
        os.setpgid(0, 0)
        for conn in inherited:
            conn.close()
        _warm_up()
        job = summary_conn.recv_bytes()
        if not job:
            return
        sol, (out, wanted) = unpack(job)
        draw = wanted["figures"] and sol.t.size >= 2
        child = os.fork()
        if child == 0:  # the files half: result.nc and the time series
            summary_conn.close()
            _report(files_conn, lambda: _files_half(files_conn, sol, out, wanted, draw))
            os._exit(0)
        files_conn.close()
        _report(summary_conn, lambda: _figure_half(summary_conn, sol, out, draw, child))
    except BaseException:  # noqa: BLE001 - reported to the parent, which does the work
        _send_failure(summary_conn)
    finally:
        if child > 0:
            os.waitpid(child, 0)
        os._exit(0)  # no atexit handlers, no flushing of the parent's inherited buffers


def _figure_half(
    conn: Connection, sol: RunRecord, out: Path, draw: bool, files_half: int
) -> str | None:  # pragma: no cover - runs in the child
    """The trajectories, once the summary they show has come; the figure's error or None.
    When no summary comes (the command failed or stopped before it), the files half
    (process ``files_half``) is stopped too: nothing is written behind the command's back."""
    try:
        summary = conn.recv()
    except (EOFError, OSError):
        os.kill(files_half, signal.SIGTERM)
        raise
    return _draw(lambda: _trajectories(sol, summary, out)) if draw else None


def _files_half(
    conn: Connection, sol: RunRecord, out: Path, wanted: dict[str, bool], draw: bool
) -> str | None:  # pragma: no cover - runs in the child
    """result.nc and the time series; the figure's error or None."""
    if wanted["result"] and sol.s.size:
        save_record(sol, out / RESULT)
    conn.send(("result", None))
    return _draw(lambda: _timeseries(sol, out)) if draw else None


def _report(conn: Connection, half: Callable[[], str | None]) -> None:  # pragma: no cover
    """Run one half and send ``("done", figure error)``, or ``("failed", traceback)``."""
    try:
        conn.send(("done", half()))
    except BaseException:  # noqa: BLE001 - reported to the parent, which does the work
        _send_failure(conn)
    finally:
        conn.close()


def _send_failure(conn: Connection) -> None:  # pragma: no cover - runs in the child
    try:
        conn.send(("failed", traceback.format_exc()))
    except (OSError, ValueError):
        pass


def _trajectories(sol: RunRecord, summary: dict[str, Any], out: Path) -> Path:
    name = "trajectories.png"
    return save_figure(plot_trajectories(sol, summary), out / name, FIGURES[name])


def _timeseries(sol: RunRecord, out: Path) -> Path:
    name = "timeseries.png"
    return save_figure(plot_timeseries(sol), out / name, FIGURES[name])


def _draw(draw: Callable[[], object]) -> str | None:
    """Run ``draw``; the error as text when it failed, else None."""
    try:
        draw()
    except Exception as exc:  # noqa: BLE001 - the data is kept; the summary says
        return f"{type(exc).__name__}: {exc}"
    return None


class OutputWorkers:
    """A forked worker that imports the output libraries during the solve and then writes a
    run's files in two halves side by side (module docstring). :meth:`write` once, then
    :meth:`close`."""

    def __init__(self) -> None:
        ctx = multiprocessing.get_context("fork")
        self._conns: dict[str, Connection] = {}
        ends = []
        for role in ("summary", "files"):
            parent, child = ctx.Pipe()
            self._conns[role] = parent
            ends.append(child)
        mine = tuple(self._conns.values())
        self._proc = ctx.Process(target=_serve, args=(*ends, mine), daemon=True)
        self._proc.start()
        self._used = False
        for end in ends:
            end.close()

    @classmethod
    def start(cls) -> OutputWorkers | None:
        """Workers for one run, or None where they are not :meth:`available`."""
        return cls() if cls.available() else None

    @staticmethod
    def available() -> bool:
        """Whether this platform forks cheaply and safely (Linux), the process may run on a
        second core (on one, the worker would only take the solver's time), and it is not
        turned off (``BHADYN_SERIAL_OUTPUT=1``)."""
        return (
            sys.platform.startswith("linux")
            and "fork" in multiprocessing.get_all_start_methods()
            and len(os.sched_getaffinity(0)) >= 2
            and os.environ.get("BHADYN_SERIAL_OUTPUT", "") not in ("1", "true", "yes")
        )

    def close(self, stop: bool = False) -> None:
        """Release the worker: wait for one that was given a run's files; stop an unused one,
        or any when ``stop``, at once (SIGTERM to its process group, both halves: they unwind,
        leaving no temporary file or lock behind), and kill what is left after a grace."""
        if not self._conns:
            return
        stop = stop or not self._used
        if stop:
            self._signal(signal.SIGTERM)
        for conn in self._conns.values():
            conn.close()
        self._conns = {}
        self._proc.join(timeout=2 if stop else 10)
        if self._proc.is_alive():
            self._signal(signal.SIGKILL)
            self._proc.join(timeout=2)

    def _signal(self, signum: int) -> None:
        """Send ``signum`` to the worker's process group (the worker alone, if it has not made
        its group yet)."""
        pid = self._proc.pid
        if pid is None:
            return
        try:
            if os.getpgid(pid) == pid:
                os.killpg(pid, signum)
            else:
                os.kill(pid, signum)
        except (ProcessLookupError, PermissionError):
            pass

    def write(
        self, sol: RunRecord, out: Path, t_end: float, *, figures: bool, result: bool
    ) -> dict[str, Any]:
        """Summarise ``sol`` here and have the workers write its files into ``out``; the
        summary. A part a worker could not do is done here, so the files are the same either
        way. If anything here fails, or the command is interrupted meanwhile, the workers are
        stopped before the error propagates: nothing is written behind the command's back."""
        shared: Path | None = None
        try:
            job, shared = pack(sol, (out, {"result": result, "figures": figures}))
            return self._write(job, sol, out, t_end, figures=figures, result=result)
        except BaseException:
            self.close(stop=True)
            raise
        finally:
            if shared is not None:  # mapped and removed by the worker, unless it failed
                shared.unlink(missing_ok=True)

    def _write(
        self, job: bytes, sol: RunRecord, out: Path, t_end: float, *, figures: bool, result: bool
    ) -> dict[str, Any]:
        a, b = self._conns["summary"], self._conns["files"]
        self._used = sent = _send(a, job)  # the worker forks: halves report on a and b
        # The summary here, while the worker writes result.nc: this process has numba's
        # target loaded for the compiled filter, the worker has not; the trajectories wait.
        summary = run_summary(sol, t_end)
        write_summary(out, summary)
        if not _send(a, pickle.dumps(summary, protocol=pickle.HIGHEST_PROTOCOL)):
            a.close()  # the figure half sees the end of its pipe
        got_b = _receive(b) if sent else ("failed", None)
        draw = figures and sol.t.size >= 2
        errors: list[str] = []
        if got_b[0] != "result":  # the worker could not write result.nc: write it here
            if result and sol.s.size:
                save_record(sol, out / RESULT)
            if draw and (error := _draw(lambda: _timeseries(sol, out))):
                errors.append(error)
        else:
            errors += _part_done(b, draw, lambda: _timeseries(sol, out))
        errors += _part_done(a, draw, lambda: _trajectories(sol, summary, out))
        if errors:
            summary["figures_error"] = "; ".join(errors)
            write_summary(out, summary)
        return summary


def _send(conn: Connection, job: bytes) -> bool:
    """Send ``job`` to a worker; False when the worker is gone."""
    try:
        conn.send_bytes(job)
    except (OSError, ValueError):
        return False
    return True


def _receive(conn: Connection) -> tuple[str, Any]:
    """A worker's next report (``("failed", None)`` when the worker is gone)."""
    try:
        kind, value = conn.recv()
    except (EOFError, OSError):
        return "failed", None
    return str(kind), value


def _part_done(conn: Connection, draw: bool, redo: Callable[[], object]) -> list[str]:
    """Wait for a worker's last report; redo its figure here if it failed; the figure errors."""
    kind, error = _receive(conn)
    if kind != "done":
        error = _draw(redo) if draw else None
    return [error] if error else []
