"""Faults: nothing lost, nothing mixed, no orphans.

- Ctrl-C (SIGINT) or SIGTERM during ``bhadyn run`` stops at the end of the step and keeps
  everything computed (exit 130 / 143);
- a failure at any time (the initial static solve, a step, an error before the first step)
  keeps what exists and says what failed (exit 1);
- a second run into a folder that a run holds refuses (exit 2);
- killing a study's parent (SIGKILL) takes its pool workers with it, and the resume completes;
- a damaged case (truncated, corrupted, interrupted, another model) is run again on resume.

The subprocess tests run the real command line, in their short form: small meshes, a few
seconds each.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import bhadyn.studies.job as job_module
from bhadyn.cli.app import app
from bhadyn.io import LOCK_FILE, load_result
from bhadyn.model import load_model
from bhadyn.studies import CASE_FILE, Study, run_study

#: The command line in a subprocess.
BHADYN = [sys.executable, "-c", "from bhadyn.cli import app; app()"]
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
#: A coarse, quick model (30 elements) for runs that are stopped part way.
COARSE = ["numerics.elements=30", "window.transient_revolutions=1"]
COARSE_SETS = [a for s in COARSE for a in ("--set", s)]


def _wait_for(condition: Any, timeout: float = 120.0, what: str = "") -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _workers_of(parent: int) -> list[int]:
    """The multiprocessing pool workers (spawned) whose parent is ``parent``."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            ppid = int((proc / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (proc / "cmdline").read_bytes()
        except (OSError, ValueError, IndexError):
            continue
        if ppid == parent and b"spawn_main" in cmd:
            found.append(int(proc.name))
    return found


@pytest.fixture
def started() -> Any:
    """The subprocesses a test starts; whatever is left of them is killed at its end."""
    procs: list[int] = []
    yield procs
    for pid in procs:
        if _alive(pid):
            os.kill(pid, signal.SIGKILL)


def _start_run(out: Path, duration: float = 2000.0) -> subprocess.Popen[bytes]:
    """``bhadyn run`` of a long coarse run into ``out``, once it has begun (model.toml)."""
    proc = subprocess.Popen(
        [*BHADYN, "run", *COARSE_SETS, "--duration", str(duration), "--out", str(out), "--quiet"],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    _wait_for(lambda: (out / "model.toml").is_file() or proc.poll() is not None, what="a run")
    assert proc.poll() is None, proc.communicate()
    return proc


pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="signals and /proc: Linux")


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_a_run_keeps_everything_computed(
    tmp_path: Path, started: list[int], sig: int, code: int
):
    out = tmp_path / "run"
    proc = _start_run(out)
    started.append(proc.pid)
    time.sleep(1.0)  # into the steps
    # A second run into the same folder refuses while the first holds it.
    second = CliRunner().invoke(app, ["run", *COARSE_SETS, "--out", str(out), "--quiet"])
    assert second.exit_code == 2, second.output
    assert "another bhadyn job is writing into this folder" in " ".join(second.stderr.split())
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err.decode()
    assert f"interrupted by {signal.Signals(sig).name}" in " ".join(err.decode().split())
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "INTERRUPTED"
    reached = summary["time_reached_s"]
    assert 0 < reached < 2000 and summary["duration_s"] == 2000
    sol = load_result(out / "result.nc")
    assert sol.t[-1] == pytest.approx(reached) and sol.status.name == "INTERRUPTED"
    for name in ("model.toml", "trajectories.png", "timeseries.png"):
        assert (out / name).stat().st_size > 0, name
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [LOCK_FILE, "model.toml", "provenance.json", "result.nc", "summary.json",
         "timeseries.png", "trajectories.png"]
    )


def test_a_failed_initial_static_solve_keeps_the_model_and_says_why(tmp_path: Path):
    res = CliRunner().invoke(
        app, ["run", "--set", "numerics.static_max_iterations=1", "--out", str(tmp_path)]
    )
    assert res.exit_code == 1, res.output
    assert "initial static solve failed" in " ".join(res.stderr.split())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "FAILED" and summary["time_reached_s"] == 0.0
    assert "did not converge" in summary["message"]
    assert load_model(tmp_path / "model.toml").numerics.static_max_iterations == 1
    assert load_result(tmp_path / "result.nc").t.size == 0


def test_a_failed_step_keeps_the_states_so_far(tmp_path: Path):
    # two Newton iterations at the coarsest step: enough through the first part of the ramp,
    # too few once the spin and the contacts grow, so the run fails part-way (at ~0.4 s)
    sets = [*COARSE, "solver.newton_max_iterations=2", "solver.dt_min=0.001"]
    res = CliRunner().invoke(
        app, ["run", *[a for s in sets for a in ("--set", s)], "--out", str(tmp_path)]
    )
    assert res.exit_code == 1, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "STEP_TOO_SMALL"
    sol = load_result(tmp_path / "result.nc")
    assert sol.t.size > 2 and sol.t[-1] == pytest.approx(summary["time_reached_s"])
    assert (tmp_path / "trajectories.png").is_file()


def test_an_error_before_the_first_step_is_the_runs_status(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    def broken(*args: Any, **kwargs: Any) -> Any:
        raise ArithmeticError("the mesh is broken")

    monkeypatch.setattr(job_module, "record_run", broken)
    res = CliRunner().invoke(app, ["run", "--out", str(tmp_path)])
    assert res.exit_code == 1, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "FAILED" and "the mesh is broken" in summary["message"]
    assert (tmp_path / "model.toml").is_file() and not (tmp_path / "result.nc").exists()


#: Two cases of a few seconds each: long enough to be stopped in the middle.
SLOW_CASES = Study(
    name="slow",
    set={
        "numerics.elements": 30,
        "window.transient_revolutions": 1,
        "solver.duration": 60.0,
        "numerics.measuring_positions": [0.3, 1.0],
    },
    axes=(("operation.rpm", (100, 120)),),
)


def _study_file(tmp_path: Path) -> Path:
    sets = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in SLOW_CASES.set.items())
    path = tmp_path / "slow.toml"
    path.write_text(f'[study]\nname = "slow"\n[study.set]\n{sets}\n'
                    '[study.axes]\n"operation.rpm" = [100, 120]\n')
    return path


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_a_studys_workers_end_with_it_and_the_resume_completes(
    tmp_path: Path, started: list[int], sig: int
):
    out = tmp_path / "study"
    proc = subprocess.Popen(
        [*BHADYN, "study", str(_study_file(tmp_path)), "--workers", "2", "--out", str(out),
         "--quiet"],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    started.append(proc.pid)
    cases = [out / "cases" / "rpm-100", out / "cases" / "rpm-120"]
    _wait_for(
        lambda: all((c / "model.toml").is_file() for c in cases) or proc.poll() is not None,
        what="both cases to start",
    )
    workers = _workers_of(proc.pid)
    started.extend(workers)
    assert proc.poll() is None and len(workers) == 2, (workers, proc.poll())
    os.kill(proc.pid, sig)  # the parent only, not its process group
    _, err = proc.communicate(timeout=60)
    if sig == signal.SIGINT:
        assert proc.returncode == 130, err.decode()
        assert "the same command resumes" in " ".join(err.decode().split())
    _wait_for(lambda: not any(_alive(w) for w in workers), timeout=10, what="the workers")
    done = [(c / CASE_FILE).is_file() for c in cases]
    assert not all(done)  # stopped part way
    res = run_study(SLOW_CASES, out, workers=2)
    assert [c.how for c in res.cases] == ["skipped" if d else "run" for d in done]
    assert not res.failed
    for c in cases:
        assert json.loads((c / CASE_FILE).read_text())["status"] == "SUCCESS"


#: A tiny two-case grid (about a second a case) for the resume checks.
TINY = Study(
    name="tiny",
    set={
        "numerics.elements": 12,
        "solver.revolutions": 1.5,
        "window.transient_revolutions": 0.5,
        "operation.ramp_time": 0.1,
        "solver.dt": 0.004,
        "solver.output_interval": 0.008,
        "numerics.measuring_positions": [0.3, 1.0],
    },
    axes=(("operation.rpm", (100, 300)),),
)


def _damage_truncate(case: Path) -> None:
    data = (case / "result.nc").read_bytes()
    (case / "result.nc").write_bytes(data[: len(data) // 2])


def _damage_flip(case: Path) -> None:
    data = bytearray((case / "result.nc").read_bytes())
    for i in range(len(data) // 3, len(data) - 100, 97):
        data[i] ^= 0x5A
    (case / "result.nc").write_bytes(bytes(data))


def _damage_interrupted(case: Path) -> None:
    summary = json.loads((case / "summary.json").read_text())
    summary["status"] = "INTERRUPTED"
    (case / "summary.json").write_text(json.dumps(summary))


def _damage_other_model(case: Path) -> None:
    (case / "model.toml").write_text((case / "model.toml").read_text() + "\n# edited\n")


def _damage_short_result(case: Path) -> None:
    """A result.nc of a run stopped early, beside a summary that claims success."""
    model = load_model(case / "model.toml")
    from bhadyn.io import save_result
    from bhadyn.solve import simulate

    save_result(simulate(model, duration=0.3), case / "result.nc")


@pytest.mark.parametrize(
    "damage",
    [_damage_truncate, _damage_flip, _damage_interrupted, _damage_other_model,
     _damage_short_result],
    ids=["truncated", "corrupted", "interrupted", "other-model", "short-result"],
)
def test_a_damaged_case_is_run_again_on_resume(tmp_path: Path, damage: Any):
    first = run_study(TINY, tmp_path, workers=1)
    assert [c.how for c in first.cases] == ["run", "run"]
    damage(tmp_path / "cases" / "rpm-300")
    again = run_study(TINY, tmp_path, workers=1)
    assert [c.how for c in again.cases] == ["skipped", "run"]
    assert not again.failed
    sol = load_result(tmp_path / "cases" / "rpm-300" / "result.nc")
    assert sol.t[-1] == pytest.approx(first.cases[1].summary["time_reached_s"])


def test_a_study_folder_held_by_another_call_refuses(tmp_path: Path):
    from bhadyn.io import FolderBusyError, folder_lock

    with folder_lock(tmp_path), pytest.raises(FolderBusyError):
        run_study(TINY, tmp_path, workers=1)
    assert not (tmp_path / "cases").exists()
