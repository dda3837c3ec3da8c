"""The main job: simulate a model and write its result files into a folder.

``run_job`` is what ``bhadyn run`` and each case of a study do: ``result.nc``,
``summary.json``, ``trajectories.png`` and ``timeseries.png`` in ``out_dir``, plus
``model.toml`` (the resolved model) so that a folder is self-describing.

Nothing is lost and nothing is mixed: the folder is locked for the job
(:func:`bhadyn.io.folder_lock`), the outputs of an earlier run in it are removed first, and
every file is written atomically. A run that stops early (interrupted by ``stop``, a failed
step, a failed initial static solve, or an error before the first step) still writes
``model.toml``, ``summary.json`` with its status, message and the time reached, and whatever
data exists (``result.nc`` and the figures when there are stored states).

The run's memory is bounded by what it keeps, not by how long it runs
(:func:`bhadyn.solve.record_run`): the node fields that ``result.nc`` keeps go to a temporary
file in the folder as the run goes, and ``result.nc`` is written from it after the solve
(:func:`bhadyn.io.save_record`); the temporary file is removed however the job ends.
"""

from __future__ import annotations

import math
import os
import traceback
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import numpy as np

from bhadyn.io import TEMP_PREFIX, folder_lock, stream_layout, write_text
from bhadyn.model import BHAModel, dump_toml
from bhadyn.solve import RunRecord, Status, duration_of, record_run
from bhadyn.studies.run_output import FIGURES, RESULT, SUMMARY, OutputWorkers, write_outputs

__all__ = ["FIGURES", "OUTPUTS", "RESULT", "SUMMARY", "is_complete", "run_job"]

#: Every file a run writes into its folder: the resolved model, the result (NetCDF,
#: :func:`bhadyn.io.save_result`), the summary (:func:`bhadyn.analysis.summarize`, as plain
#: JSON) and the figures.
OUTPUTS = ("model.toml", RESULT, SUMMARY, *FIGURES)


def run_job(
    model: BHAModel,
    out_dir: str | Path,
    *,
    duration: float | None = None,
    callback: Callable[[float, float, int], bool | None] | None = None,
    figures: bool = True,
    result: bool = True,
    stop: Callable[[], bool] | None = None,
    lock: bool = True,
    workers: OutputWorkers | None = None,
) -> dict[str, Any]:
    """Simulate ``model`` and write the run's files into ``out_dir``; return the summary (the
    contents of ``summary.json``: ranges in mm, everything else SI).

    Parameters
    ----------
    model : the model to run
    out_dir : folder for result.nc, summary.json, trajectories.png, timeseries.png
    duration : simulated time, s (default: from ``model.solver``)
    callback : progress callback of :func:`bhadyn.solve.simulate`
    figures : also write the two figures
    result : also write result.nc (False: only model.toml and summary.json)
    stop : asked after every step; True ends the run there (``INTERRUPTED``), keeping it
    lock : hold the folder for the job (a study holds its own folder instead)
    workers : processes started before the solve that write the files beside it
        (:class:`~bhadyn.studies.run_output.OutputWorkers`; ``bhadyn run`` passes them); None:
        written here, after the solve

    Raises
    ------
    bhadyn.io.FolderBusyError
        When another job holds the folder.
    """
    out = Path(out_dir)
    t_end = duration_of(model) if duration is None else float(duration)
    with folder_lock(out) if lock else nullcontext(out):
        for name in OUTPUTS:  # an earlier run's files must not sit beside this run's
            (out / name).unlink(missing_ok=True)
        write_text(out / "model.toml", dump_toml(model))
        stream = out / f"{TEMP_PREFIX}{os.getpid()}-nodes.bin" if result else None
        try:
            rec = _record(model, stream, duration, callback, stop)
            if workers is not None:
                summary = workers.write(rec, out, t_end, figures=figures, result=result)
            else:
                summary = write_outputs(rec, out, t_end, figures=figures, result=result)
        finally:
            if stream is not None:
                stream.unlink(missing_ok=True)
    return summary


def _record(
    model: BHAModel,
    stream: Path | None,
    duration: float | None,
    callback: Callable[[float, float, int], bool | None] | None,
    stop: Callable[[], bool] | None,
) -> RunRecord:
    """The run of ``model``, its kept node fields streamed to ``stream``; an error is kept
    as the run's status, with its cause."""
    try:
        nodes, velocity = stream_layout(model)
        return record_run(
            model,
            stream,
            nodes=nodes,
            velocity=velocity,
            duration=duration,
            callback=callback,
            stop=stop,
        )
    except Exception as exc:  # noqa: BLE001 - kept as the run's status, with its cause
        return _failed(model, exc)


def _failed(model: BHAModel, exc: Exception) -> RunRecord:
    """An empty, failed record of ``model`` saying what ``exc`` was and where it came from."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (in {Path(frames[-1].filename).name}, line {frames[-1].lineno})" if frames else ""
    empty = np.zeros(0)
    return RunRecord(
        model=model,
        s=empty,
        clearance=empty,
        t=empty,
        positions=empty,
        x=np.zeros((0, 0)),
        y=np.zeros((0, 0)),
        contact_force=np.zeros((0, 0)),
        status=Status.FAILED,
        message=f"the run failed before its first step: {type(exc).__name__}: {exc}{where}",
    )


def is_complete(summary: Any, t_end: float) -> bool:
    """Whether ``summary`` (a summary.json's content) is of a run that succeeded and reached
    ``t_end`` s."""
    if not isinstance(summary, dict) or summary.get("status") != "SUCCESS":
        return False
    reached = summary.get("time_reached_s", summary.get("simulated_time_s"))
    if not isinstance(reached, (int, float)) or not math.isfinite(reached):
        return False
    return bool(reached >= t_end * (1 - 1e-9) - 1e-12)
