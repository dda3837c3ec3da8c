"""HTML reports (``bhadyn report``, ``--report``) and motion-state maps (``bhadyn map``):
the files, their contents, sizes, resume and failed cells, without a browser (the browser
test is tests/test_report_browser.py).

The runs are tiny (coarse mesh, a few revolutions at 300-400 r/min): a second or two each.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import bhadyn.studies.executors as executors
from bhadyn.cli.app import app
from bhadyn.cli.map import map_
from bhadyn.plot import envelope_indices, path_indices, rounded
from bhadyn.studies import (
    DEFAULT_X,
    DEFAULT_Y,
    PROVENANCE,
    ReportError,
    StudyError,
    build_report,
    folder_kind,
    load_state_map,
    parse_axis,
    run_state_map,
)
from conftest import TINY_SETS

REPO = Path(__file__).resolve().parents[1]

TINY_DURATION = "0.8"
#: The same as overrides of a study or map (revolutions instead of a duration).
TINY_MAP = [*TINY_SETS[:5], "solver.revolutions=3"]

#: A two-case study file over the tiny run.
STUDY_TOML = """
[study]
name = "tiny"
title = "tiny rpm study"
position = 1.0

[study.set]
"numerics.elements" = 24
"solver.dt" = 0.002
"solver.output_interval" = 0.004
"operation.ramp_time" = 0.2
"window.transient_revolutions" = 1
"solver.revolutions" = 3
"operation.wob" = "0.1 N"

[study.axes]
"operation.rpm" = [300, 400]
"""


def figures(page: str) -> dict[str, Any]:
    """The Plotly figure dicts inlined in a report page."""
    m = re.search(r"<script type='application/json' id='bhadyn-figures'>(.*?)</script>", page, re.S)
    assert m, "no figure data in the page"
    data: dict[str, Any] = json.loads(m.group(1).replace("<\\/", "</"))
    return data


def assert_self_contained(page: str) -> None:
    """No script, style or image is fetched: everything is inline."""
    assert "plotly.js v" in page  # the library itself
    assert not re.search(r"<script[^>]+src=", page)
    assert not re.search(r"<link[^>]+href=", page)
    assert not re.search(r"<img[^>]+src=['\"](?!data:)", page)


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory, runner: CliRunner) -> Path:
    out = tmp_path_factory.mktemp("run")
    sets = [a for s in [*TINY_SETS, "operation.wob=0.2 N"] for a in ("--set", s)]
    res = runner.invoke(
        app, ["run", *sets, "--duration", TINY_DURATION, "--out", str(out), "--quiet", "--report"]
    )
    assert res.exit_code == 0, res.output
    return out


# ----- decimation ---------------------------------------------------------------------------


def test_path_decimation_keeps_the_ranges() -> None:
    t = np.linspace(0.0, 10.0, 20001)
    x = np.sin(7.3 * t) + 0.01 * np.sin(91 * t)
    y = np.cos(3.1 * t)
    idx = path_indices([x, y], 1000)
    assert idx.size <= 1010 and idx[0] == 0 and idx[-1] == t.size - 1
    assert np.ptp(x[idx]) == np.ptp(x) and np.ptp(y[idx]) == np.ptp(y)
    assert np.all(np.diff(idx) > 0)


def test_envelope_decimation_keeps_every_peak() -> None:
    rng = np.random.default_rng(1)
    v = rng.normal(size=30001)
    v[12345] = 40.0  # a spike
    idx = envelope_indices(v, 500)
    assert idx.size <= 1002 and 12345 in idx
    assert v[idx].max() == v.max() and v[idx].min() == v.min()
    assert envelope_indices(v[:100], 500).tolist() == list(range(100))


def test_rounded_keeps_significant_digits() -> None:
    assert rounded([1234.5678, 0.5], 4) == [1235.0, 0.0]
    assert rounded([1e-6, 2.5e-6], 3) == [1e-6, 2.5e-6]
    assert rounded([float("inf"), np.nan]) == [None, None]


# ----- map axes -----------------------------------------------------------------------------


def test_parse_axis() -> None:
    assert parse_axis("wellbore.friction=0:0.5:6").values == (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
    assert parse_axis("operation.rpm=100,300").values == (100.0, 300.0)
    assert len(parse_axis(DEFAULT_X).values) == 8 and len(parse_axis(DEFAULT_Y).values) == 6
    for bad in (
        "operation.rpm",
        "=1:2:3",
        "a=1:2",
        "a=1:x:3",
        "a=1:2:0",
        "a=1:2:1",
        "a=1,1",
        "a=nan:1:2",
        "a=1:2:2.5",
    ):
        with pytest.raises(StudyError, match="--x"):
            parse_axis(bad)


def test_cli_map_defaults_are_the_library_defaults() -> None:
    import inspect

    params = inspect.signature(map_).parameters
    assert params["x"].default == DEFAULT_X and params["y"].default == DEFAULT_Y


# ----- run report -----------------------------------------------------------------------------


def test_run_report_beside_the_results(run_dir: Path) -> None:
    page = (run_dir / "report.html").read_text()
    assert_self_contained(page)
    assert (run_dir / "report.html").stat().st_size < 15e6
    figs = figures(page)
    positions = json.loads((run_dir / "summary.json").read_text())["positions"]
    # an orbit per measuring position and the time series (the whole string's contact only
    # from a full-field result: test_whole_string_series)
    assert len(figs) == len(positions) + 1
    for fig in figs.values():
        assert fig["data"] and any(len(t.get("x") or []) > 1 for t in fig["data"])
    series = next(f for f in figs.values() if "yaxis4" in f["layout"])
    titles = [series["layout"][f"yaxis{a}"]["title"]["text"] for a in ("", "2", "3", "4")]
    assert titles == [
        "x (right) [mm]",
        "y (high side) [mm]",
        "contact force [N]",
        "friction torque [N·m]",
    ]
    # provenance: the command and the model as given, units as written
    prov = json.loads((run_dir / PROVENANCE).read_text())
    assert prov["overrides"][-1] == "operation.wob=0.2 N"
    assert prov["given"]["operation"]["wob"] == "0.2 N"
    assert "0.2 N" in page and "values given with units or by --set" in page
    # the verdicts' reasons and the footer
    assert "— why" in page and "amplitude_over_c" in page
    sha = __import__("hashlib").sha256((run_dir / "model.toml").read_bytes()).hexdigest()
    assert f"model SHA-256 <code>{sha}</code>" in page
    assert "bhadyn 0.1.0" in page or "bhadyn " in page


def test_position_series_reproduce_the_stored_contact_force(run_dir: Path) -> None:
    from bhadyn.io import load_result
    from bhadyn.studies.report_data import position_series, string_series

    sol = load_result(run_dir / "result.nc")
    assert string_series(sol) is None  # only the measuring positions' nodes are stored
    for s, series in zip(sol.model.numerics.measuring_positions, position_series(sol), strict=True):
        stored = sol.contact_force[:, sol.nearest_node(float(s))]
        assert series.contact_force is not None and series.torque is not None
        np.testing.assert_array_equal(series.contact_force, stored)
        # the torque's normal force, recomputed from the stored (float32) motion, agrees
        from bhadyn.studies.report_data import _contact_at

        node = sol.nearest_node(float(s))
        from bhadyn.model import build_mesh

        mesh = build_mesh(sol.model)
        normal, _ = _contact_at(sol, [node], [mesh.nearest_node(s)], mesh)
        np.testing.assert_allclose(normal[:, 0], stored, atol=1e-3 * max(stored.max(), 1e-9))
        # Coulomb: |torque| <= μ F_n R where the string slides on the wall
        bound = sol.model.wellbore.friction * normal[:, 0] * 0.0025  # R = 2.5 mm
        assert np.all(np.abs(series.torque) <= bound * (1 + 1e-6) + 1e-12)


def test_whole_string_series(tmp_path: Path) -> None:
    from bhadyn.model import load_model
    from bhadyn.studies import run_job

    model = load_model(None, [*TINY_SETS, "output.nodes=all"])
    run_job(model, tmp_path, duration=float(TINY_DURATION), figures=False)
    figs = figures(build_report(tmp_path))
    assert len(figs) == len(model.numerics.measuring_positions) + 2
    whole = list(figs.values())[-1]
    assert [t["name"] for t in whole["data"]] == ["whole string", "whole string"]


def test_report_command(run_dir: Path, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "mail" / "run.html"
    res = runner.invoke(app, ["report", str(run_dir), "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    info = json.loads(res.stdout)
    assert info["kind"] == "run" and info["bytes"] == out.stat().st_size
    assert folder_kind(run_dir) == "run"
    # not a results folder, a file, a wrong suffix: exit 2 with a message
    for args in (
        ["report", str(tmp_path)],
        ["report", str(out)],
        ["report", str(run_dir), "-o", str(tmp_path / "r.pdf")],
    ):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, res.output
        assert "error" in res.output
    with pytest.raises(ReportError, match="not a results folder"):
        build_report(tmp_path)


def test_report_without_result_file(run_dir: Path, tmp_path: Path) -> None:
    """A run folder with only model.toml and summary.json still gives the tables."""
    d = tmp_path / "light"
    d.mkdir()
    for name in ("model.toml", "summary.json"):
        (d / name).write_bytes((run_dir / name).read_bytes())
    page = build_report(d)
    assert "no result.nc in the folder" in page and figures(page) == {}
    assert "not recorded in this folder" in page


def test_counts_in_the_pages_are_pluralised() -> None:
    from bhadyn.studies.html_page import counted

    assert [counted(n, "case") for n in (0, 1, 2)] == ["0 cases", "1 case", "2 cases"]


def test_run_report_says_how_long_the_run_went(run_dir: Path) -> None:
    """The model line gives the run's own length (0.8 s at 300 r/min after a 0.2 s ramp: 3
    revolutions), not the model's solver.revolutions (15), which --duration replaced."""
    page = (run_dir / "report.html").read_text()
    assert "0.8 s simulated, 3 revolutions after a 0.2 s ramp" in page
    assert "15 revolutions" not in page


def test_orbit_titles_are_escaped_once(run_dir: Path, tmp_path: Path) -> None:
    """Plotly reads a title's tags and &amp;, &lt;, &gt; but shows &quot; as written: a state
    with quotes ("8" shape swing) must reach the title as it is."""
    from bhadyn.plot import plotly_text

    assert plotly_text('"8" shape swing') == '"8" shape swing'
    assert plotly_text("a<b & c>d") == "a&lt;b &amp; c&gt;d"
    d = tmp_path / "eight"
    d.mkdir()
    for name in ("model.toml", "summary.json", "result.nc"):
        (d / name).write_bytes((run_dir / name).read_bytes())
    summary = json.loads((d / "summary.json").read_text())
    for p in summary["positions"]:
        p["state"] = '"8" shape swing'
    (d / "summary.json").write_text(json.dumps(summary))
    titles = [
        f["layout"]["title"]["text"]
        for f in figures(build_report(d)).values()
        if "m from the bit" in f["layout"]["title"]["text"]
    ]
    assert titles and all('<b>"8" shape swing</b>' in t for t in titles), titles
    assert not any("&quot;" in t or "&#x27;" in t for t in titles)


def test_calibration_report(tmp_path: Path) -> None:
    page = build_report(REPO / "docs" / "calibration" / "li2020-model")
    assert_self_contained(page)
    figs = figures(page)
    assert len(figs) == 2
    scatter, bars = figs.values()
    assert {t["type"] for t in bars["data"]} == {"bar"}
    assert "residuals in the fitted window" in page and "bows.2.amplitude" in page


# ----- study reports --------------------------------------------------------------------------


def test_study_report(tmp_path: Path, runner: CliRunner) -> None:
    spec = tmp_path / "tiny.toml"
    spec.write_text(STUDY_TOML)
    out = tmp_path / "study"
    res = runner.invoke(
        app, ["study", str(spec), "--out", str(out), "--workers", "1", "--quiet", "--report"]
    )
    assert res.exit_code == 0, res.output
    page = (out / "report.html").read_text()
    assert_self_contained(page)
    figs = figures(page)
    assert len(figs) == 2 + 1  # two orbits at 1.0 m, the ranges
    ranges = list(figs.values())[-1]
    assert {t["yaxis"] for t in ranges["data"]} == {"y", "y2"}
    assert "axis operation.rpm" in page and "&quot;0.1 N&quot;" in page  # as written
    assert "swept (see the cases)" in page
    assert folder_kind(out) == "study"


# ----- motion-state maps ----------------------------------------------------------------------


def test_map_cli_resumes_and_reports(tmp_path: Path, runner: CliRunner) -> None:
    out = tmp_path / "map"
    args = [
        "map",
        "--x",
        "operation.rpm=300:400:2",
        "--y",
        "wellbore.friction=0.1,0.3",
        "--position",
        "0.6",
        "--workers",
        "1",
        "--out",
        str(out),
        "--quiet",
    ]
    sets = [a for s in TINY_MAP for a in ("--set", s)]
    res = runner.invoke(app, [*args, *sets, "--report", "--json"])
    assert res.exit_code == 0, res.output
    info = json.loads(res.stdout)
    assert info["x"]["values"] == [300.0, 400.0] and info["position_m"] == 0.6
    assert sum(info["counts"].values()) == 4
    smap = load_state_map(out)
    assert {(c.ix, c.iy) for c in smap.cells} == {(0, 0), (0, 1), (1, 0), (1, 1)}
    assert all(c.status == "ok" and c.state and c.displacement_mm for c in smap.cells)
    for f in ("map.png", "map.json", "summary.csv", "study.json", "report.html"):
        assert (out / f).is_file(), f
    assert not list(out.glob("cases/*/result.nc"))  # summary-only cells
    page = (out / "report.html").read_text()
    assert "2 × 2 = 4 cells (" in page
    (fig,) = figures(page).values()
    assert fig["data"][0]["type"] == "heatmap"
    assert {t["name"] for t in fig["data"][1:]} >= {c.state for c in smap.cells}
    # resume: nothing runs again
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("cases/*/summary.json")}
    res = runner.invoke(app, [*args, *sets])
    assert res.exit_code == 0, res.output
    assert stamps == {p: p.stat().st_mtime_ns for p in out.glob("cases/*/summary.json")}
    # bad input: exit 2
    for bad in (
        ["--x", "operation.rpm=1:2"],
        ["--position", "9"],
        ["--x", "wellbore.friction=0:1:2"],
    ):
        res = runner.invoke(app, ["map", *bad, "--out", str(tmp_path / "bad"), "--quiet"])
        assert res.exit_code == 2, res.output


def test_map_failed_cells_are_shown_as_failed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = executors.run_job

    def failing(model: Any, out_dir: Any, **kw: Any) -> dict[str, Any]:
        if Path(out_dir).name == "rpm-400_friction-0.3":
            raise FloatingPointError("the Newton iteration diverged (injected)")
        return real(model, out_dir, **kw)

    monkeypatch.setattr(executors, "run_job", failing)
    smap = run_state_map(
        "operation.rpm=300,400",
        "wellbore.friction=0.1,0.3",
        tmp_path / "map",
        overrides=TINY_MAP,
        workers=1,
    )
    bad = [c for c in smap.cells if c.status == "failed"]
    assert [c.case for c in bad] == ["rpm-400_friction-0.3"]
    assert bad[0].state is None and "diverged" in bad[0].message
    assert smap.counts()["failed"] == 1
    page = build_report(tmp_path / "map")
    (fig,) = figures(page).values()
    heat = fig["data"][0]
    assert heat["z"][bad[0].iy][bad[0].ix] is None  # no state's colour
    crosses = next(t for t in fig["data"] if t["name"] == "solver failed")
    assert crosses["x"] == [400.0] and crosses["y"] == [0.3]
    assert "solver failed" in page


def test_a_run_without_report_still_records_how_it_was_made(tmp_path: Path) -> None:
    """``bhadyn run`` writes ``provenance.json`` (the command, the overrides, the model as
    given) even without ``--report``, so a later ``bhadyn report`` shows the model as given."""
    import json

    from typer.testing import CliRunner

    from bhadyn.cli.app import app

    out = tmp_path / "run"
    sets = ["window.transient_revolutions=1", "numerics.elements=20"]
    args = ["run", "--duration", "2", "--out", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    record = json.loads((out / "provenance.json").read_text())
    assert record["overrides"] == sets
    assert record["given"]["window"]["transient_revolutions"] == 1
