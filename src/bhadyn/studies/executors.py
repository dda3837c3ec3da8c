"""Where the cases of a study run: in this process, in a pool of spawned processes, or on a
Dask cluster.

Each case travels to its worker as the TOML text of its resolved model; the worker runs
:func:`bhadyn.studies.job.run_job` into the case folder (looked up here at call time, so that
tests may replace ``executors.run_job``). A case's failure is a value (``{"error": text}``),
never a crash of the study. On Dask, the workers send the files back (default) or write
them straight into the case folder when it is on a shared filesystem.

No orphans: a pool worker ignores Ctrl-C (the parent handles it and ends the pool) and watches
its parent; when the parent is gone (killed, even by SIGKILL), the worker ends within
:data:`PARENT_POLL_S` s instead of computing on.
"""

from __future__ import annotations

import atexit
import importlib
import os
import signal
import tempfile
import threading
import time
import tomllib
import traceback
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeAlias

from bhadyn.io import is_internal, write_bytes
from bhadyn.model import model_from_dict
from bhadyn.studies.definition import StudyError
from bhadyn.studies.job import run_job

__all__ = [
    "DASK_CONNECT_TIMEOUT",
    "DaskClient",
    "Done",
    "FollowUp",
    "Outcome",
    "POOL_BROKEN",
    "Task",
    "available_cores",
    "capped_workers",
    "dask_client",
    "error_text",
    "execute_dask",
    "execute_pool",
    "execute_serial",
    "is_lost",
    "run_case_in_dir",
    "run_case_returning_files",
    "watch_parent",
]

#: Seconds a Dask client waits for the scheduler before giving up.
DASK_CONNECT_TIMEOUT = 30
#: Seconds between a pool worker's checks that its parent is alive.
PARENT_POLL_S = 0.5

#: The first line of the error of a case that never finished because the process pool
#: broke (:func:`is_lost`).
POOL_BROKEN = (
    "lost: the process pool broke (a worker process died, or could not start) before this "
    "case finished"
)

#: A ``dask.distributed.Client``; typed loosely because Dask is optional and its client is
#: not fully typed.
DaskClient: TypeAlias = Any


def available_cores() -> int:
    """The number of cores this process may run on: ``os.process_cpu_count()`` (Python
    3.13), else the CPU affinity mask (``os.sched_getaffinity``, where the system has one),
    else ``os.cpu_count()``; at least 1."""
    counter = getattr(os, "process_cpu_count", None)
    if counter is not None:
        count = counter()
    elif hasattr(os, "sched_getaffinity"):
        count = len(os.sched_getaffinity(0))
    else:
        count = os.cpu_count()
    return max(int(count or 1), 1)


def capped_workers(workers: int) -> int:
    """``workers`` local processes capped at :func:`available_cores`: more processes than
    cores only share the cores, each case slower, and cost memory. At least 1."""
    return max(min(int(workers), available_cores()), 1)


def error_text(exc: BaseException) -> str:
    """A case's failure as text: the exception and the last frames of its traceback."""
    tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
    return f"{type(exc).__name__}: {exc}\n{''.join(tb[-3:])}".strip()


def is_lost(error: str | None) -> bool:
    """Whether a case's ``error`` says that the process pool broke under it
    (:data:`POOL_BROKEN`): the case was not computed, rather than failed."""
    return error is not None and error.startswith(POOL_BROKEN)


def run_case_in_dir(model_toml: str, directory: str, light: bool = False) -> dict[str, Any]:
    """Worker task: run one case into ``directory``; return ``{"summary"}`` or ``{"error"}``.

    ``light`` writes only summary.json and model.toml (no result.nc, no figures): what a
    calibration needs of a case. Top level and fed with TOML text so that it pickles by
    reference to any process.
    """
    try:
        model = model_from_dict(tomllib.loads(model_toml))
        if light:
            return {
                "summary": run_job(model, directory, figures=False, result=False, lock=False)
            }
        # no per-case figures: the study draws its own grid from the results
        return {"summary": run_job(model, directory, figures=False, lock=False)}
    except Exception as exc:  # noqa: BLE001 - a case's failure is a value, not a crash
        return {"error": error_text(exc)}


def run_case_returning_files(model_toml: str, light: bool = False) -> dict[str, Any]:
    """Dask task for a worker that does not share DIR: run in a scratch folder and return the
    summary and every file's bytes, ``{"summary", "files": {name: bytes}}``."""
    with tempfile.TemporaryDirectory(prefix="bhadyn-case-") as tmp:
        out = run_case_in_dir(model_toml, tmp, light)
        if "error" not in out:
            out["files"] = {
                p.name: p.read_bytes() for p in sorted(Path(tmp).iterdir()) if not is_internal(p)
            }
        return out


@dataclass(frozen=True)
class Task:
    """One model to run: its group key (the model digest), its TOML text, the folder it runs
    into, and whether it is a summary-only (``light``) case."""

    key: str
    model_toml: str
    directory: Path
    light: bool = False


#: What a worker returns: ``{"summary": ...}`` or ``{"error": text}`` (plus ``"files"`` from
#: a Dask worker that does not share the folder).
Outcome = dict[str, Any]
#: Called in this process with each task and its outcome, as the tasks finish.
Done = Callable[[Task, Outcome], None]


def execute_serial(tasks: Sequence[Task], done: Done) -> None:
    """Run the tasks one after the other in this process."""
    for task in tasks:
        done(task, run_case_in_dir(task.model_toml, str(task.directory), task.light))


def watch_parent(parent: int) -> None:
    """Pool worker initializer: ignore Ctrl-C (the parent ends the pool), end this process
    as soon as its parent ``parent`` (a process id) is gone, and at its normal end skip the
    interpreter's teardown of numba, matplotlib and the rest (0.4 s a worker, which the
    pool's shutdown waits for): the exit runs after the exit handlers registered later (by
    what the cases import), when the results have been sent and the files closed; the pool
    reads no exit code."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    atexit.register(os._exit, 0)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)  # the study that wanted this case is gone: stop computing it

    threading.Thread(target=watch, name="bhadyn-parent-watch", daemon=True).start()


#: Work for a pool once its cases are done: called with the pool (a
#: ``concurrent.futures.Executor``) before it shuts down, or with None where the cases ran in
#: this process or on Dask.
FollowUp = Callable[[Any], None]


def execute_pool(
    tasks: Sequence[Task], workers: int, done: Done, follow_up: FollowUp | None = None
) -> None:
    """Run the tasks in a pool of at most ``workers`` spawned processes (capped at the cores
    available, :func:`capped_workers`), which end with this one (:func:`watch_parent`); then
    ``follow_up(pool)``, so that later work reuses the warm workers."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # "spawn": fresh interpreters, no fork of a parent that may run threads (rich's refresh
    # thread, a Dask client); costs one import of bhadyn per worker.
    pool = ProcessPoolExecutor(
        max_workers=min(capped_workers(workers), len(tasks)),
        mp_context=multiprocessing.get_context("spawn"),
        initializer=watch_parent,
        initargs=(os.getpid(),),
    )
    try:
        futures = {
            pool.submit(run_case_in_dir, t.model_toml, str(t.directory), t.light): t for t in tasks
        }
        for fut in as_completed(futures):
            try:
                outcome = fut.result()
            except BrokenProcessPool as exc:  # a worker died: this case was never finished
                outcome = {"error": f"{POOL_BROKEN}\n{error_text(exc)}"}
            except Exception as exc:  # noqa: BLE001 - a case's failure is a value
                outcome = {"error": error_text(exc)}
            done(futures[fut], outcome)
        if follow_up is not None:
            follow_up(pool)
    except BaseException:
        # Interrupted (Ctrl-C, a signal): end the running cases too, not only the queued ones.
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _distributed() -> Any:
    """The ``dask.distributed`` module: optional, and not fully typed."""
    try:
        return importlib.import_module("dask.distributed")
    except ImportError:
        raise StudyError("--scheduler needs Dask: pip install 'bhadyn[distributed]'") from None


def dask_client(scheduler: str | DaskClient) -> tuple[DaskClient, bool]:
    """A Dask client for ``scheduler`` (an address ``tcp://HOST:PORT`` or a client), and
    whether we own it (and must close it); waits :data:`DASK_CONNECT_TIMEOUT` s at most."""
    distributed = _distributed()
    if not isinstance(scheduler, str):
        return scheduler, False
    _check_address(scheduler)
    try:
        return distributed.Client(scheduler, timeout=DASK_CONNECT_TIMEOUT), True
    except (OSError, TimeoutError) as exc:
        raise StudyError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - Dask refuses a bad address in many ways
        raise StudyError(
            f"--scheduler {scheduler!r}: not a Dask scheduler address ({exc}); allowed: "
            "tcp://HOST:PORT"
        ) from None


def _check_address(scheduler: str) -> None:
    """Refuse a malformed scheduler address before a client is made (a client that fails to
    start lingers for a minute and then complains)."""
    try:
        from distributed.comm.addressing import parse_address, parse_host_port

        scheme, location = parse_address(scheduler)
        if scheme not in ("tcp", "tls", "ws", "wss", "ucx", "inproc"):
            raise ValueError(f"unknown address scheme {scheme!r}")
        if scheme != "inproc":
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        raise StudyError(
            f"--scheduler {scheduler!r}: not a Dask scheduler address ({exc}); allowed: "
            "tcp://HOST:PORT"
        ) from None


def execute_dask(
    tasks: Sequence[Task], client: DaskClient, shared_filesystem: bool, done: Done
) -> None:
    """Run the tasks on the Dask cluster of ``client``; with ``shared_filesystem`` the workers
    write into the case folders (resolved to absolute paths), else they send the files back
    and they are written here.

    Each task's key names its case (``bhadyn-<case folder>-<unique hex>``, as the dashboard
    shows it). A result is released on the cluster as soon as it is here: held there, the
    files of every case would stay in the workers' memory to the end, and a worker lost
    later would make the scheduler compute its finished cases again. A case that a lost
    worker was computing is run again elsewhere by the scheduler."""
    as_completed = _distributed().as_completed
    by_future: dict[Any, Task] = {}
    for t in tasks:
        key = f"bhadyn-{t.directory.name}-{uuid.uuid4().hex}"
        if shared_filesystem:
            args: tuple[Any, ...] = (run_case_in_dir, t.model_toml, str(t.directory.resolve()))
        else:
            args = (run_case_returning_files, t.model_toml)
        by_future[client.submit(*args, t.light, key=key)] = t
    try:
        for fut in as_completed(list(by_future)):
            task = by_future.pop(fut)
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - a case Dask gave up on fails alone
                outcome = {"error": error_text(exc)}
            fut.release()  # here now: the cluster need not keep it (see above)
            for name, blob in outcome.pop("files", {}).items():
                write_bytes(task.directory / name, blob)
            done(task, outcome)
    except BaseException:
        client.cancel(list(by_future))
        raise
