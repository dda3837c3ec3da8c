"""The main job end to end on a coarse rig: files, summary keys, reload, and the motion
states the classifier gives to simulated (not synthetic) trajectories."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import bhadyn
from bhadyn.studies import run_job

COARSE = {
    "numerics.elements": 40,
    "solver.revolutions": 5,
    "window.transient_revolutions": 2,
    "solver.dt": 0.002,
    "solver.output_interval": 0.004,
}


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    model = bhadyn.load_model(None, COARSE)
    return out, model, run_job(model, out)


def test_files_and_summary_keys(job):
    out, _, summary = job
    for name in ("result.nc", "summary.json", "trajectories.png", "timeseries.png"):
        assert (out / name).stat().st_size > 0
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["status"] == "SUCCESS"
    for key in ("steps", "newton_iterations", "wall_time_s", "simulated_time_s"):
        assert key in on_disk
    for pos in on_disk["positions"]:
        for key in (
            "s_m",
            "x_range_mm",
            "y_range_mm",
            "x_mean_mm",
            "y_mean_mm",
            "contact_fraction",
            "whirl",
            "state",
        ):
            assert key in pos
        assert set(pos["whirl"]) >= {"frequency_hz", "direction"}


def test_result_reloads_with_model_and_version(job):
    out, model, _ = job
    sol = bhadyn.load_result(out / "result.nc")
    assert sol.model == model
    t, x, y = sol.trajectory(1.0)
    assert t.size == x.size == y.size > 100
    import xarray as xr

    with xr.open_dataset(out / "result.nc", engine="h5netcdf") as ds:
        assert ds.attrs["bhadyn_version"] == bhadyn.__version__
        assert "[wellbore]" in ds.attrs["model_toml"]
        assert ds["x"].attrs["units"] == "m"


def test_simulated_states_match_the_study_where_it_is_clear(job):
    # docs/model.md, motion states: the middle of the collar rides the wall in the lower right
    # (arc swing); next to the pinned bit the centre makes a small loop (dot-like motion).
    _, _, summary = job
    by_s = {p["s_m"]: p for p in summary["positions"]}
    assert by_s[1.0]["state"] == "circular arc swing"
    assert by_s[0.05]["state"] == "dot-like circular motion"
    # lower right: mean position right of the bottom, at roughly the friction climb angle
    angle = np.degrees(np.arctan2(by_s[1.0]["x_mean_mm"], -by_s[1.0]["y_mean_mm"]))
    assert 5.0 < angle < 25.0
    # the bows turn with the string and drive the swing at the rotation frequency (100 r/min)
    assert_allclose(by_s[1.0]["whirl"]["frequency_hz"], 100 / 60, rtol=0.1)
