"""Parameter studies (bhadyn.studies, ``bhadyn study``): definitions, case ids, resume, the
three executors (in-process, process pool, Dask on loopback) giving identical summaries, the
summary table and the CLI short form.

The cases are tiny (12 elements, 1.5 revolutions, dt 4 ms): about a second each, so the whole
module stays well under a minute. Their physics is not checked here, only the bookkeeping.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import bhadyn.studies.executors as executors
import bhadyn.studies.report as report
import bhadyn.studies.runner as runner
from bhadyn.cli.app import app
from bhadyn.model import ModelError, dump_toml, load_model
from bhadyn.studies import (
    CASE_FILE,
    SHORT_OVERRIDES,
    Study,
    StudyError,
    StudyFailedError,
    load_study,
    model_digest,
    plan_cases,
    position_reference_rows,
    run_studies,
    run_study,
    study_from_dict,
)

#: The tiny form of a case (see the module docstring).
TINY: dict[str, Any] = {
    "numerics.elements": 12,
    "solver.revolutions": 1.5,
    "window.transient_revolutions": 0.5,
    "operation.ramp_time": 0.1,
    "solver.dt": 0.004,
    "solver.output_interval": 0.008,
    "numerics.measuring_positions": [0.3, 1.0],
}

#: A two-case grid over the rig.
GRID = Study(name="grid", title="tiny rpm grid", set=TINY, axes=(("operation.rpm", (100, 300)),))

#: summary.json keys that legitimately differ between two runs of one model.
UNSTABLE = {"wall_time_s"}


def _summaries(directory: Path) -> dict[str, dict[str, Any]]:
    out = {}
    for f in sorted((directory / "cases").glob("*/summary.json")):
        data = json.loads(f.read_text())
        out[f.parent.name] = {k: v for k, v in data.items() if k not in UNSTABLE}
    return out


def _csv(directory: Path) -> list[dict[str, str]]:
    with (directory / "summary.csv").open() as fh:
        return list(csv.DictReader(fh))


class Counter:
    """Wraps the run_job of bhadyn.studies.executors to count the runs of the in-process
    executor."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, fail: str | None = None):
        self.calls: list[str] = []
        real = executors.run_job

        def counting(model: Any, out_dir: Any, **kw: Any) -> dict[str, Any]:
            self.calls.append(Path(out_dir).name)
            if fail is not None and Path(out_dir).name == fail:
                raise RuntimeError("boom")
            return real(model, out_dir, **kw)

        monkeypatch.setattr(executors, "run_job", counting)


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    """The grid run in this process (shared by the tests that only read it)."""
    out = tmp_path_factory.mktemp("serial")
    return out, run_study(GRID, out, workers=1)


# ----- definitions -----------------------------------------------------------------------


def test_builtin_studies_are_the_reference_studies() -> None:
    studies = {s.name: s for s in load_study("all")}
    assert list(studies) == ["positions", "rpm", "wob", "friction"]
    # docs/model.md, reference studies, typed by hand.
    assert studies["rpm"].axes == (("operation.rpm", (100, 300, 500, 700)),)
    assert studies["wob"].axes == (("operation.wob", (0.0, 0.23, 0.46, 0.69)),)
    assert studies["friction"].axes == (("wellbore.friction", (0.1, 0.2, 0.3, 0.4)),)
    assert studies["friction"].set == {"operation.rpm": 300}
    assert studies["positions"].axes == ()
    assert studies["positions"].set == {"numerics.measuring_positions": [0.05, 0.1, 0.3, 1.0]}
    # The base they hold fixed is the rig's: 100 r/min, WOB 0, μ 0.2, shown at 1.0 m.
    base = plan_cases(studies["positions"])[0].model
    assert (base.operation.rpm, base.operation.wob, base.wellbore.friction) == (100, 0, 0.2)
    assert all(s.position == 1.0 for s in studies.values())


def test_study_file_dotted_keys_nested_or_quoted_and_base_relative(tmp_path: Path) -> None:
    (tmp_path / "m.toml").write_text(dump_toml(load_model(None)))
    text = """
        [study]
        name = "g"
        base = "m.toml"
        [study.set]
        "solver.revolutions" = 5
        numerics.elements = 20
        [study.axes]
        "operation.rpm" = [100, 200]
        wellbore.friction = [0.1, 0.3]
    """
    path = tmp_path / "g.toml"
    path.write_text(text)
    (st,) = load_study(path)
    assert st.base == tmp_path / "m.toml"
    assert st.set == {"solver.revolutions": 5, "numerics.elements": 20}
    assert st.axes == (("operation.rpm", (100, 200)), ("wellbore.friction", (0.1, 0.3)))
    cases = plan_cases(st)
    assert [c.id for c in cases] == [
        "rpm-100_friction-0.1",
        "rpm-100_friction-0.3",
        "rpm-200_friction-0.1",
        "rpm-200_friction-0.3",
    ]
    assert cases[3].model.operation.rpm == 200 and cases[3].model.wellbore.friction == 0.3
    assert cases[0].model.solver.revolutions == 5 and cases[0].model.numerics.elements == 20


@pytest.mark.parametrize(
    "table, words",
    [
        ({"axes": {"operation.rpm": []}}, "non-empty list"),
        ({"axes": {"operation.rpm": 100}}, "non-empty list"),
        ({"axes": {"operation.rpm": [1, 1]}}, "repeat"),
        ({"colour": "red"}, "unknown key"),
        ({"short": "yes"}, "true or false"),
        ({"name": "a b"}, "study.name"),
    ],
)
def test_bad_study_tables_name_the_key(table: dict[str, Any], words: str) -> None:
    with pytest.raises(StudyError, match=words):
        study_from_dict({"study": table})


def test_unknown_study_name() -> None:
    with pytest.raises(StudyError, match="built-in: positions, rpm, wob, friction, all"):
        load_study("nope")


def test_override_order_base_set_short_user_axes() -> None:
    st = Study(
        name="o",
        set={"solver.revolutions": 7, "numerics.elements": 50, "operation.rpm": 150},
        axes=(("operation.rpm", (200,)),),
    )
    (case,) = plan_cases(st, short=True, overrides=["numerics.elements=40"])
    m = case.model
    assert m.solver.revolutions == SHORT_OVERRIDES["solver.revolutions"]  # short after set
    assert m.numerics.elements == 40  # the user's --set after short
    assert m.operation.rpm == 200  # the axis last
    (plain,) = plan_cases(st)
    assert plain.model.solver.revolutions == 7


def test_invalid_case_model_names_the_case() -> None:
    st = Study(name="bad", axes=(("wellbore.friction", (0.1, -1.0)),))
    with pytest.raises(ModelError, match="bad/friction--1"):
        plan_cases(st)


def test_digest_is_of_the_resolved_model() -> None:
    a = load_model(None, {"operation.rpm": 300})
    b = load_model(None, {"operation.rpm": "300 rpm"})
    c = load_model(None, {"operation.rpm": 301})
    assert model_digest(a) == model_digest(b) != model_digest(c)


# ----- running and resuming --------------------------------------------------------------


def test_outputs_of_a_study(serial_run: tuple[Path, Any]) -> None:
    out, res = serial_run
    assert [c.case.id for c in res.cases] == ["rpm-100", "rpm-300"]
    assert all(c.ok and c.how == "run" for c in res.cases)
    for cid in ("rpm-100", "rpm-300"):
        files = {p.name for p in (out / "cases" / cid).iterdir()}
        assert files >= {"result.nc", "summary.json", "model.toml", CASE_FILE}
        # no per-case figures in a study's inner loop: the study draws its own grid
        assert not {"trajectories.png", "timeseries.png"} & files
    for name in ("summary.csv", "study.json", "grid_trajectories.png", "grid_ranges.png"):
        assert (out / name).is_file(), name
    info = json.loads((out / "cases" / "rpm-300" / CASE_FILE).read_text())
    assert info["model_sha256"] == res.cases[1].case.digest
    # run_job's model.toml, written by the worker from the TOML it was sent, hashes the same.
    model_toml = (out / "cases" / "rpm-300" / "model.toml").read_text()
    assert model_digest(res.cases[1].case.model) == hashlib.sha256(model_toml.encode()).hexdigest()


def test_summary_csv_columns_and_rows(serial_run: tuple[Path, Any]) -> None:
    out, _ = serial_run
    with (out / "summary.csv").open() as fh:
        header = next(csv.reader(fh))
    assert header == [
        "case",
        "operation.rpm",
        "s_m",
        "x_range_mm",
        "y_range_mm",
        "x_range_whole_mm",
        "y_range_whole_mm",
        "x_mean_mm",
        "y_mean_mm",
        "contact_fraction",
        "mean_angle_deg",
        "whirl_frequency_hz",
        "whirl_direction",
        "whirl_forward_backward_ratio",
        "state",
        "state_whole",
        "steady_start_s",
        "steady_end_s",
        "status",
    ]
    rows = _csv(out)
    assert [(r["case"], r["operation.rpm"], r["s_m"]) for r in rows] == [
        ("rpm-100", "100.0", "0.3"),
        ("rpm-100", "100.0", "1.0"),
        ("rpm-300", "300.0", "0.3"),
        ("rpm-300", "300.0", "1.0"),
    ]
    summary = json.loads((out / "cases" / "rpm-300" / "summary.json").read_text())
    pos = summary["positions"][1]
    # The CSV carries summary.json's numbers unchanged (csv writes repr of a float).
    assert float(rows[3]["x_range_mm"]) == pos["x_range_mm"]
    assert float(rows[3]["x_range_whole_mm"]) == pos["whole_run"]["x_range_mm"]
    assert float(rows[3]["steady_start_s"]) == summary["window"]["steady"]["start_s"]
    assert rows[3]["whirl_direction"] == pos["whirl"]["direction"]
    assert rows[3]["state"] == pos["state"]


def test_process_pool_and_dask_give_identical_summaries(
    serial_run: tuple[Path, Any], tmp_path: Path
) -> None:
    distributed = pytest.importorskip("dask.distributed")
    serial_out, _ = serial_run
    pool_out = tmp_path / "pool"
    res = run_study(GRID, pool_out, workers=2)
    assert all(c.how == "run" and c.ok for c in res.cases)
    with distributed.LocalCluster(
        n_workers=2,
        processes=True,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        dask_out = tmp_path / "dask"
        res = run_study(GRID, dask_out, scheduler=cluster.scheduler_address)
        assert all(c.how == "run" and c.ok for c in res.cases)
        # Workers that see DIR (here: the same machine) may write into it directly.
        shared_out = tmp_path / "shared"
        res = run_study(
            GRID, shared_out, scheduler=cluster.scheduler_address, shared_filesystem=True
        )
        assert all(c.how == "run" and c.ok for c in res.cases)
    expected = _summaries(serial_out)
    assert len(expected) == 2
    assert _summaries(pool_out) == expected
    assert _summaries(dask_out) == expected
    assert _summaries(shared_out) == expected
    assert _csv(pool_out) == _csv(serial_out) == _csv(dask_out)
    # The Dask workers sent every file back: the folders look as in a local run.
    for cid in ("rpm-100", "rpm-300"):
        local = {p.name for p in (serial_out / "cases" / cid).iterdir()}
        assert {p.name for p in (dask_out / "cases" / cid).iterdir()} == local


def test_resume_skips_finished_cases_and_reruns_changed_ones(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    count = Counter(monkeypatch)
    run_study(GRID, tmp_path, workers=1)
    assert sorted(count.calls) == ["rpm-100", "rpm-300"]
    first = _summaries(tmp_path)

    count.calls.clear()
    res = run_study(GRID, tmp_path, workers=1)
    assert count.calls == []
    assert [c.how for c in res.cases] == ["skipped", "skipped"]
    assert _summaries(tmp_path) == first

    # A study stopped in the middle of a case: its folder lacks the summary -> run again.
    (tmp_path / "cases" / "rpm-300" / "summary.json").unlink()
    count.calls.clear()
    res = run_study(GRID, tmp_path, workers=1)
    assert count.calls == ["rpm-300"]
    assert [c.how for c in res.cases] == ["skipped", "run"]

    # A changed model (a --set) reruns every case it changes.
    count.calls.clear()
    res = run_study(GRID, tmp_path, workers=1, overrides={"wellbore.friction": 0.3})
    assert sorted(count.calls) == ["rpm-100", "rpm-300"]
    assert all(c.case.model.wellbore.friction == 0.3 for c in res.cases)
    info = json.loads((tmp_path / "cases" / "rpm-100" / CASE_FILE).read_text())
    assert info["model_sha256"] == res.cases[0].case.digest


def test_folder_of_bhadyn_run_counts_as_finished(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A case folder without case.json (written by `bhadyn run --out`) is trusted through
    its model.toml."""
    single = Study(name="one", set=TINY)
    run_study(single, tmp_path, workers=1)
    (tmp_path / "cases" / "base" / CASE_FILE).unlink()
    count = Counter(monkeypatch)
    res = run_study(single, tmp_path, workers=1)
    assert count.calls == [] and res.cases[0].how == "skipped"
    assert (tmp_path / "cases" / "base" / CASE_FILE).is_file()


def test_same_model_in_two_studies_runs_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    a = Study(name="a", set=TINY, axes=(("operation.rpm", (100, 300)),))
    b = Study(name="b", set={**TINY, "operation.rpm": 300}, axes=(("wellbore.friction", (0.2,)),))
    count = Counter(monkeypatch)
    res_a, res_b = run_studies([a, b], tmp_path, workers=1)
    assert sorted(count.calls) == ["rpm-100", "rpm-300"]
    assert res_b.cases[0].how == "copied"
    assert (tmp_path / "b" / "cases" / "friction-0.2" / "result.nc").is_file()
    assert res_b.cases[0].summary == res_a.cases[1].summary


def test_studies_finish_in_the_pool_as_in_this_process(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With a pool, the studies of one call write their files and figures in its warm
    workers, side by side; the files are those written in this process. A study a worker
    cannot finish (here: a finisher that cannot be sent to it) is finished here."""
    a = Study(name="a", set=TINY, axes=(("operation.rpm", (100, 300)),))
    b = Study(name="b", set=TINY, axes=(("wellbore.friction", (0.1, 0.3)),))
    serial = run_studies([a, b], tmp_path / "serial", workers=1)
    real = runner.finish_study
    finished_here: list[str] = []

    def here(study: Study, *args: Any, **kw: Any) -> Any:
        finished_here.append(study.name)
        return real(study, *args, **kw)

    # sent to the pool by reference, ``here`` is the real function there; called in this
    # process (the fallback) it counts
    here.__module__, here.__qualname__ = real.__module__, real.__qualname__
    monkeypatch.setattr(report, "finish_study", here)
    monkeypatch.setattr(runner, "finish_study", here)
    pooled = run_studies([a, b], tmp_path / "pool", workers=2)
    assert finished_here == []  # both studies were finished in the pool
    monkeypatch.undo()
    for one, two in zip(serial, pooled, strict=True):
        assert one.rows == two.rows
        assert sorted(f.name for f in one.files) == sorted(f.name for f in two.files)
        assert _csv(one.directory) == _csv(two.directory)
        assert (two.directory / f"{two.study.name}_trajectories.png").stat().st_size > 10_000
    finished_here.clear()

    def closure(study: Study, *args: Any, **kw: Any) -> Any:  # cannot be pickled
        finished_here.append(study.name)
        return real(study, *args, **kw)

    monkeypatch.setattr(runner, "finish_study", closure)
    again = run_studies([a, b], tmp_path / "fallback", workers=2)
    assert sorted(finished_here) == ["a", "b"]
    assert [r.rows for r in again] == [r.rows for r in serial]


def test_a_broken_pool_finishes_the_studies_here(tmp_path: Path) -> None:
    """A pool broken by a dead case worker refuses new work: the studies are finished in
    this process, not lost."""
    a = Study(name="a", set=TINY, axes=(("operation.rpm", (100,)),))
    b = Study(name="b", set=TINY, axes=(("operation.rpm", (300,)),))
    done = run_studies([a, b], tmp_path, workers=1)

    class Broken:
        def submit(self, *args: Any, **kw: Any) -> Any:
            raise RuntimeError("a process in the pool was terminated abruptly")

    plans = [(s, tmp_path / s.name, plan_cases(s)) for s in (a, b)]
    how = {sdir / "cases" / c.id: "run" for _, sdir, cases in plans for c in cases}
    again = runner._results(plans, how, {}, True, Broken())
    assert [r.rows for r in again] == [r.rows for r in done]


def test_several_studies_need_a_folder_each(tmp_path: Path) -> None:
    a = Study(name="a", set=TINY, axes=(("operation.rpm", (100,)),))
    b = Study(name="b", set=TINY, axes=(("operation.rpm", (300,)),))
    with pytest.raises(StudyError, match="a folder each"):
        run_studies([a, b], tmp_path, workers=1, nest=False)
    assert not any(tmp_path.iterdir())


def test_a_failing_case_is_a_value_and_is_retried(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    count = Counter(monkeypatch, fail="rpm-300")
    res = run_study(GRID, tmp_path, workers=1)
    good, bad = res.cases
    assert good.ok and bad.how == "error" and "boom" in (bad.error or "")
    assert [c.case.id for c in res.failed] == ["rpm-300"]
    assert json.loads((tmp_path / "cases" / "rpm-300" / CASE_FILE).read_text())["error"]
    assert [r["status"] for r in _csv(tmp_path)] == ["SUCCESS", "SUCCESS", "ERROR", "ERROR"]
    monkeypatch.undo()
    count = Counter(monkeypatch)
    res = run_study(GRID, tmp_path, workers=1)
    assert count.calls == ["rpm-300"] and not res.failed


def test_a_study_whose_every_case_failed_raises(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every case failing is not a result a script may take for one: run_study raises
    (after writing the folders) and the command exits 1."""

    def failing(model: Any, out_dir: Any, **kw: Any) -> dict[str, Any]:
        raise RuntimeError("boom")

    monkeypatch.setattr(executors, "run_job", failing)
    with pytest.raises(StudyFailedError, match="every case failed") as info:
        run_study(GRID, tmp_path / "api", workers=1)
    (res,) = info.value.results
    assert [c.how for c in res.cases] == ["error", "error"]
    assert [r["status"] for r in _csv(tmp_path / "api")] == ["ERROR"] * 4
    cli = CliRunner().invoke(
        app, ["study", "rpm", "--short", "--workers", "1", "--out", str(tmp_path / "cli")]
    )
    assert cli.exit_code == 1, cli.output
    assert "every case failed" in " ".join(cli.output.split())


#: A script that runs a study in a pool of two processes, with or without the guard of the
#: main module (the pool's spawned workers import the script).
SCRIPT = """\
from bhadyn.studies import Study, run_study

GRID = Study(name="grid", set={set!r}, axes=(("operation.rpm", (100, 300)),))
{body}
"""


@pytest.mark.parametrize("guarded", [False, True], ids=["unguarded", "guarded"])
def test_a_script_without_the_main_guard_fails_loudly(tmp_path: Path, guarded: bool) -> None:
    """Without ``if __name__ == "__main__":`` every worker of the pool runs the study again
    on import, and the pool breaks: the script must fail (not exit 0 with every case
    broken), saying what to do; with the guard it runs."""
    import subprocess

    call = 'res = run_study(GRID, "study", workers=2)\nassert not res.failed, res.failed\n'
    body = 'if __name__ == "__main__":\n' + "".join(f"    {line}\n" for line in call.splitlines())
    script = tmp_path / "script.py"
    script.write_text(SCRIPT.format(set=TINY, body=body if guarded else call))
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=300,
    )
    if guarded:
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert len(list((tmp_path / "study" / "cases").glob(f"*/{CASE_FILE}"))) == 2
    else:
        assert proc.returncode != 0
        assert "StudyFailedError" in proc.stderr and "process pool broke" in proc.stderr
        assert 'if __name__ == "__main__":' in proc.stderr


def test_scheduler_without_dask_says_how_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(StudyError, match=r"pip install 'bhadyn\[distributed\]'"):
        run_study(GRID, tmp_path, scheduler="tcp://127.0.0.1:1")


def test_unreachable_scheduler_fails_before_touching_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("dask.distributed")
    monkeypatch.setattr(executors, "DASK_CONNECT_TIMEOUT", 1)
    with pytest.raises(StudyError, match="cannot reach the Dask scheduler"):
        run_study(GRID, tmp_path / "never", scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "never").exists()


# ----- the position study and the CLI ----------------------------------------------------


def test_position_reference_rows_pair_by_position() -> None:
    rows = [
        {"s_m": 1.0, "x_range_mm": 0.7, "y_range_mm": 0.2, "state": "circular arc swing"},
        {"s_m": 0.05, "x_range_mm": 0.1, "y_range_mm": 0.1, "state": "irregular"},
    ]
    ref = {r["s_m"]: r for r in position_reference_rows(rows)}
    # docs/model.md, reference studies table, by hand.
    assert {s: (r["x_ref_mm"], r["y_ref_mm"], r["state_ref"]) for s, r in ref.items()} == {
        1.0: (0.70, 0.20, "circular arc swing"),
        0.3: (0.49, 0.17, "circular arc swing"),
        0.1: (0.35, 0.14, '"8" shape swing'),
        0.05: (0.13, 0.10, "dot-like circular motion"),
    }
    assert ref[0.05]["state"] == "irregular" and ref[0.3]["x_mm"] is None


def test_cli_positions_short_form(tmp_path: Path) -> None:
    out = tmp_path / "pos"
    result = CliRunner().invoke(
        app, ["study", "positions", "--short", "--workers", "1", "--quiet", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert "reference" in result.output and '"8" shape swing' in result.output
    md = (out / "positions_vs_reference.md").read_text()
    assert "| 0.05 |" in md and "Energies 2020" in md
    rows = _csv(out)
    assert [float(r["s_m"]) for r in rows] == [0.05, 0.1, 0.3, 1.0]
    assert all(math.isfinite(float(r["x_range_mm"])) for r in rows)
    model = load_model(out / "cases" / "base" / "model.toml")
    assert model.numerics.elements == SHORT_OVERRIDES["numerics.elements"]
    for name in ("positions_trajectories.png", "positions_ranges.png"):
        assert (out / name).is_file()


def test_cli_study_file_json_and_errors(tmp_path: Path) -> None:
    sets = "\n".join(
        f'"{k}" = {json.dumps(v)}' for k, v in TINY.items() if k != "numerics.measuring_positions"
    )
    path = tmp_path / "mine.toml"
    path.write_text(
        f'[study]\nname = "mine"\n[study.set]\n{sets}\n"numerics.measuring_positions" = [1.0]\n'
        '[study.axes]\n"operation.wob" = ["0 N", "0.46 N"]\n'
    )
    out = tmp_path / "out"
    runner = CliRunner()
    result = runner.invoke(app, ["study", str(path), "--workers", "1", "--json", "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    (st,) = data["studies"]
    assert [c["id"] for c in st["cases"]] == ["wob-0_N", "wob-0.46_N"]
    assert [r["operation.wob"] for r in st["rows"]] == [0.0, 0.46]  # resolved to SI
    assert (out / "mine_ranges.png").is_file()

    bad = runner.invoke(
        app, ["study", str(path), "--set", "wellbore.friction=-1", "--out", str(out)]
    )
    assert bad.exit_code == 2 and "wellbore.friction" in bad.output
    missing = runner.invoke(app, ["study", str(tmp_path / "none.toml")])
    assert missing.exit_code == 2 and "not found" in missing.output
