"""Command line (bhadyn.cli.app): check, static, modes, classify and scale; JSON keys, figures,
exit codes."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

from bhadyn.cli.app import app
from conftest import LAB_EI, LAB_LENGTH, LAB_MASS_PER_LENGTH

STATIC_KEYS = {
    "s_m",
    "x_m",
    "y_m",
    "contact_intervals_m",
    "touchdown_from_bit_m",
    "touchdown_from_top_m",
    "side_force_N",
    "reactions",
}


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


def run_json(runner: CliRunner, *args: str) -> dict:
    res = runner.invoke(app, list(args))
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_static_json(runner):
    out = run_json(runner, "static", "lab-rig", "--json")  # the straight rig as published
    assert STATIC_KEYS <= set(out)
    n = len(out["s_m"])
    assert n > 10
    for key in ("x_m", "y_m", "side_force_N"):
        assert len(out[key]) == n
    assert out["s_m"][0] == 0.0 and out["s_m"][-1] == pytest.approx(LAB_LENGTH, rel=1e-12)
    # docs/model.md, conventions: the rig sags onto the low side, −y; x stays 0 without friction.
    assert min(out["y_m"]) < -1e-3 and max(out["y_m"]) <= 1e-15
    assert all(x == 0.0 for x in out["x_m"])
    assert all(len(iv) == 2 for iv in out["contact_intervals_m"])
    assert 0.2 < out["touchdown_from_bit_m"] < 0.5
    assert set(out["reactions"]) == {"bit", "top"}
    for r in out["reactions"].values():
        assert set(r) == {"force_N", "moment_Nm"} and len(r["force_N"]) == 3
        assert r["force_N"][1] > 0  # the supports push up


def test_static_table_and_plot(runner, tmp_path):
    fig = tmp_path / "figs" / "static.png"
    res = runner.invoke(app, ["static", "--plot", str(fig)])
    assert res.exit_code == 0, res.output
    assert "support reactions" in res.stdout
    assert fig.exists() and fig.stat().st_size > 1000


def test_modes_textbook_first_frequency(runner):
    out = run_json(
        runner, "modes", "lab-rig", "--no-wall", "--set", "boundary.top=pinned", "--json"
    )
    # Pinned–pinned rod of docs/model.md, the rig: f1 = π/(2L²) √(EI/m), EI = 0.0920 N·m², m =
    # 0.02356 kg/m,
    # L = 2 m: 0.776 Hz. 1e-4: spin at the default 100 r/min splits it by 1e-5.
    f1 = math.pi / (2 * LAB_LENGTH**2) * math.sqrt(LAB_EI / LAB_MASS_PER_LENGTH)
    assert_allclose(f1, 0.776, atol=5e-4)
    modes = out["modes"]
    assert modes, out
    for m in modes:
        assert {"rpm", "frequency_hz", "type", "whirl"} <= set(m)
        assert m["type"] in {"lateral", "axial", "torsional"}
        assert m["whirl"] in {"forward", "backward", None}
    assert_allclose(modes[0]["frequency_hz"], f1, rtol=1e-4)
    assert modes[0]["rpm"] == 100.0
    assert "critical_speeds_rpm" in out


def test_modes_rpm_and_count(runner):
    out = run_json(
        runner, "modes", "--no-wall", "--rpm", "0", "--rpm", "200", "--count", "3", "--json"
    )
    assert [m["rpm"] for m in out["modes"]] == [0.0] * 3 + [200.0] * 3
    assert all(m["whirl"] is None for m in out["modes"][:3])
    assert all(m["whirl"] in {"forward", "backward"} for m in out["modes"][3:])


def test_modes_table_and_plot(runner, tmp_path):
    fig = tmp_path / "modes.png"
    res = runner.invoke(
        app, ["modes", "--no-wall", "--rpm", "0", "--rpm", "100", "--plot", str(fig)]
    )
    assert res.exit_code == 0, res.output
    assert "frequency Hz" in res.stdout
    assert fig.exists() and fig.stat().st_size > 1000
    campbell = tmp_path / "modes_campbell.png"
    assert campbell.exists() and campbell.stat().st_size > 1000


def test_modes_with_wall_json(runner):
    out = run_json(runner, "modes", "--json", "--count", "4")
    assert out["wall"] is True and len(out["modes"]) == 4
    assert all(m["stable"] for m in out["modes"])


def test_check_json(runner):
    out = run_json(runner, "check", "--json")
    assert set(out) >= {"model", "derived"}
    assert_allclose(out["derived"]["sections"][1]["EI_Nm2"], LAB_EI, rtol=1e-12)
    assert_allclose(out["derived"]["mass_kg"], LAB_MASS_PER_LENGTH * LAB_LENGTH, rtol=1e-12)
    assert out["model"]["boundary"] == {
        "top": "clamped",
        "bit": "pinned",
        "bit_axial": "free",
        "bit_torsion": "free",
    }


def test_check_text_and_model_file(runner, tmp_path):
    from bhadyn.model import default_model, dump_toml

    path = tmp_path / "rig.toml"
    path.write_text(dump_toml(default_model()))
    res = runner.invoke(app, ["check", str(path), "--set", "operation.rpm=300"])
    assert res.exit_code == 0, res.output
    assert "valid" in res.stdout and "rpm = 300.0" in res.stdout


#: (--set value, fragments the error must contain)
BAD_SETS = [
    ("bha.sections.1.length=-1", ["bha.sections.1.length", "-1", "greater than 0"]),
    ("bha.sections.1.outer_diameter=0", ["bha.sections.1.outer_diameter", "greater than 0"]),
    ("bha.sections.1.inner_diameter=0.006", ["bha.sections.1", "smaller than outer_diameter"]),
    ("bha.sections.1.outer_diameter=0.009", ["bha.sections.1", "at most the hole diameter"]),
    ("numerics.measuring_positions=[3.0]", ["numerics.measuring_positions.0", "0 to 2.0 m"]),
    ("wellbore.colour=red", ["wellbore.colour", "'red'", "unknown key"]),
    ("bha.sections.1.length=abc mm", ["bha.sections.1.length", "'abc mm'", "cannot read"]),
    ("wellbore.friction=-0.1", ["wellbore.friction", "-0.1", "greater than or equal to 0"]),
    ("operation.rpm", ["dotted.path=value"]),
]


@pytest.mark.parametrize("command", ["check", "static", "modes"])
@pytest.mark.parametrize(("setting", "fragments"), BAD_SETS, ids=[s for s, _ in BAD_SETS])
def test_bad_input_exits_2_with_message_on_stderr(runner, command, setting, fragments):
    res = runner.invoke(app, [command, "--set", setting, "--json"])
    assert res.exit_code == 2, res.output
    assert res.stdout == ""  # nothing computed, no JSON
    err = " ".join(res.stderr.split())  # rich wraps long lines
    assert "invalid model" in err or "error" in err
    for frag in fragments:
        assert frag in err, f"{frag!r} not in {err!r}"


def test_missing_model_file_exits_2(runner, tmp_path):
    res = runner.invoke(app, ["static", str(tmp_path / "nope.toml")])
    assert res.exit_code == 2
    assert "file not found" in " ".join(res.stderr.split())


def test_solver_failure_exits_1(runner):
    # A Newton budget of one iteration cannot converge: a solver failure, not an input error.
    res = runner.invoke(app, ["static", "--set", "numerics.static_max_iterations=1"])
    assert res.exit_code == 1
    assert "did not converge" in " ".join(res.stderr.split())


def test_static_at_the_largest_study_wob(runner):
    res = runner.invoke(app, ["static", "--set", "operation.wob=0.69", "--json"])
    assert res.exit_code == 0, res.output


#: A short run (30 elements, 300 r/min, 0.8 s): a steady window of 2 revolutions after 0.4 s.
SHORT_RUN = [
    "numerics.elements=30",
    "operation.rpm=300",
    "operation.ramp_time=0.2",
    "window.transient_revolutions=1",
    "solver.dt=0.002",
    "solver.output_interval=0.004",
]


@pytest.fixture(scope="module")
def short_run(runner, tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("short-run")
    sets = [a for s in SHORT_RUN for a in ("--set", s)]
    summary = run_json(runner, "run", *sets, "--duration", "0.8", "--out", str(out), "--json")
    return out / "result.nc", summary


@pytest.fixture
def orbit_csv(tmp_path) -> Path:
    """A clockwise (forward) orbit on the wall at the rotary frequency, 100 r/min, in mm."""
    c, rpm = 1.5e-3, 100.0
    t = np.arange(0.0, 6.0, 1e-3)
    w = 2 * np.pi * rpm / 60
    path = tmp_path / "orbit.csv"
    rows = np.column_stack([t, 1e3 * c * np.cos(w * t), -1e3 * c * np.sin(w * t)])
    np.savetxt(path, rows, delimiter=",", header="t_s,x_mm,y_mm", comments="")
    return path


def test_classify_csv_json_and_text(runner, orbit_csv):
    args = ["classify", str(orbit_csv), "--clearance", "0.0015", "--rpm", "100"]
    (res,) = run_json(runner, *args, "--json")["results"]
    assert res["s_m"] is None and res["state"] == "forward whirl"
    assert res["reasons"] and all(isinstance(r, str) for r in res["reasons"])
    assert res["measures"]["whirl_direction"] == "forward"
    assert_allclose(res["measures"]["x_range_mm"], 3.0, rtol=1e-3)
    text = runner.invoke(app, args)
    assert text.exit_code == 0, text.output
    assert f"{orbit_csv}: forward whirl" in " ".join(text.stdout.split())


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--clearance", "0.0015"], "a CSV needs --clearance (m) and --rpm (r/min)"),
        (["--clearance", "0.0015", "--rpm", "100", "--transient", "10"], "only 0 samples"),
    ],
)
def test_classify_csv_bad_input_exits_2(runner, orbit_csv, extra, fragment):
    res = runner.invoke(app, ["classify", str(orbit_csv), *extra])
    assert res.exit_code == 2 and res.stdout == ""
    assert fragment in " ".join(res.stderr.split())


def test_classify_missing_file_exits_2(runner, tmp_path):
    res = runner.invoke(app, ["classify", str(tmp_path / "nope.nc")])
    assert res.exit_code == 2
    assert "file not found" in " ".join(res.stderr.split())


def test_classify_result_agrees_with_the_run_summary(runner, short_run):
    result, summary = short_run
    out = run_json(runner, "classify", str(result), "--json")["results"]
    # The same steady window as summary.json: the same positions, states and measures (to
    # the float32 precision result.nc stores them in, docs/outputs.md).
    assert [r["s_m"] for r in out] == [p["s_m"] for p in summary["positions"]]
    for r, p in zip(out, summary["positions"], strict=True):
        assert r["state"] == p["state"]
        assert r["measures"].keys() == p["measures"].keys()
        for key, value in p["measures"].items():
            if isinstance(value, float):
                assert r["measures"][key] == pytest.approx(value, rel=1e-5, abs=1e-9), key
            else:
                assert r["measures"][key] == value, key
    (one,) = run_json(runner, "classify", str(result), "--position", "1.0", "--json")["results"]
    assert one == out[-1]
    text = runner.invoke(app, ["classify", str(result), "--position", "1.0"])
    assert text.exit_code == 0, text.output
    assert f"1 m from the bit: {one['state']}" in text.stdout


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--position", "5"], "--position 5.0 m is outside the string (0 to 2 m)"),
        (["--transient", "0.79"], "the steady window starts at 0.79 s; the run ends at 0.8 s"),
    ],
)
def test_classify_result_bad_input_exits_2(runner, short_run, extra, fragment):
    res = runner.invoke(app, ["classify", str(short_run[0]), *extra, "--json"])
    assert res.exit_code == 2 and res.stdout == ""
    assert fragment in " ".join(res.stderr.split())


def test_scale_defaults_to_the_built_in_field_prototype(runner):
    default = run_json(runner, "scale", "--json")
    assert default == run_json(runner, "scale", "--field", "field-prototype", "--json")
    assert default["lab"]["name"] == "li2020-model"


def test_the_console_script_keeps_the_commands_exit_codes_and_output():
    """``bhadyn`` (``bhadyn.cli:main``) ends the process without the interpreter's teardown;
    the command's exit code and its output on both streams are kept."""
    import subprocess
    import sys

    def console(*args: str) -> subprocess.CompletedProcess[str]:
        code = "from bhadyn.cli import main; main()"
        return subprocess.run(
            [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120
        )

    ok = console("check", "--json")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["model"]["name"] == "li2020-model"
    bad = console("check", "--set", "solver.error_tolerance=2")
    assert bad.returncode == 2
    assert "solver.error_tolerance" in bad.stderr and "between 0 and 1" in " ".join(
        bad.stderr.split()
    )
