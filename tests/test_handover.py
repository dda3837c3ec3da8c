"""A solution handed to another process: the node fields through a file in shared memory,
the rest as a pickle; the same solution comes out either way."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from bhadyn.model import load_model
from bhadyn.solve import RunRecord, record_run, simulate
from bhadyn.studies import handover


@pytest.fixture(scope="module")
def sol():
    model = load_model("lab-rig", ["numerics.elements=12", "operation.rpm=300"])
    return simulate(model, duration=0.1)


def _same(a, b) -> None:
    for name in ("s", "t", "u", "v", "contact_force", "clearance"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.model == b.model and a.status == b.status and a.message == b.message
    assert dict(a.stats) == dict(b.stats)


@pytest.mark.skipif(not handover.SHARED_MEMORY.is_dir(), reason="no /dev/shm")
def test_the_node_fields_go_through_shared_memory_and_the_file_is_removed(sol, monkeypatch):
    if shutil.disk_usage(handover.SHARED_MEMORY).free < 4 * sol.u.nbytes:
        pytest.skip("no room in /dev/shm")
    monkeypatch.setattr(handover, "MARGIN", 0)
    data, path = handover.pack(sol, {"extra": 1})
    assert path is not None and path.parent == handover.SHARED_MEMORY and path.is_file()
    assert len(data) < sol.u.nbytes / 10  # the fields are not in the pickle
    back, extra = handover.unpack(data)
    assert not path.exists()  # removed once mapped
    assert extra == {"extra": 1}
    _same(back, sol)
    assert not back.u.flags.writeable


def test_without_room_in_shared_memory_the_fields_travel_in_the_pickle(sol, monkeypatch):
    for folder, margin in ((Path("/nonexistent-shm"), handover.MARGIN), (None, 2**62)):
        if folder is not None:
            monkeypatch.setattr(handover, "SHARED_MEMORY", folder)
        monkeypatch.setattr(handover, "MARGIN", margin)
        data, path = handover.pack(sol)
        assert path is None and len(data) > sol.u.nbytes
        back, extra = handover.unpack(data)
        assert extra is None
        _same(back, sol)
        monkeypatch.undo()


def test_an_interrupted_pack_leaves_nothing_in_shared_memory(sol, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(handover.pickle, "dumps", interrupted)
    before = set(handover.SHARED_MEMORY.iterdir()) if handover.SHARED_MEMORY.is_dir() else set()
    with pytest.raises(KeyboardInterrupt):
        handover.pack(sol)
    after = set(handover.SHARED_MEMORY.iterdir()) if handover.SHARED_MEMORY.is_dir() else set()
    assert after == before


def test_a_streamed_runs_record_goes_through_shared_memory_too(tmp_path, monkeypatch):
    """The record of a streamed run (the paths at the measuring positions) is handed over
    like a solution: its growing arrays in the file, the same record out."""
    model = load_model("lab-rig", ["numerics.elements=12", "operation.rpm=300"])
    rec = record_run(model, tmp_path / "nodes.bin", duration=0.1)
    monkeypatch.setattr(handover, "MARGIN", 0)
    data, path = handover.pack(rec, "extra")
    if handover.SHARED_MEMORY.is_dir():
        assert path is not None  # the growing arrays are in the file, not the pickle
        assert path.stat().st_size == sum(
            getattr(rec, name).nbytes for name in ("t", "x", "y", "contact_force")
        )
    back, extra = handover.unpack(data)
    assert extra == "extra" and type(back) is RunRecord
    for name in ("s", "t", "x", "y", "contact_force", "clearance", "positions", "nodes"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    assert back.nodes_file == rec.nodes_file and back.status == rec.status
    assert path is None or not path.exists()
