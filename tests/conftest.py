"""Shared fixtures: small uniform models and the raw numbers of the laboratory rig (docs/model.md,
the rig).

The rig's numbers are written out here by hand from docs/model.md, the rig rather than read back
from
:mod:`bhadyn.model.config`, so that a wrong default cannot agree with itself.
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest

from bhadyn.model import BHAModel, load_model

#: Standard gravity, m/s² (the value every check assumes).
GRAVITY = 9.80665

# docs/model.md, the rig, by hand: the rod, its material and the tube.
LAB_LENGTH = 2.0  # m
LAB_OD = 0.005  # m
LAB_HOLE = 0.008  # m
LAB_E = 3e9  # Pa
LAB_RHO = 1200.0  # kg/m³
LAB_NU = 0.47
LAB_AREA = math.pi / 4 * LAB_OD**2  # m²
LAB_I = math.pi / 64 * LAB_OD**4  # m⁴
LAB_EI = LAB_E * LAB_I  # 0.0920 N·m²
LAB_MASS_PER_LENGTH = LAB_RHO * LAB_AREA  # 0.02356 kg/m
LAB_WEIGHT_PER_LENGTH = LAB_MASS_PER_LENGTH * GRAVITY  # 0.2311 N/m
LAB_CLEARANCE = (LAB_HOLE - LAB_OD) / 2  # 1.5 mm

#: Material properties of the built-in library, by hand (density kg/m³, E Pa, ν).
MATERIAL_VALUES = {
    "pmma": (1200.0, 3e9, 0.47),
    "steel": (7850.0, 210e9, 0.30),
}


def uniform_dict(
    length: float = LAB_LENGTH,
    od: float = LAB_OD,
    material: str = "pmma",
    elements: int = 40,
    top: str = "pinned",
    bit: str = "pinned",
    *,
    hole: float | None = None,
    inclination: float = math.pi / 2,
    measuring_positions: tuple[float, ...] = (),
    timoshenko: bool = False,
) -> dict[str, Any]:
    """Raw mapping of a uniform solid rod: one collar section, no measuring positions."""
    return {
        "name": "uniform",
        "bha": {
            "sections": [
                {"kind": "collar", "length": length, "outer_diameter": od, "material": material}
            ]
        },
        "wellbore": {
            "diameter": 1.6 * od if hole is None else hole,
            "inclination": inclination,
        },
        "operation": {"rpm": 0.0, "wob": 0.0},
        "boundary": {"top": top, "bit": bit},
        "numerics": {
            "elements": elements,
            "measuring_positions": list(measuring_positions),
            "timoshenko": timoshenko,
        },
    }


def uniform_model(
    length: float = LAB_LENGTH,
    od: float = LAB_OD,
    material: str = "pmma",
    elements: int = 40,
    top: str = "pinned",
    bit: str = "pinned",
    overrides: Mapping[str, Any] | None = None,
    **kw: Any,
) -> BHAModel:
    """A uniform solid rod built through :func:`bhadyn.load_model` (see :func:`uniform_dict`).

    ``overrides`` are dotted paths, as ``--set`` takes them.
    """
    raw = uniform_dict(length, od, material, elements, top, bit, **kw)
    return load_model(raw, dict(overrides or {}))


@pytest.fixture
def make_uniform() -> Callable[..., BHAModel]:
    """The :func:`uniform_model` builder, as a fixture."""
    return uniform_model


def span_mode(res: Any, s_lo: float, s_hi: float) -> Any:
    """The lowest mode of a modal result ``res`` whose kinetic energy is > 90 % vertical motion
    (uy) of the nodes in [s_lo, s_hi] m from the bit: a span's own mode."""
    from bhadyn.model import DOF_PER_NODE, UY

    system = res.system
    free = system.free
    node, local = free // DOF_PER_NODE, free % DOF_PER_NODE
    s = system.mesh.s[node]
    Mf = system.reduce(system.M)
    for mode in res.modes:
        phi = mode.shape.real
        e = phi * (Mf @ phi)
        if e[(local == UY) & (s >= s_lo) & (s <= s_hi)].sum() > 0.9 * e.sum():
            return mode
    raise AssertionError("no span mode")


#: A CLI run of about a second: coarse mesh, 300 r/min, one revolution discarded, the default
#: measuring positions (``--set`` values).
TINY_SETS = [
    "numerics.elements=24",
    "solver.dt=0.002",
    "solver.output_interval=0.004",
    "operation.ramp_time=0.2",
    "window.transient_revolutions=1",
    "operation.rpm=300",
]


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--perturb-roundoff",
        action="store_true",
        help="assemble the elements in reverse order and nudge them by 4 ulp "
        "(BHADYN_PERTURB_ROUNDOFF=1, inherited by the commands the tests start): every result "
        "moves in its last digits, and no outcome may change (CI's second pass)",
    )


def pytest_configure(config: pytest.Config) -> None:
    if config.getoption("--perturb-roundoff"):
        import os

        from bhadyn.fe.assembly import ROUNDOFF_PERTURBATION_ENV

        os.environ[ROUNDOFF_PERTURBATION_ENV] = "1"


def pytest_report_header(config: pytest.Config) -> str | None:
    import os

    from bhadyn.fe.assembly import roundoff_perturbed

    if roundoff_perturbed():
        threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
        return f"bhadyn: round-off perturbation on (OPENBLAS_NUM_THREADS={threads})"
    return None


# ----- a real Dask cluster on loopback ------------------------------------------------------

#: Seconds the cluster's processes get to start (a worker imports Dask; the machine may be
#: busy) and to end once asked.
DASK_START_TIMEOUT = 90.0
DASK_STOP_TIMEOUT = 10.0


@dataclasses.dataclass
class DaskProcesses:
    """A ``dask scheduler`` and its ``dask worker`` processes on 127.0.0.1.

    ``address`` is the scheduler's ``tcp://127.0.0.1:PORT``; ``workers`` maps each worker's
    name (``w0``, ``w1``, ...) to its process (started with ``--no-nanny``, so that the
    process is the worker itself: killing it loses the worker); ``log`` holds their output.
    """

    address: str
    scheduler: subprocess.Popen[bytes]
    workers: dict[str, subprocess.Popen[bytes]]
    log: Path

    def stop(self) -> None:
        """End every process (SIGTERM, then SIGKILL after :data:`DASK_STOP_TIMEOUT` s)."""
        procs = [*self.workers.values(), self.scheduler]
        for proc in procs:
            if proc.poll() is None:
                proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=DASK_STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=DASK_STOP_TIMEOUT)


def start_dask_processes(directory: Path, n_workers: int = 2) -> DaskProcesses:
    """Start ``dask scheduler`` on a free loopback port (``--port 0``, the address read
    back from its scheduler file) and ``n_workers`` ``dask worker`` processes of one thread,
    without dashboards, in ``directory``; return once every worker has joined.

    Loopback only, and bounded: the workers end by themselves within 60 s of losing the
    scheduler (``--death-timeout``), the scheduler after 600 s without work
    (``--idle-timeout``), should the test process die before its finalizer runs.
    """
    import json
    import sys
    import time

    distributed = pytest.importorskip("dask.distributed")
    dask_cli = Path(sys.executable).with_name("dask")
    cli = [str(dask_cli)] if dask_cli.is_file() else [sys.executable, "-m", "dask"]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    directory.mkdir(parents=True, exist_ok=True)
    log = directory / "dask.log"
    sink = log.open("ab")
    sched_file = directory / "scheduler.json"
    common = {"cwd": directory, "env": env, "stdout": sink, "stderr": subprocess.STDOUT}
    scheduler = subprocess.Popen(
        [*cli, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
         "--scheduler-file", str(sched_file), "--idle-timeout", "600"],
        **common,  # type: ignore[call-overload]
    )
    procs = DaskProcesses("", scheduler, {}, log)
    try:
        end = time.monotonic() + DASK_START_TIMEOUT
        while not sched_file.is_file() or not sched_file.read_text().strip():
            if scheduler.poll() is not None or time.monotonic() > end:
                raise RuntimeError(f"dask scheduler did not start: {log.read_text()[-2000:]}")
            time.sleep(0.1)
        procs.address = json.loads(sched_file.read_text())["address"]
        assert procs.address.startswith("tcp://127.0.0.1:"), procs.address
        for i in range(n_workers):
            procs.workers[f"w{i}"] = subprocess.Popen(
                [*cli, "worker", procs.address, "--name", f"w{i}", "--nthreads", "1",
                 "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                 "--local-directory", str(directory / f"w{i}"), "--death-timeout", "60"],
                **common,  # type: ignore[call-overload]
            )
        with distributed.Client(procs.address, timeout=DASK_START_TIMEOUT) as client:
            client.wait_for_workers(n_workers, timeout=DASK_START_TIMEOUT)
    except BaseException:
        procs.stop()
        raise
    finally:
        sink.close()
    return procs


@pytest.fixture
def dask_processes(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DaskProcesses]:
    """A real Dask cluster of two one-thread workers on loopback, for one test (which may
    kill its workers); every process is stopped at the end."""
    procs = start_dask_processes(tmp_path_factory.mktemp("dask"))
    try:
        yield procs
    finally:
        procs.stop()


@pytest.fixture(scope="module")
def dask_processes_shared(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DaskProcesses]:
    """The cluster of :func:`dask_processes`, shared by the tests of a module (none may
    kill its workers)."""
    procs = start_dask_processes(tmp_path_factory.mktemp("dask"))
    try:
        yield procs
    finally:
        procs.stop()
