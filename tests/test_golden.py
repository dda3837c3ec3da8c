"""Golden master: the default run's summary numbers stay what they were (within 5 %).

A change that moves the default run's X/Y ranges, mean position or states fails here. If the
change is meant (new physics, a recalibrated default model, a fixed bug), regenerate with
``python scripts/golden_master.py`` and say why in the commit (docs/calibration.md,
"Golden master").
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden" / "default_run.json"
#: Relative tolerance: a 5 % change fails.
REL = 0.04
#: Absolute floor for mean positions near zero, mm.
ABS_MEAN = 0.01


def _load_script():
    spec = importlib.util.spec_from_file_location(
        "golden_master", ROOT / "scripts" / "golden_master.py"
    )
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def current():
    return _load_script().golden_numbers()


def test_default_run_matches_golden_master(current):
    golden = json.loads(GOLDEN.read_text())
    assert current["model"] == golden["model"]
    assert current["status"] == golden["status"] == "SUCCESS"
    for now, ref in zip(current["positions"], golden["positions"], strict=True):
        assert now["s_m"] == ref["s_m"]
        for key in ("x_range_mm", "y_range_mm"):
            assert now[key] == pytest.approx(ref[key], rel=REL), (now["s_m"], key)
        for key in ("x_mean_mm", "y_mean_mm"):
            assert now[key] == pytest.approx(ref[key], rel=REL, abs=ABS_MEAN), (now["s_m"], key)
        assert now["state"] == ref["state"], now["s_m"]
        for key in ("x_range_mm", "y_range_mm"):
            assert now["whole_run"][key] == pytest.approx(ref["whole_run"][key], rel=REL)


def test_golden_master_tolerance_catches_a_five_percent_change(current):
    golden = json.loads(GOLDEN.read_text())
    x = golden["positions"][-1]["x_range_mm"]
    assert 1.05 * x != pytest.approx(x, rel=REL)


@pytest.mark.slow
def test_error_controlled_default_reproduces_fixed_steps_within_half_a_percent(current):
    """The default ``solver.error_tolerance`` is the largest that keeps the default run's
    numbers within 0.5 % of those of fixed 1 ms steps (the answers before error control was
    the default; docs/theory.md): ranges, means (floor 0.1 mm) and states at every measuring
    position, steady and whole-run."""
    import bhadyn
    from bhadyn.analysis.summary import summarize

    fixed = summarize(bhadyn.simulate(bhadyn.load_model(None, ["solver.error_tolerance=off"])))
    for now, ref in zip(current["positions"], fixed["positions"], strict=True):
        assert now["state"] == ref["state"], now["s_m"]
        for key in ("x_range_mm", "y_range_mm"):
            assert now[key] == pytest.approx(ref[key], rel=5e-3), (now["s_m"], key)
            assert now["whole_run"][key] == pytest.approx(ref["whole_run"][key], rel=5e-3)
        for key in ("x_mean_mm", "y_mean_mm"):
            assert abs(now[key] - ref[key]) <= 5e-3 * max(abs(ref[key]), 0.1), (now["s_m"], key)
