"""Built-in models, bow input and its validation, dotted overrides into lists."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from bhadyn import load_model
from bhadyn.cli.app import app
from bhadyn.fe import build_system
from bhadyn.model import (
    BUILTIN_MODELS,
    DEFAULT_MODEL,
    ModelError,
    bow_chord_offset_max,
    default_model,
    eccentricity_profile,
)


@pytest.mark.parametrize("name", sorted(BUILTIN_MODELS))
def test_builtin_models_hold_no_impossible_value(name):
    model = load_model(name)
    L = model.length
    s = np.linspace(0.0, L, 4001)
    edges = np.concatenate([[0.0], np.cumsum([sec.length for sec in model.bha.sections])])
    offset = bow_chord_offset_max(model.bows, s, L)
    e = eccentricity_profile(model.eccentricity, s, L)
    for i, sec in enumerate(model.bha.sections):
        inside = (s >= edges[i]) & (s <= edges[i + 1])
        assert np.all(e[inside] < sec.outer_diameter / 2), (name, i)
        if sec.kind != "bit":
            clearance = (model.wellbore.diameter - sec.wall_contact_diameter) / 2
            assert np.all(offset[inside] <= clearance * (1 + 1e-9)), (name, i)


def test_default_model_is_the_calibrated_rig():
    assert default_model() == load_model(DEFAULT_MODEL) == load_model(None)
    model = default_model()
    assert model.name == "li2020-model"
    assert model.bows and all(b.shape != "none" for b in model.bows)
    assert model.eccentricity.magnitude < model.bha.sections[1].outer_diameter / 2
    assert load_model("lab-rig").bows == ()


def test_builtin_names_work_on_the_command_line():
    runner = CliRunner()
    res = runner.invoke(app, ["check", "li2020-rig", "--json"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["check", "no-such-model"])
    assert res.exit_code == 2
    assert "li2020-model" in res.output  # the message lists the built-in names


def test_overrides_append_bows_to_an_empty_list():
    m = load_model(
        "lab-rig",
        {
            "bows.0.shape": "half_sine",
            "bows.0.amplitude": "0.5 mm",
            "bows.1.shape": "bend",
            "bows.1.position": 1.0,
            "bows.1.angle": "0.1 deg",
        },
    )
    assert [b.shape for b in m.bows] == ["half_sine", "bend"]
    assert m.bows[0].amplitude == pytest.approx(5e-4)
    assert m.bows[1].angle == pytest.approx(math.radians(0.1))
    with pytest.raises(ModelError, match="index out of range"):
        load_model("lab-rig", {"bows.3.shape": "bend"})


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"bows.0.shape": "half_sine", "bows.0.start": 0.5, "bows.0.end": 0.4}, "bow.end"),
        ({"bows.0.shape": "profile", "bows.0.profile": [[0.0, 0.0, 0.0]]}, "two rows"),
        (
            {"bows.0.shape": "profile", "bows.0.profile": [[0.5, 0, 0], [0.4, 0, 0]]},
            "increase",
        ),
        ({"bows.0.shape": "bend", "bows.0.position": 3.0, "bows.0.angle": 1e-3}, "outside"),
        ({"bows.0.shape": "half_sine", "bows.0.amplitude": "2 mm"}, "does not fit"),
        ({"eccentricity.magnitude": "2.5 mm"}, "outer radius"),
    ],
)
def test_bad_imperfections_are_rejected_with_the_field(overrides, message):
    with pytest.raises(ModelError, match=message):
        load_model("lab-rig", overrides)


def test_profile_of_a_sampled_half_sine_bends_like_the_half_sine():
    # An independent route to the same bow: the measured-profile spline through 41 samples of
    # a half-sine over the whole rod against the analytic half-sine (both have zero curvature
    # at the ends, as the natural spline assumes). A free pinned–pinned rod
    # (no wall; the straight rod's sag subtracted, the system being linear) takes its bowed
    # shape, so the two static shapes must agree to the spline's interpolation error.
    from bhadyn.solve import solve_static

    a, s1, s2, phase = 5e-4, 0.0, 2.0, 0.3
    rows = [
        [float(s), a * math.sin(math.pi * (s - s1) / (s2 - s1)), phase]
        for s in np.linspace(s1, s2, 41)
    ]
    common = {"numerics.elements": 100, "boundary.top": "pinned"}
    half_sine = {
        "bows.0.shape": "half_sine",
        "bows.0.amplitude": a,
        "bows.0.start": s1,
        "bows.0.end": s2,
        "bows.0.phase": phase,
    }
    profile = {"bows.0.shape": "profile", "bows.0.profile": rows}

    def bow_shape(overrides):
        straight = solve_static(build_system(load_model("lab-rig", common), wall=False)).q
        bowed = solve_static(
            build_system(load_model("lab-rig", {**common, **overrides}), wall=False)
        ).q
        d = (bowed - straight).reshape(-1, 6)
        return d[:, 0] + 1j * d[:, 1]

    z_exact, z_spline = bow_shape(half_sine), bow_shape(profile)
    s = build_system(load_model("lab-rig", common)).mesh.s
    expected = a * np.sin(np.pi * (s - s1) / (s2 - s1))
    assert np.abs(z_exact - expected * np.exp(1j * phase)).max() < 1e-3 * a
    assert np.abs(z_spline - z_exact).max() < 0.01 * a


def test_sudden_spin_up_runs():
    from bhadyn import simulate

    model = load_model(
        None,
        {
            "operation.ramp_time": 0.0,
            "numerics.elements": 20,
            "solver.duration": 0.3,
            "solver.dt": 0.002,
        },
    )
    sol = simulate(model)
    assert sol.success, sol.message
    # the drive turns at full speed from t = 0: the top's total rotation is −Ω t
    top = sol.u[:, -1, 5]
    assert top[-1] == pytest.approx(-model.operation.rotary_speed * sol.t[-1], rel=1e-9)


@pytest.mark.parametrize("name", ["li2020-model", "li2020-rig"])
def test_shipped_calibrations_are_the_builtin_models_and_fit_their_tables(name):
    """The committed calibration (docs/calibration/<name>/) is the built-in model, and meets
    the fit we claim: within 15 % mean |relative error| on its own table in the fitted window,
    with the states the table names."""
    import json
    from pathlib import Path

    docs = Path(__file__).resolve().parents[1] / "docs" / "calibration" / name
    cal = json.loads((docs / "calibration.json").read_text())
    shipped = load_model(name)
    assert load_model(docs / "model.toml").bows == shipped.bows
    for p in cal["parameters"]:
        kind, index, field = p["path"].split(".")
        assert kind == "bows"
        assert getattr(shipped.bows[int(index)], field) == pytest.approx(p["value"], rel=1e-12)
    assert cal["mean_abs_relative_error"]["steady"] < 0.15
    for row in cal["rows"]:
        if row["state_target"]:
            assert row["state_steady"] == row["state_target"], row["position_m"]
