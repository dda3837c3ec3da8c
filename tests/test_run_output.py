"""A run's files written by the forked output worker (bhadyn run) are the files written in
order after the solve; a worker that fails or dies leaves the work to the command."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from bhadyn.model import load_model
from bhadyn.studies import OutputWorkers, run_job
from bhadyn.studies import run_output as ro

pytestmark = pytest.mark.skipif(
    not OutputWorkers.available(), reason="the output worker needs fork (Linux)"
)

SHORT = ["operation.rpm=300", "operation.ramp_time=0.1", "window.transient_revolutions=1"]
DURATION = 0.6
FILES = {"model.toml", "result.nc", "summary.json", "trajectories.png", "timeseries.png"}


@pytest.fixture(scope="module")
def model():
    return load_model("lab-rig", SHORT)


def _summary(path) -> dict:
    data = json.loads((path / "summary.json").read_text())
    data.pop("wall_time_s")  # the solver's own wall time differs from run to run
    return data


def _written(path) -> set[str]:
    return {p.name for p in path.iterdir() if not p.name.startswith(".")}


@pytest.fixture(scope="module")
def serial(model, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    run_job(model, out, duration=DURATION)
    return out


def _run_with_workers(model, out, before=None) -> dict:
    """run_job with a fresh output worker (``before(workers)`` first, if given), closed after."""
    workers = OutputWorkers.start()
    assert workers is not None
    if before is not None:
        before(workers)
    try:
        return run_job(model, out, duration=DURATION, workers=workers)
    finally:
        workers.close()


def test_the_worker_writes_the_same_files_as_the_command(model, serial, tmp_path):
    summary = _run_with_workers(model, tmp_path)
    assert _written(tmp_path) == _written(serial) == FILES
    assert _summary(tmp_path) == _summary(serial)
    assert summary["status"] == "SUCCESS" and "figures_error" not in summary
    with xr.open_dataset(tmp_path / "result.nc") as a, xr.open_dataset(serial / "result.nc") as b:
        for name in ("u", "x", "y", "contact_force"):
            np.testing.assert_array_equal(a[name].values, b[name].values)
        assert a.attrs["model_toml"] == b.attrs["model_toml"]
    for name in ("trajectories.png", "timeseries.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_a_dead_worker_leaves_the_work_to_the_command(model, serial, tmp_path):
    def kill(workers):
        os.kill(workers._proc.pid, signal.SIGKILL)
        workers._proc.join(5)

    _run_with_workers(model, tmp_path, before=kill)
    assert _written(tmp_path) == FILES
    assert _summary(tmp_path) == _summary(serial)


def test_a_figure_that_fails_in_the_worker_is_named_in_the_summary(model, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("no ink")

    monkeypatch.setattr(ro, "plot_timeseries", broken)  # the forked worker inherits it
    summary = _run_with_workers(model, tmp_path)
    assert summary["figures_error"] == "RuntimeError: no ink"
    assert (
        json.loads((tmp_path / "summary.json").read_text())["figures_error"]
        == "RuntimeError: no ink"
    )
    assert (tmp_path / "trajectories.png").exists() and (tmp_path / "result.nc").exists()
    assert not (tmp_path / "timeseries.png").exists()


def test_an_unused_worker_stops_when_closed():
    """A worker given no run (the command refused its input) is stopped at once (SIGTERM,
    which it unwinds) rather than waited for through its warm-up."""
    workers = OutputWorkers.start()
    assert workers is not None
    proc = workers._proc
    workers.close()
    assert not proc.is_alive()
    # stopped by SIGTERM (before its handler was set: -15), not killed after the timeout
    assert proc.exitcode in (0, -signal.SIGTERM)
    workers.close()  # twice is harmless
    workers = OutputWorkers.start()
    assert workers is not None
    proc = workers._proc
    time.sleep(0.3)  # inside its warm-up: SIGTERM unwinds it
    workers.close()
    assert proc.exitcode == 0


def test_a_failing_summary_stops_the_workers_and_propagates(model, tmp_path, monkeypatch):
    """If the summary fails in the command after the solution went to the worker, the worker
    and its files half stop (nothing is written behind the command's back, no temporary file
    is left) and the error reaches the caller."""

    def broken(*args, **kwargs):
        raise RuntimeError("no summary")

    monkeypatch.setattr(ro, "run_summary", broken)  # called in the command, not the worker
    workers = OutputWorkers.start()
    assert workers is not None
    proc = workers._proc
    shm = Path("/dev/shm")
    mine = f".bhadyn-tmp-{os.getpid()}-"
    try:
        with pytest.raises(RuntimeError, match="no summary"):
            run_job(model, tmp_path, duration=DURATION, workers=workers)
        assert not proc.is_alive()
        assert proc.exitcode == 0  # stopped by SIGTERM, which it unwound: not killed
    finally:
        workers.close()
    assert not any(p.name.startswith(".bhadyn-tmp-") for p in tmp_path.iterdir())
    assert not (tmp_path / "trajectories.png").exists()
    if shm.is_dir():
        assert not any(p.name.startswith(mine) for p in shm.iterdir())


def test_serial_output_can_be_asked_for(monkeypatch):
    monkeypatch.setenv("BHADYN_SERIAL_OUTPUT", "1")
    assert OutputWorkers.start() is None


def test_no_worker_on_one_core(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0})
    assert OutputWorkers.start() is None
