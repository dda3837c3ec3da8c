"""bhadyn calibrate: targets, fit specifications, recovery of a known parameter, resume."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from bhadyn import load_model, simulate
from bhadyn.analysis import summarize
from bhadyn.analysis.metrics import trajectory_metrics
from bhadyn.model import raw_model
from bhadyn.studies import CalibrationError, calibrate, load_target, parse_fit

#: A coarse, short rig with one bow over the bit span: runs in about a second.
FAST = {
    "numerics.elements": 20,
    "numerics.measuring_positions": [0.1, 0.3],
    "solver.revolutions": 3,
    "window.transient_revolutions": 1,
    "operation.ramp_time": 0.2,
    "solver.dt": 0.002,
    "solver.output_interval": 0.004,
    "bows.0.shape": "half_sine",
    "bows.0.end": 0.5,
}


def _target_file(tmp_path, amplitude: float):
    """A position table computed by the model itself at a known bow amplitude."""
    model = load_model("lab-rig", {**FAST, "bows.0.amplitude": amplitude})
    summary = summarize(simulate(model))
    lines = ['[target]\nname = "synthetic"\nbase = "lab-rig"\n']
    for p in summary["positions"]:
        lines.append(
            f"[[target.rows]]\nposition = {p['s_m']}\nx_range_mm = {p['x_range_mm']}\n"
            f"y_range_mm = {p['y_range_mm']}\n"
        )
    path = tmp_path / "synthetic.toml"
    path.write_text("\n".join(lines))
    return path


def test_parse_fit_reads_units_through_the_model():
    base = raw_model("lab-rig")
    fit = parse_fit("bows.0.amplitude=0:1.5 mm", {**base, "bows": [{"shape": "half_sine"}]})
    assert (fit.low, fit.high) == (0.0, pytest.approx(1.5e-3))
    assert parse_fit("damping.alpha=0.1:2", base).high == pytest.approx(2.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("damping.alpha", "PATH=LO:HI"),
        ("damping.alpha=2:1", "upper bound"),
        ("boundary.top=0:1", "not a valid model"),
    ],
)
def test_parse_fit_rejects_bad_specifications(text, message):
    with pytest.raises(CalibrationError, match=message):
        parse_fit(text, raw_model("lab-rig"))


def test_builtin_targets_hold_the_published_tables():
    model = load_target("li2020-model")
    rig = load_target("li2020-rig")
    by_s = {r.position: (r.x_range_mm, r.y_range_mm) for r in model.rows}
    assert by_s[1.0] == (0.70, 0.20) and by_s[0.05] == (0.13, 0.10)
    assert {r.position: r.x_range_mm for r in rig.rows}[1.0] == 1.29
    assert [r.state for r in model.rows][2] == '"8" shape swing'


def test_target_csv_and_errors(tmp_path):
    path = tmp_path / "t.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["position", "x_range_mm", "y_range_mm", "operation.rpm", "window"])
        w.writerow([1.0, 0.7, 0.2, 300, "whole_run"])
    tgt = load_target(path)
    assert tgt.rows[0].set == {"operation.rpm": 300} and tgt.rows[0].window == "whole_run"
    bad = tmp_path / "bad.toml"
    bad.write_text("[target]\n[[target.rows]]\nposition = 1.0\nx_range_mm = -1\ny_range_mm = 1\n")
    with pytest.raises(CalibrationError, match="x_range_mm"):
        load_target(bad)
    bad.write_text("[target]\n[[target.rows]]\nposition = 1.0\nx_range_mm = 1\n")
    with pytest.raises(CalibrationError, match="missing y_range_mm"):
        load_target(bad)
    with pytest.raises(CalibrationError, match="built-in target"):
        load_target(tmp_path / "nothing.toml")


def test_calibration_recovers_a_known_bow_and_resumes(tmp_path):
    true_amplitude = 4e-4
    target = _target_file(tmp_path, true_amplitude)
    out = tmp_path / "cal"
    kw = dict(
        model="lab-rig",
        overrides={**FAST, "bows.0.amplitude": 2.5e-4},
        workers=1,
        figure=True,
        max_iterations=8,
    )
    res = calibrate(target, ["bows.0.amplitude=0:1 mm"], out, **kw)
    fitted = res.values["bows.0.amplitude"]
    assert fitted == pytest.approx(true_amplitude, rel=0.05)
    assert res.mean_abs_relative_error["steady"] < 0.03
    assert res.std_errors["bows.0.amplitude"] >= 0
    for name in ("model.toml", "residuals.csv", "calibration.json", "calibration.png"):
        assert (out / name).is_file(), name
    back = load_model(out / "model.toml")
    assert back.bows[0].amplitude == pytest.approx(fitted)
    info = json.loads((out / "calibration.json").read_text())
    assert info["parameters"][0]["path"] == "bows.0.amplitude"
    with (out / "residuals.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {"x_steady_mm", "x_whole_run_mm", "x_error_steady"} <= set(rows[0])
    # the same call again finds every case in the cache: nothing runs
    again = calibrate(target, ["bows.0.amplitude=0:1 mm"], out, **kw)
    assert again.evaluations == 0
    assert again.values["bows.0.amplitude"] == pytest.approx(fitted)


def test_multi_start_scan_seeds_the_fit_from_its_best_point(tmp_path):
    target = _target_file(tmp_path, 4e-4)
    res = calibrate(
        target,
        ["bows.0.amplitude=0:1 mm"],
        tmp_path / "cal",
        model="lab-rig",
        overrides={**FAST, "bows.0.amplitude": 0.0},
        workers=1,
        figure=False,
        max_iterations=4,
        starts=3,
    )
    assert len(res.scan) == 4  # the start value and three Latin-hypercube points
    best = min(res.scan, key=lambda r: r["cost"])
    # the fit ends no worse than the best start point
    assert res.mean_abs_relative_error["steady"] <= best["mean_abs_relative_error"] + 1e-9
    assert res.values["bows.0.amplitude"] == pytest.approx(4e-4, rel=0.05)
    with pytest.raises(CalibrationError, match="loss"):
        calibrate(
            target,
            ["bows.0.amplitude=0:1 mm"],
            tmp_path / "c2",
            model="lab-rig",
            overrides=FAST,
            loss="cubic",
        )


def test_cli_calibrate_bad_input_exits_2(tmp_path):
    from typer.testing import CliRunner

    from bhadyn.cli.app import app

    runner = CliRunner()
    res = runner.invoke(
        app, ["calibrate", "li2020-model", "--fit", "damping.alpha", "--out", str(tmp_path / "c")]
    )
    assert res.exit_code == 2 and "PATH=LO:HI" in res.output
    res = runner.invoke(app, ["calibrate", "no-such-table", "--fit", "damping.alpha=0:1"])
    assert res.exit_code == 2 and "built-in target" in res.output


def test_named_states_join_the_residuals(tmp_path):
    from bhadyn.studies.calibration_cases import residuals

    path = tmp_path / "t.toml"
    path.write_text(
        '[target]\nname = "states"\n'
        '[[target.rows]]\nposition = 0.1\nx_range_mm = 0.35\ny_range_mm = 0.14\n'
        'state = \'"8" shape swing\'\n'
        "[[target.rows]]\nposition = 1.0\nx_range_mm = 0.70\ny_range_mm = 0.20\n"
    )
    tgt = load_target(path)
    c, w = 1.5e-3, 2 * np.pi * 100 / 60
    t = np.arange(0.0, 6.0, 1e-3)

    def measures(y2: float) -> dict:
        # a back-and-forth x off the wall, with (y2 > 0) or without a twice-a-turn y: an 8 or
        # a thin line that never crosses itself
        x = 0.1 * c + 0.35e-3 / 2 * np.sin(w * t)
        y = -0.5 * c + 0.03e-3 * np.sin(w * t) + y2 * np.sin(2 * w * t)
        m = trajectory_metrics(t, x, y, clearance=c, rpm=100.0).to_dict()
        return {**m, "x_range_mm": 0.35 * 1.1, "y_range_mm": 0.14}

    line, eight = measures(0.0), measures(0.05e-3)
    arc = {**line, "x_range_mm": 0.70, "y_range_mm": 0.20 * 0.9}

    def summary(block):
        return {
            "status": "SUCCESS",
            "positions": [{"s_m": 0.1, **block, "measures": block}, {"s_m": 1.0, **arc}],
        }

    # ranges alone: X +10 % and Y 0 in the first row, X 0 and Y -10 % in the second
    plain = residuals([summary(line), summary(line)], tgt)
    assert plain == pytest.approx([0.1, 0.0, 0.0, -0.1])
    # with the states: one more residual, for the row that names one (the second names none)
    missed = residuals([summary(line), summary(line)], tgt, state_weight=2.0)
    assert missed == pytest.approx([0.1, 0.0, 0.0, -0.1, 2.0])  # 2 x one unit short
    held = residuals([summary(eight), summary(eight)], tgt, state_weight=2.0)
    assert held == pytest.approx([0.1, 0.0, 0.0, -0.1, 0.0])
    # a margin asks for more than the verdict: the 8 crosses itself 0.9 times a cycle, 0.8
    # units above the 0.5 floor, so a margin of 0.9 misses (the weight times state_miss)
    from bhadyn.analysis.classify import state_miss

    wanted = state_miss(eight, '"8" shape swing', margin=0.9)
    assert wanted >= 0.1 - 1e-9
    assert residuals([summary(eight)] * 2, tgt, 2.0, 0.9)[-1] == pytest.approx(2.0 * wanted)
    # the summary's verdict stands where its measures lost an infinite ratio to JSON (null)
    whirl = {**eight, "forward_backward_ratio": None, "state": '"8" shape swing'}
    assert residuals([summary(whirl)] * 2, tgt, 2.0)[-1] == 0.0
    # a point whose model is invalid: the penalty on every range and, weighted, on the state
    invalid = {"status": "INVALID", "message": "a bow that does not fit"}
    bad = residuals([invalid, invalid], tgt, state_weight=2.0)
    assert bad == pytest.approx([10.0, 10.0, 10.0, 10.0, 20.0])
    # a state name the classifier does not know is refused when the target is read
    path.write_text(
        '[target]\nname = "bad"\n[[target.rows]]\nposition = 0.1\nx_range_mm = 0.35\n'
        'y_range_mm = 0.14\nstate = "figure eight"\n'
    )
    with pytest.raises(CalibrationError, match="state = 'figure eight'; allowed"):
        load_target(path)
    with pytest.raises(CalibrationError, match="state weight"):
        calibrate(tgt, ["bows.0.amplitude=0:1 mm"], tmp_path / "c", state_weight=-1.0)
    with pytest.raises(CalibrationError, match="state margin"):
        calibrate(tgt, ["bows.0.amplitude=0:1 mm"], tmp_path / "c", state_margin=2.0)
    from typer.testing import CliRunner

    from bhadyn.cli.app import app

    runner = CliRunner()
    for flag, value in (("--state-weight", "-1"), ("--state-margin", "1.5")):
        res = runner.invoke(
            app, ["calibrate", "li2020-model", "--fit", "damping.alpha=0:1", flag, value]
        )
        assert res.exit_code == 2 and flag in res.output, res.output
