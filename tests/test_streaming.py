"""A run's memory is bounded by what it keeps, not by how long it runs (issue 19, item 6).

The streaming recorder holds one chunk of node fields however many states it records, sends
the kept nodes' fields to its stream as each chunk fills, and keeps the measuring positions'
paths; what comes out (the paths, the summary, ``result.nc``) is the same, to the bit, as
what a run that held every node field in memory gives.
"""

from __future__ import annotations

import json
import tracemalloc
from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

import bhadyn.studies.job as job_module
from bhadyn.analysis import summarize
from bhadyn.fe import build_system
from bhadyn.io import save_record, save_result, stream_layout
from bhadyn.model import load_model
from bhadyn.plot import plot_timeseries, plot_trajectories
from bhadyn.plot.run import FIGURE_POINTS
from bhadyn.solve import (
    Drive,
    NodeStream,
    RunRecord,
    Stats,
    Status,
    TransientSettings,
    record_run,
    simulate,
    stream_dtype,
)
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.engine import _initial
from bhadyn.solve.transient.output import Recorder, StreamRecorder
from bhadyn.studies import run_job

#: A quick rig: 300 r/min, a short ramp and one discarded revolution (0.3 s to its window).
SHORT = [
    "operation.rpm=300",
    "operation.ramp_time=0.1",
    "window.transient_revolutions=1",
    "numerics.elements=30",
]
DURATION = 0.8


@pytest.fixture(scope="module")
def model():
    return load_model("lab-rig", SHORT)


@pytest.fixture(scope="module")
def both(model, tmp_path_factory):
    """The same run held in memory (simulate) and streamed (record_run), with its stream."""
    folder = tmp_path_factory.mktemp("stream")
    nodes, velocity = stream_layout(model)
    sol = simulate(model, duration=DURATION)
    rec = record_run(
        model, folder / "nodes.bin", nodes=nodes, velocity=velocity, duration=DURATION
    )
    return sol, rec, folder


def _states(model, n: int):
    """A system's recorder parts and ``n`` states of it (the initial state at n times)."""
    system = build_system(model)
    dyn = Dynamics(system)
    drive = Drive(model.operation.rotary_speed, model.operation.ramp_time)
    settings = TransientSettings.of(model)
    state = settings.scheme.init(dyn, *_initial(system, None, None, True), drive)
    rng = np.random.default_rng(3)
    states = [
        replace(state, t=0.01 * k, q=state.q + 1e-5 * rng.standard_normal(state.q.size))
        for k in range(n)
    ]
    return system, dyn, drive, states


def test_the_recorder_holds_one_chunk_however_many_states_it_records(model, tmp_path):
    chunk, n = 16, 16 * 7 + 5
    system, dyn, drive, states = _states(model, n)
    nodes = np.array([0, 4, system.mesh.n_node - 1], dtype=np.int64)
    stream = NodeStream(tmp_path / "s.bin", nodes.size)
    rec = StreamRecorder(system, dyn, drive, 4, stream, nodes, chunk=chunk)
    held = rec.chunk_bytes
    full = Recorder(system, dyn, drive, 4)
    for k, state in enumerate(states):
        rec.record(state)
        full.record(state)
        assert rec.chunk_bytes == held  # never grows with the states recorded
        # every full chunk has gone to the stream: what is held is less than one chunk
        assert stream.count == (k + 1) - rec.n and rec.n <= chunk
    assert stream.count == n - 5 and rec.kept == n - 5
    record = rec.run_record(Status.SUCCESS, "completed", Stats())
    assert stream.count == n and (tmp_path / "s.bin").stat().st_size == n * stream.dtype.itemsize
    # the chunk is a fraction of what the full recorder holds for these states
    assert held < 0.2 * sum(a.nbytes for a in (full._t, full._u, full._v, full._fc))
    sol = full.solution(Status.SUCCESS, "completed", Stats())
    np.testing.assert_array_equal(record.t, sol.t)
    for s in system.model.numerics.measuring_positions:
        a, b = sol.track(s), record.track(s)
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.y, b.y)
        np.testing.assert_array_equal(a.contact_force, b.contact_force)
    back = np.concatenate(list(NodeStream.blocks(tmp_path / "s.bin", stream.dtype, 10)))
    np.testing.assert_array_equal(back["u"], sol.u[:, nodes])
    np.testing.assert_array_equal(back["v"], sol.v[:, nodes])
    np.testing.assert_array_equal(back["contact_force"], sol.contact_force[:, nodes])


def test_a_reused_chunk_slot_holds_nothing_of_the_state_before(tmp_path):
    """A slot of the chunk is written over: a state without contact forces after one with
    them has zero wall forces, fixed DOFs stay zero (a fresh recorder's numbers)."""
    m = load_model("lab-rig", [*SHORT, "numerics.elements=8"])
    system, dyn, drive, states = _states(m, 3)
    stream = NodeStream(tmp_path / "s.bin", system.mesh.n_node)
    rec = StreamRecorder(system, dyn, drive, 4, stream, chunk=1)
    assert states[0].contact is not None  # the string at rest lies on the wall
    rec.record(states[0])
    rec.record(replace(states[1], contact=None))
    rec.run_record(Status.SUCCESS, "", Stats())
    back = np.concatenate(list(NodeStream.blocks(tmp_path / "s.bin", stream.dtype, 4)))
    assert np.any(back["contact_force"][0] > 0) and np.all(back["contact_force"][1] == 0.0)
    fresh = Recorder(system, dyn, drive, 2)
    fresh.record(replace(states[1], contact=None))
    np.testing.assert_array_equal(back["u"][1], fresh._u[0])
    np.testing.assert_array_equal(back["v"][1], fresh._v[0])


def test_memory_of_a_streamed_run_does_not_grow_with_its_length(model, tmp_path):
    """Python-side allocations (numpy's included) at their peak: five times the simulated
    time costs less than a tenth of the node fields the longer run's extra states would hold
    in memory (what a run without streaming holds); the rest, the paths at four positions,
    is 13 numbers per state against 13 per node (35 nodes here)."""
    nodes, velocity = stream_layout(model)
    peaks, outputs = [], []
    for duration in (0.2, 1.0):
        tracemalloc.start()
        rec = record_run(
            model, tmp_path / f"{duration}.bin", nodes=nodes, velocity=velocity,
            duration=duration,
        )
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        outputs.append(rec.t.size)
    per_state = 8 * rec.s.size * 13  # u, v (6 each) and the wall force of every node, float64
    extra_fields = (outputs[1] - outputs[0]) * per_state
    assert extra_fields > 1e6  # the comparison means something: over a megabyte
    assert peaks[1] - peaks[0] < 0.1 * extra_fields, (peaks, extra_fields)


def test_a_streamed_run_has_the_numbers_of_simulate(both):
    sol, rec, _ = both
    assert rec.status is Status.SUCCESS and sol.success
    np.testing.assert_array_equal(rec.t, sol.t)
    for s in rec.positions:
        np.testing.assert_array_equal(rec.trajectory(s)[1], sol.trajectory(s)[1])
        np.testing.assert_array_equal(rec.trajectory(s)[2], sol.trajectory(s)[2])
    dtype = stream_dtype(rec.nodes.size, np.float32)
    back = np.concatenate(list(NodeStream.blocks(rec.nodes_file, dtype, 64)))
    np.testing.assert_array_equal(back["u"], sol.u[:, rec.nodes])
    np.testing.assert_array_equal(back["v"], sol.v[:, rec.nodes].astype(np.float32))
    with pytest.raises(KeyError, match="not a measuring position"):
        rec.track(0.123)


def test_the_summary_of_a_record_is_the_summary_of_the_solution(both):
    sol, rec, _ = both
    a, b = summarize(sol), summarize(rec)
    a.pop("wall_time_s")  # each run's own solver wall time
    b.pop("wall_time_s")
    assert json.dumps(a, sort_keys=True, default=str) == json.dumps(b, sort_keys=True, default=str)


def test_save_record_writes_the_file_save_result_writes(both):
    sol, rec, folder = both
    save_result(sol, folder / "held.nc")
    save_record(rec, folder / "streamed.nc")
    with (
        xr.open_dataset(folder / "held.nc", engine="h5netcdf") as a,
        xr.open_dataset(folder / "streamed.nc", engine="h5netcdf") as b,
    ):
        a.load()
        b.load()
        for ds in (a, b):
            ds.attrs.pop("solver_settings")  # holds each run's own wall time
        xr.testing.assert_identical(a, b)  # variables, coordinates, attributes, numbers
        assert set(a.coords) == set(b.coords) and "coordinates" not in b.attrs
    with h5py.File(folder / "streamed.nc") as f:
        for name in ("u", "v", "contact_force"):
            d = f[name]
            assert d.compression == "gzip" and d.shuffle and d.fletcher32, name


def test_save_record_refuses_a_record_without_its_stream(both, tmp_path):
    _, rec, _ = both
    with pytest.raises(ValueError, match="no node fields"):
        save_record(replace(rec, nodes_file=None), tmp_path / "r.nc")


def test_an_interrupted_record_streams_every_recorded_state(model, tmp_path):
    calls = {"n": 0}

    def stop() -> bool:
        calls["n"] += 1
        return calls["n"] >= 300  # after 300 accepted steps

    nodes, velocity = stream_layout(model)
    rec = record_run(
        model, tmp_path / "n.bin", nodes=nodes, velocity=velocity, duration=5.0, stop=stop
    )
    assert rec.status is Status.INTERRUPTED and 2 < rec.t.size
    size = (tmp_path / "n.bin").stat().st_size
    assert size == rec.t.size * stream_dtype(nodes.size, velocity).itemsize
    save_record(rec, tmp_path / "r.nc")
    with xr.open_dataset(tmp_path / "r.nc", engine="h5netcdf") as ds:
        assert ds["u"].shape[0] == rec.t.size and float(ds.time[-1]) == rec.t[-1]


def _streams(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.endswith("-nodes.bin")]


def test_a_job_removes_its_stream_however_it_ends(model, tmp_path, monkeypatch):
    summary = run_job(model, tmp_path / "done", duration=0.5, figures=False)
    assert summary["status"] == "SUCCESS" and not _streams(tmp_path / "done")
    assert (tmp_path / "done" / "result.nc").is_file()
    # a study's quick case keeps no result: nothing is streamed, the summary is the same
    quick = run_job(model, tmp_path / "quick", duration=0.5, figures=False, result=False)
    assert not (tmp_path / "quick" / "result.nc").exists() and not _streams(tmp_path / "quick")
    assert quick["positions"] == summary["positions"]

    def second_signal(t: float, total: float, steps: int) -> None:
        if t > 0.2:
            raise KeyboardInterrupt  # what a second Ctrl-C raises mid-run

    with pytest.raises(KeyboardInterrupt):
        run_job(model, tmp_path / "stopped", duration=0.5, callback=second_signal)
    assert not _streams(tmp_path / "stopped")

    def broken(*args, **kwargs):
        raise RuntimeError("no disk")

    monkeypatch.setattr(job_module, "write_outputs", broken)
    with pytest.raises(RuntimeError, match="no disk"):
        run_job(model, tmp_path / "failed", duration=0.5)
    assert not _streams(tmp_path / "failed")


def _long_record(model, n: int) -> RunRecord:
    """A synthetic record of ``n`` outputs at 2 ms: circles at the measuring positions."""
    pos = np.asarray(model.numerics.measuring_positions, dtype=float)
    t = 0.002 * np.arange(n)
    phase = 2 * np.pi * 5 * t[:, None] + np.arange(pos.size)
    system = build_system(model)
    return RunRecord(
        model=model,
        s=system.mesh.s,
        clearance=system.contact.clearance,
        t=t,
        positions=pos,
        x=1e-3 * np.cos(phase),
        y=1e-3 * np.sin(phase) * (1 + 0.1 * (np.arange(n) == n // 3))[:, None],
        contact_force=np.zeros((n, pos.size)),
        status=Status.SUCCESS,
        message="",
    )


def test_a_long_run_is_thinned_for_its_figures_and_a_short_one_drawn_whole(model):
    long = _long_record(model, 5 * FIGURE_POINTS)
    fig = plot_timeseries(long)
    drawn = [line for ax in fig.axes for line in ax.get_lines() if line.get_label() != ""]
    ys = [line for line in fig.axes[1].get_lines() if len(line.get_xdata()) > 2]
    assert ys and all(len(line.get_xdata()) <= FIGURE_POINTS + 2 for line in drawn)
    # the envelope keeps the peak (the sample 10 % above the circle)
    assert max(float(np.max(line.get_ydata())) for line in ys) == pytest.approx(
        1e3 * float(np.max(long.y)), rel=1e-12
    )
    fig = plot_trajectories(long)
    paths = [line for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata()) > 2]
    assert paths and all(len(line.get_xdata()) <= FIGURE_POINTS + 10 for line in paths)
    short = _long_record(model, 1000)
    fig = plot_timeseries(short)
    assert {len(line.get_xdata()) for line in fig.axes[0].get_lines()} >= {1000}
