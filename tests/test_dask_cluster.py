"""A study on a real Dask cluster that loses a worker mid-study (SIGKILL): the study completes,
every case has its folder and summary, the summaries equal a local run's, and no case whose
result had already come back is computed again.

The cluster is real (``dask scheduler`` and two ``dask worker`` processes of one thread, on
loopback, :func:`conftest.start_dask_processes`); the study is the command line, ``bhadyn study
FILE --scheduler tcp://127.0.0.1:PORT``, over four short cases (20 elements, 6 revolutions:
about a second each on an idle core). Every process is stopped by the fixture's finalizer, and
every wait is bounded.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from bhadyn.studies import CASE_FILE, run_study
from conftest import DaskProcesses

#: Four short cases over the rig (the wall friction varied, so every case turns as long).
STUDY = """\
[study]
name = "fault"
[study.set]
"numerics.elements" = 20
"solver.revolutions" = 6
"window.transient_revolutions" = 1
"operation.ramp_time" = 0.1
"solver.dt" = 0.004
"solver.output_interval" = 0.008
"numerics.measuring_positions" = [0.3, 1.0]
[study.axes]
"wellbore.friction" = [0.1, 0.2, 0.3, 0.4]
"""
CASES = ["friction-0.1", "friction-0.2", "friction-0.3", "friction-0.4"]

#: summary.json keys that legitimately differ between two runs of one model.
UNSTABLE = {"wall_time_s"}
#: Relative tolerance of the numbers of a case run on the cluster against the same case run
#: here: the same model through the same code on the same machine is expected to give the
#: same bits; 1e-9 leaves room only for a BLAS that splits a sum differently in another
#: process, far below any physical digit (ranges are quoted to 1e-3 mm of ~1 mm).
REL_TOL = 1e-9
#: Seconds to wait for the first case, and for the whole study after the kill.
FIRST_CASE_TIMEOUT = 180.0
STUDY_TIMEOUT = 240.0
#: Seconds for the scheduler to hear that the client released a result.
RELEASE_TIMEOUT = 5.0

BHADYN = [sys.executable, "-c", "from bhadyn.cli import app; app()"]
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


def _same(a: Any, b: Any, where: str = "") -> list[str]:
    """Where ``a`` and ``b`` differ: floats beyond :data:`REL_TOL`, anything else at all."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [f"{where}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a if k not in UNSTABLE for d in _same(a[k], b[k], f"{where}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} against {len(b)} items"]
        pairs = enumerate(zip(a, b, strict=True))
        return [d for i, (x, y) in pairs for d in _same(x, y, f"{where}.{i}")]
    if isinstance(a, float) and isinstance(b, float):
        return [] if math.isclose(a, b, rel_tol=REL_TOL) else [f"{where}: {a!r} != {b!r}"]
    return [] if a == b else [f"{where}: {a!r} != {b!r}"]


def _summary(case: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((case / "summary.json").read_text())
    return data


def _case_of(key: Any) -> str:
    """The case of a study task's Dask key (``bhadyn-<case>-<hex>``), or "" for another."""
    text = str(key)
    return text[len("bhadyn-") :].rsplit("-", 1)[0] if text.startswith("bhadyn-") else ""


def _victim(client: Any, workers: dict[str, Any], back: set[str]) -> str:
    """The worker to kill once the cases ``back`` have come back: the one that holds most of
    their results, if the cluster still holds any (it should not: they are released), else
    one that is computing a case."""
    names = {addr: info["name"] for addr, info in client.scheduler_info()["workers"].items()}
    held = {names.get(a): [k for k in keys if _case_of(k) in back] for a, keys in
            client.has_what().items()}
    busy = {names.get(a) for a, keys in client.processing().items() if keys}
    return max(workers, key=lambda n: (len(held.get(n, ())), n in busy))


def _released(client: Any, back: set[str]) -> bool:
    """Whether the scheduler has forgotten the tasks of the cases ``back``."""
    keys = client.run_on_scheduler(lambda dask_scheduler: [str(k) for k in dask_scheduler.tasks])
    return not any(_case_of(k) in back for k in keys)


def test_a_study_survives_a_killed_worker(
    dask_processes: DaskProcesses, tmp_path: Path
) -> None:
    distributed = pytest.importorskip("dask.distributed")
    study_file = tmp_path / "fault.toml"
    study_file.write_text(STUDY)
    out = tmp_path / "cluster"
    proc = subprocess.Popen(
        [*BHADYN, "study", str(study_file), "--scheduler", dask_processes.address, "--out",
         str(out), "--quiet"],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        with distributed.Client(dask_processes.address, timeout=30) as client:
            end = time.monotonic() + FIRST_CASE_TIMEOUT
            while not list(out.glob(f"cases/*/{CASE_FILE}")):
                assert proc.poll() is None, proc.communicate()
                assert time.monotonic() < end, "timed out waiting for the first case"
                time.sleep(0.05)
            back = {p.parent.name for p in out.glob(f"cases/*/{CASE_FILE}")}
            assert len(back) < len(CASES), back  # cases still to come: the kill is mid-study
            # The client releases a result as it takes it; give that message a moment to
            # reach the scheduler (bounded: a client that kept its results never would).
            end = time.monotonic() + RELEASE_TIMEOUT
            while not _released(client, back) and time.monotonic() < end:
                time.sleep(0.05)
            name = _victim(client, dask_processes.workers, back)
            victim = dask_processes.workers[name]
            os.kill(victim.pid, signal.SIGKILL)  # mid-study: the other cases still to come
            victim.wait(timeout=10)
            stdout, stderr = proc.communicate(timeout=STUDY_TIMEOUT)
            assert proc.returncode == 0, stderr.decode()[-3000:]
            # The scheduler saw the worker go; the study finished on the one left.
            assert [i["name"] for i in client.scheduler_info()["workers"].values()] == [
                n for n in dask_processes.workers if n != name
            ]
            log = client.run_on_scheduler(
                lambda dask_scheduler: [
                    (str(t.key), t.finish) for t in dask_scheduler.transition_log
                ]
            )
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=10)
    # Every case was computed, and none that had come back before the kill was computed
    # again: its result was released when it came back, so the lost worker held nothing of it.
    computed = Counter(_case_of(key) for key, finish in log if finish == "memory")
    assert set(computed) == set(CASES), computed
    assert back and all(computed[c] == 1 for c in back), (back, computed)

    # Nothing lost: every case has its folder, summary, result and record.
    for cid in CASES:
        case = out / "cases" / cid
        assert {"summary.json", "result.nc", "model.toml", CASE_FILE} <= {
            p.name for p in case.iterdir()
        }, cid
        assert json.loads((case / CASE_FILE).read_text())["status"] == "SUCCESS", cid
    assert (out / "summary.csv").is_file()

    # The same numbers as a local run of the same study.
    local = run_study(study_file, tmp_path / "local", workers=1, figures=False)
    assert not local.failed
    for cid in CASES:
        differ = _same(_summary(tmp_path / "local" / "cases" / cid), _summary(out / "cases" / cid))
        assert not differ, (cid, differ[:5])
    assert (out / "summary.csv").read_text().splitlines()[0] == (
        (tmp_path / "local" / "summary.csv").read_text().splitlines()[0]
    )
