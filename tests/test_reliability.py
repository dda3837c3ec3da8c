"""No traceback and no silently accepted nonsense: every class of bad input to the command line
exits 2 with one message naming the thing (field, file, option), the value and what is
allowed; a failed computation exits 1; and the output files are compact and safe.

The classes follow the reliability issue: model files, output and figure paths, classify's
inputs, non-finite options, the Dask address, contradicting options, runs too short to measure,
absurd geometry, rich markup; then the cross-field checks of the model and of a run.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import bhadyn
from bhadyn.analysis import summarize
from bhadyn.cli.app import app
from bhadyn.io import (
    FolderBusyError,
    ResultFileError,
    atomic_path,
    folder_lock,
    load_result,
    result_problem,
    save_result,
    stored_nodes,
)
from bhadyn.model import ModelError, build_mesh, load_model
from bhadyn.studies import run_job

#: A tiny, quick run: 12 elements, 300 r/min, a steady window of 2 revolutions after 0.3 s.
TINY = [
    "numerics.elements=12",
    "operation.rpm=300",
    "operation.ramp_time=0.1",
    "window.transient_revolutions=1",
    "solver.dt=0.004",
    "solver.output_interval=0.004",
]
TINY_SETS = [a for s in TINY for a in ("--set", s)]


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


def one_line(text: str) -> str:
    return " ".join(text.split())


def refused(runner: CliRunner, args: list[str], *fragments: str, code: int = 2) -> str:
    """Run ``bhadyn ARGS``: it must exit ``code`` without a traceback, with every fragment in
    its one message on stderr; returns that message."""
    res = runner.invoke(app, args)
    err = one_line(res.stderr)
    assert res.exit_code == code, (res.exit_code, res.output, res.exception)
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    assert "Traceback" not in res.output
    assert err.startswith("error:"), err
    for frag in fragments:
        assert frag in err, f"{frag!r} not in {err!r}"
    return err


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of a tiny run (result.nc of the default output: the measuring positions)."""
    out = tmp_path_factory.mktemp("tiny")
    res = CliRunner().invoke(
        app, ["run", *TINY_SETS, "--duration", "0.8", "--out", str(out), "--quiet"]
    )
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory: pytest.TempPathFactory, tiny_run: Path) -> dict[str, Path]:
    """Files a user may pass by mistake: binary, a folder, text, TOML, a truncated and a
    corrupted result."""
    d = tmp_path_factory.mktemp("bad")
    files = {
        "binary": d / "binary.toml",
        "folder": d / "folder.toml",
        "text": d / "notes.toml",
        "toml": d / "model.toml",
        "truncated": d / "truncated.nc",
        "corrupted": d / "corrupted.nc",
    }
    files["binary"].write_bytes(b"\x00\x01\x02\xff\xfe\x89HDF")
    files["folder"].mkdir()
    files["text"].write_text("this is = not = TOML\n")
    files["toml"].write_text((tiny_run / "model.toml").read_text())
    data = (tiny_run / "result.nc").read_bytes()
    files["truncated"].write_bytes(data[: len(data) // 3])
    rng = np.random.default_rng(0)
    damaged = bytearray(data)
    for i in rng.integers(len(data) // 4, len(data), 400):
        damaged[i] ^= 0xFF
    files["corrupted"].write_bytes(bytes(damaged))
    return files


# ----- 1. never a traceback from a user mistake ---------------------------------------------


@pytest.mark.parametrize("command", ["check", "static", "modes", "run"])
@pytest.mark.parametrize(
    ("kind", "words"),
    [("binary", "not a text file"), ("folder", "a folder"), ("text", "not valid TOML")],
)
def test_model_file_binary_folder_or_not_toml(runner, bad_files, command, kind, words):
    refused(runner, [command, str(bad_files[kind])], "model", bad_files[kind].name, words)


@pytest.mark.parametrize(
    ("kind", "words"),
    [("binary", "not a text file"), ("folder", "a folder"), ("text", "not valid TOML")],
)
def test_study_file_binary_folder_or_not_toml(runner, bad_files, kind, words):
    refused(runner, ["study", str(bad_files[kind])], bad_files[kind].name, words)
    refused(runner, ["study", "rpm", "--model", str(bad_files[kind])], "model", words)


@pytest.mark.parametrize("option", ["--lab", "--field"])
def test_scale_model_files(runner, bad_files, option):
    refused(runner, ["scale", option, str(bad_files["binary"])], "not a text file")


def test_out_paths_that_are_files_or_under_a_file(runner, tmp_path):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    for command in (["run", *TINY_SETS, "--duration", "0.8"], ["study", "rpm", "--short"]):
        refused(runner, [*command, "--out", str(a_file)], "--out", "a file, not a folder")
        refused(runner, [*command, "--out", str(a_file / "sub")], "--out", "is a file")
        refused(runner, [*command, "--out", str(tmp_path / "r.nc")], "--out", "a file name")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_out_path_without_permission(runner, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        refused(runner, ["run", "--out", str(locked / "x")], "--out", "no permission")
    finally:
        locked.chmod(0o700)


@pytest.mark.parametrize("command", ["static", "modes"])
def test_plot_paths(runner, tmp_path, command):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    refused(runner, [command, "--plot", str(tmp_path / "fig.xyz")], "--plot", "'.xyz'", "png")
    refused(runner, [command, "--plot", str(tmp_path / "fig")], "--plot", "no suffix")
    refused(runner, [command, "--plot", str(tmp_path)], "--plot", "a folder")
    refused(runner, [command, "--plot", str(a_file / "fig.png")], "--plot", "cannot be written")


@pytest.mark.parametrize(
    ("kind", "words"),
    [
        ("truncated", "truncated"),
        ("corrupted", "not a readable bhadyn result"),
        ("toml", "not a readable bhadyn result"),
        ("binary", "not a readable bhadyn result"),
        ("folder", "a folder"),
    ],
)
def test_classify_on_a_file_that_is_not_a_result(runner, bad_files, kind, words):
    refused(runner, ["classify", str(bad_files[kind])], bad_files[kind].name, words)


def test_load_result_names_the_damage(bad_files, tiny_run):
    for kind in ("truncated", "corrupted", "toml", "folder"):
        with pytest.raises(ResultFileError, match=bad_files[kind].name):
            load_result(bad_files[kind])
        assert result_problem(bad_files[kind]) is not None
    assert result_problem(tiny_run / "result.nc") is None


@pytest.mark.parametrize("value", ["nan", "inf", "-100", "-1e-9"])
def test_non_finite_or_negative_rpm(runner, value):
    refused(runner, ["modes", "--rpm", value, "--count", "2"], "--rpm", "allowed")


def test_classify_rpm_clearance_and_transient_must_be_finite(runner, tmp_path):
    csv = _orbit_csv(tmp_path)
    base = ["classify", str(csv)]
    refused(runner, [*base, "--clearance", "0.0015", "--rpm", "nan"], "--rpm nan", "finite")
    refused(runner, [*base, "--clearance", "inf", "--rpm", "100"], "--clearance inf", "finite")
    refused(runner, [*base, "--clearance", "0.0015", "--rpm", "100", "--transient", "nan"])


def test_bad_scheduler_address(runner, tmp_path):
    pytest.importorskip("dask.distributed")
    refused(
        runner,
        ["study", "rpm", "--short", "--scheduler", "foo", "--out", str(tmp_path / "s")],
        "--scheduler 'foo'",
        "tcp://HOST:PORT",
    )
    assert not (tmp_path / "s" / "cases").exists()


def test_duration_together_with_revolutions(runner, tmp_path):
    refused(
        runner,
        ["run", "--duration", "5", "--revolutions", "3", "--out", str(tmp_path)],
        "--duration 5",
        "--revolutions 3",
        "not both",
    )


def test_a_study_too_short_for_its_analysis_window(runner, tmp_path):
    refused(
        runner,
        ["study", "rpm", "--short", "--set", "window.transient_revolutions=50", "--out",
         str(tmp_path)],
        "rpm/rpm-100",
        "window",
        "steady window",
    )
    assert not (tmp_path / "cases").exists()


@pytest.mark.parametrize(
    ("setting", "fragments"),
    [
        ("bha.sections.1.length=1e12", ["bha.sections.1.length", "less than or equal"]),
        ("bha.sections.1.length=inf", ["bha.sections.1.length", "finite"]),
        ("wellbore.diameter=1e10", ["wellbore.diameter", "less than or equal"]),
        ("numerics.element_length=1e-9", ["numerics.element_length", "at most 20000"]),
        ("operation.wob=1e300", ["operation.wob", "less than or equal"]),
        ("wellbore.contact_stiffness=1e300", ["wellbore.contact_stiffness"]),
        ("operation.wob=1e400", ["operation.wob", "finite"]),
    ],
)
@pytest.mark.parametrize("command", ["static", "run"])
def test_huge_or_infinite_input_never_reaches_the_solver(
    runner, tmp_path, command, setting, fragments
):
    out = ["--out", str(tmp_path / "never")] if command == "run" else []
    refused(runner, [command, "--set", setting, *out], *fragments)
    assert not (tmp_path / "never").exists()


def test_markup_in_messages_is_printed_as_written(runner, monkeypatch, tmp_path):
    refused(runner, ["check", "--set", "wellbore.diameter=3 s"], "[time]", "[length]")
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    refused(
        runner,
        ["study", "rpm", "--short", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)],
        "pip install 'bhadyn[distributed]'",
    )


# ----- 2. no silent nonsense -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("setting", "fragments"),
    [
        ("bha.sections.1.length=nan", ["bha.sections.1.length", "finite"]),
        ("bha.sections.1.outer_diameter=0.008", ["bha.sections.1", "no clearance", "0.008"]),
        ("bha.sections.-1.length=1", ["bha.sections.-1", "list index", "allowed 0 to 1"]),
        ("numerics.measuring_positions=[2.5]", ["numerics.measuring_positions.0", "outside"]),
        ("solver.dt_min=0.01", ["solver.dt_min", "0.01", "at most solver.dt"]),
        ("solver.duration=0", ["solver.duration", "greater than 0"]),
        ("solver.duration=inf", ["solver.duration", "finite"]),
        ("eccentricity.magnitude=3 mm", ["eccentricity.magnitude", "outside the section"]),
        ("operation.rpm=1 m", ["operation.rpm", "[length]", "1 / [time]"]),
    ],
)
def test_model_cross_field_checks(runner, setting, fragments):
    refused(runner, ["check", "--set", setting, "--json"], *fragments)


def test_rotary_speed_in_hertz_is_revolutions_per_second(runner):
    res = runner.invoke(app, ["check", "--set", "operation.rpm=2 Hz", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["model"]["operation"]["rpm"] == pytest.approx(120.0)


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (
            ["--set", "numerics.measuring_positions=[]"],
            ["numerics.measuring_positions", "at least one"],
        ),
        (
            ["--set", "solver.output_interval=100"],
            ["solver.output_interval", "longer than the run"],
        ),
        (["--duration", "0"], ["--duration", "> 0 s"]),
        (["--duration", "inf"], ["--duration", "finite"]),
        (["--set", "window.transient_revolutions=100"], ["too short", "--duration ≥"]),
    ],
)
def test_runs_that_could_not_be_measured_are_refused(runner, tmp_path, args, fragments):
    refused(runner, ["run", *args, "--out", str(tmp_path / "r")], *fragments)
    assert not (tmp_path / "r" / "result.nc").exists()


def test_a_study_without_measuring_positions(runner, tmp_path):
    refused(
        runner,
        ["study", "rpm", "--short", "--set", "numerics.measuring_positions=[]", "--out",
         str(tmp_path)],
        "numerics.measuring_positions",
    )


def test_a_buckled_string_resting_nowhere_is_not_an_equilibrium(runner):
    err = refused(
        runner,
        ["static", "--set", "wellbore.inclination=0", "--set", "operation.wob=1000", "--json"],
        "unstable",
        "buckling load",
        code=1,
    )
    assert "WOB 1000 N" in err
    # Below the buckling load the vertical string stands: a result, exit 0.
    ok = runner.invoke(
        app, ["static", "--set", "wellbore.inclination=0", "--set", "operation.wob=0.1"]
    )
    assert ok.exit_code == 0 and "no wall contact" in ok.stdout


def _orbit_csv(tmp_path: Path, radius_mm: float = 1.5) -> Path:
    c, rpm = radius_mm * 1e-3, 100.0
    t = np.arange(0.0, 6.0, 1e-3)
    w = 2 * np.pi * rpm / 60
    path = tmp_path / f"orbit-{radius_mm:g}.csv"
    rows = np.column_stack([t, 1e3 * c * np.cos(w * t), -1e3 * c * np.sin(w * t)])
    np.savetxt(path, rows, delimiter=",", header="t_s,x_mm,y_mm", comments="")
    return path


def test_classify_csv_far_outside_its_clearance(runner, tmp_path):
    csv = _orbit_csv(tmp_path, radius_mm=1500.0)  # metres written as mm, say
    refused(
        runner,
        ["classify", str(csv), "--clearance", "0.0015", "--rpm", "100"],
        "far outside the hole",
        "--clearance 0.0015",
    )
    near = runner.invoke(
        app, ["classify", str(_orbit_csv(tmp_path)), "--clearance", "0.0015", "--rpm", "100"]
    )
    assert near.exit_code == 0, near.output


def test_classify_refuses_options_it_would_ignore(runner, tmp_path, tiny_run):
    csv = _orbit_csv(tmp_path)
    refused(
        runner,
        ["classify", str(csv), "--clearance", "0.0015", "--rpm", "100", "--position", "0.3"],
        "--position 0.3",
        "result.nc only",
    )
    result = str(tiny_run / "result.nc")
    refused(runner, ["classify", result, "--clearance", "0.001"], "--clearance 0.001", "CSV only")
    refused(runner, ["classify", result, "--rpm", "100"], "--rpm 100", "CSV only")


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["study", "rpm", "--short", "--shared-dir"], ["--shared-dir", "--scheduler"]),
        (
            ["study", "rpm", "--short", "--workers", "2", "--scheduler", "tcp://h:1"],
            ["--workers 2", "--scheduler tcp://h:1", "not both"],
        ),
        (
            ["calibrate", "li2020-model", "--fit", "wellbore.friction=0:1", "--workers", "2",
             "--scheduler", "tcp://h:1"],
            ["not both"],
        ),
        (
            ["run", "--revolutions", "3", "--set", "operation.rpm=0"],
            ["--revolutions 3", "does not turn", "--duration"],
        ),
    ],
)
def test_options_a_command_would_ignore_are_refused(runner, tmp_path, args, fragments):
    refused(runner, [*args, "--out", str(tmp_path / "o")], *fragments)
    assert not (tmp_path / "o").exists()


def test_classify_a_position_the_result_does_not_store(runner, tiny_run):
    refused(
        runner,
        ["classify", str(tiny_run / "result.nc"), "--position", "0.5"],
        "--position 0.5",
        "output.nodes",
        "0.05, 0.1, 0.3, 1",
    )
    ok = runner.invoke(app, ["classify", str(tiny_run / "result.nc"), "--position", "0.3"])
    assert ok.exit_code == 0, ok.output


def test_a_full_gauge_stabiliser_position_says_why_it_is_empty(tmp_path):
    model = load_model(
        None,
        [
            *TINY,
            "bha.sections.2.kind=stabiliser",
            "bha.sections.2.length=0.1",
            "bha.sections.2.outer_diameter=0.005",
            "bha.sections.2.contact_diameter=0.008",
            "numerics.measuring_positions=[0.3, 2.05]",
        ],
    )
    summary = run_job(model, tmp_path, duration=0.8, figures=False)
    top = summary["positions"][1]
    assert top["x_range_mm"] is None and "no clearance" in top["note"]
    assert summary["positions"][0]["x_range_mm"] is not None


# ----- output size and format ----------------------------------------------------------------


def test_default_output_is_compact_and_loads_back_exactly(tiny_run):
    """The default result.nc stores the measuring positions' nodes, compressed; the summary
    of the loaded result equals the run's."""
    model = load_model(tiny_run / "model.toml")
    sol = load_result(tiny_run / "result.nc")
    mesh = build_mesh(model)
    assert sol.s.size == stored_nodes(model, mesh.s).size < mesh.n_node
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summarize(sol)["positions"] == summary["positions"]


@pytest.mark.parametrize("nodes", ["all", 3])
def test_full_field_output_on_request(tmp_path, nodes):
    model = load_model(None, [*TINY, f"output.nodes={json.dumps(nodes)}"])
    sol = bhadyn.simulate(model, duration=0.5)
    save_result(sol, tmp_path / "r.nc")
    back = load_result(tmp_path / "r.nc")
    n = build_mesh(model).n_node
    assert back.s.size == (n if nodes == "all" else stored_nodes(model, sol.s).size)
    if nodes == "all":
        np.testing.assert_array_equal(back.u, sol.u)
        np.testing.assert_allclose(back.v, sol.v, rtol=1e-6, atol=1e-9)


def test_older_result_files_still_load():
    """A result.nc of an earlier version (every node, uncompressed float64), as kept in
    docs/studies."""
    old = Path(__file__).resolve().parents[1] / "docs/studies/li2020-model/rpm/cases/rpm-700"
    if not (old / "result.nc").is_file():
        pytest.skip("no older result file in docs/studies")
    sol = load_result(old / "result.nc")
    assert sol.u.ndim == 3 and sol.u.shape[1] == sol.s.size and sol.t.size > 100


def test_the_default_run_writes_less_than_10_mb(tmp_path):
    """`bhadyn run` as it comes: all its files together under 10 MB, and the result at most
    a third of that per 10 s simulated, so that a 30 s run stays under 10 MB too."""
    summary = run_job(bhadyn.default_model(), tmp_path)
    assert summary["status"] == "SUCCESS"
    total = sum(p.stat().st_size for p in tmp_path.iterdir())
    assert total < 10e6
    per_second = (tmp_path / "result.nc").stat().st_size / summary["time_reached_s"]
    assert per_second * 30 + total - (tmp_path / "result.nc").stat().st_size < 10e6


@pytest.mark.slow
def test_a_30_s_default_run_writes_less_than_10_mb(runner, tmp_path):
    res = runner.invoke(app, ["run", "--duration", "30", "--out", str(tmp_path), "--quiet"])
    assert res.exit_code == 0, res.output
    assert sum(p.stat().st_size for p in tmp_path.iterdir()) < 10e6


# ----- safe files ------------------------------------------------------------------------------


def test_atomic_write_leaves_the_old_file_or_the_new_one(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed while writing")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


def test_a_second_job_into_a_held_folder_refuses(runner, tmp_path):
    with folder_lock(tmp_path):
        with pytest.raises(FolderBusyError, match="another bhadyn job"):
            run_job(load_model(None, TINY), tmp_path, duration=0.8)
        refused(
            runner,
            ["run", *TINY_SETS, "--duration", "0.8", "--out", str(tmp_path), "--quiet"],
            "another bhadyn job is writing into this folder",
        )
    assert not (tmp_path / "result.nc").exists()
    res = runner.invoke(
        app, ["run", *TINY_SETS, "--duration", "0.8", "--out", str(tmp_path), "--quiet"]
    )
    assert res.exit_code == 0, res.output


def test_a_run_replaces_an_earlier_runs_files(tmp_path):
    """A second run into a folder never leaves the first one's files beside its own."""
    first = load_model(None, [*TINY, "wellbore.friction=0.1"])
    run_job(first, tmp_path, duration=0.8)
    failing = load_model(None, [*TINY, "numerics.static_max_iterations=1"])
    summary = run_job(failing, tmp_path, duration=0.8)
    assert summary["status"] == "FAILED"
    assert load_model(tmp_path / "model.toml") == failing
    assert not (tmp_path / "trajectories.png").exists()
    assert load_result(tmp_path / "result.nc").t.size == 0


def test_model_error_problems_always_name_a_field():
    with pytest.raises(ModelError) as info:
        load_model(None, {"bha.sections.1.outer_diameter": 0.008, "solver.dt_min": 1.0})
    assert [path for path, _, _ in info.value.problems] == ["solver.dt_min"]
    with pytest.raises(ModelError) as info:
        load_model(None, {"bha.sections.1.outer_diameter": 0.008, "bows.0.end": 5})
    paths = [path for path, _, _ in info.value.problems]
    assert {"bha.sections.1", "bows.0.end"} <= set(paths) and all(paths)
