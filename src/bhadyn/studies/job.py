"""The main job: simulate a model and write its result files into a folder.

``run_job`` is what ``bhadyn run`` and each case of a study do: ``result.nc``,
``summary.json``, ``trajectories.png`` and ``timeseries.png`` in ``out_dir``, plus
``model.toml`` (the resolved model) so that a folder is self-describing.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bhadyn.analysis import summarize
from bhadyn.io import save_result
from bhadyn.jsonable import json_ready
from bhadyn.model import BHAModel, dump_toml
from bhadyn.plot import plot_timeseries, plot_trajectories
from bhadyn.solve import simulate

__all__ = ["RESULT", "SUMMARY", "run_job"]

#: The run's summary (:func:`bhadyn.analysis.summarize`, as plain JSON) in a run folder.
SUMMARY = "summary.json"
#: The run's result (NetCDF, :func:`bhadyn.io.save_result`) in a run folder.
RESULT = "result.nc"


def run_job(
    model: BHAModel,
    out_dir: str | Path,
    *,
    duration: float | None = None,
    callback: Callable[[float, float, int], bool | None] | None = None,
    figures: bool = True,
    result: bool = True,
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
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sol = simulate(model, duration=duration, callback=callback)
    summary: dict[str, Any] = json_ready(summarize(sol))
    (out / "model.toml").write_text(dump_toml(model))
    if result:
        save_result(sol, out / RESULT)
    (out / SUMMARY).write_text(json.dumps(summary, indent=2) + "\n")
    if figures:
        plot_trajectories(sol, summary).savefig(out / "trajectories.png", dpi=130)
        plot_timeseries(sol).savefig(out / "timeseries.png", dpi=110)
    return summary
