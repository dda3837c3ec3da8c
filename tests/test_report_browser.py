"""The HTML reports in a real browser: headless Chromium (Debian's ``chromium``) driven by
Playwright for Python through ``executable_path``, so that no browser is downloaded.

Each report is opened from its file, as from a mail attachment, and the test asserts that
every figure is drawn (the plotly div exists, holds data and has drawn its traces), that the
browser logged no console error and no page error, and that the page opened in time; a
screenshot of each page is kept in the test's tmp folder (``<name>.png``).

Skipped, with the reason, only where no browser can be had: Playwright is not installed, or
no Chromium is found (``$BHADYN_CHROMIUM``, ``chromium``, ``chromium-browser``,
``google-chrome``). ``.ci/run`` installs both.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from bhadyn.cli.app import app
from bhadyn.studies import build_report

REPO = Path(__file__).resolve().parents[1]

#: The 13-case 'study all' folder of the calibrated model shipped with the docs (full runs).
ALL_STUDIES = REPO / "docs" / "studies" / "li2020-model"

#: What the page shows of each figure: drawn, with data, with its traces in the SVG.
FIGURE_STATE = """() => Array.from(document.querySelectorAll('div.plot')).map(el => ({
  id: el.id,
  plotted: !!el._fullLayout,
  traces: (el.data || []).length,
  points: (el.data || []).reduce((n, t) => n + ((t.x || t.z || []).length || 0), 0),
  drawn: el.querySelectorAll(
    '.scatterlayer .trace, .heatmaplayer .hm, .contourlayer .contour, .barlayer .trace'
  ).length,
  width: el.getBoundingClientRect().width,
}))"""


def _chromium() -> str | None:
    found = os.environ.get("BHADYN_CHROMIUM")
    if found and Path(found).is_file():
        return found
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("Playwright for Python is not installed (pip install playwright)")
    executable = _chromium()
    if executable is None:
        pytest.skip("no Chromium found (apt-get install chromium, or set $BHADYN_CHROMIUM)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        yield b
        b.close()


def open_report(browser: Any, page_file: Path, shot: Path) -> tuple[list[dict[str, Any]], float]:
    """Open ``page_file`` in a fresh page; assert every figure drawn and no console error;
    save a full-page screenshot to ``shot``. Returns the figures' state and the seconds from
    navigation to the last figure drawn."""
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    start = time.perf_counter()
    page.goto(page_file.resolve().as_uri())
    page.wait_for_selector("body[data-rendered=true]", state="attached", timeout=60_000)
    seconds = time.perf_counter() - start
    figures = page.evaluate(FIGURE_STATE)
    page.screenshot(path=str(shot), full_page=True)
    page.close()
    assert figures, f"{page_file}: no figure"
    for fig in figures:
        assert fig["plotted"] and fig["traces"] and fig["points"], f"{page_file}: {fig}"
        assert fig["drawn"] > 0 and fig["width"] > 100, f"{page_file}: not drawn: {fig}"
    assert not errors, f"{page_file}: console errors {errors}"
    assert shot.stat().st_size > 10_000
    return figures, seconds


def test_default_run_and_position_study_reports(browser: Any, tmp_path: Path) -> None:
    """The reports of the default run and of ``bhadyn study positions`` (both in short form:
    the default model for 2 s, the position study's short form)."""
    runner = CliRunner()
    run = tmp_path / "run"
    res = runner.invoke(
        app,
        [
            "run",
            "--duration",
            "2",
            "--set",
            "window.transient_revolutions=1",
            "--out",
            str(run),
            "--quiet",
            "--report",
        ],
    )
    assert res.exit_code == 0, res.output
    study = tmp_path / "positions"
    res = runner.invoke(
        app,
        [
            "study",
            "positions",
            "--short",
            "--workers",
            "1",
            "--out",
            str(study),
            "--quiet",
            "--report",
        ],
    )
    assert res.exit_code == 0, res.output
    figs, _ = open_report(browser, run / "report.html", tmp_path / "run.png")
    assert len(figs) >= 5  # four orbits and the time series
    figs, _ = open_report(browser, study / "report.html", tmp_path / "positions.png")
    assert len(figs) >= 6  # four orbits, the ranges, the time series


def test_map_report(browser: Any, tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "map"
    sets = [
        "numerics.elements=24",
        "solver.dt=0.002",
        "solver.output_interval=0.004",
        "operation.ramp_time=0.2",
        "window.transient_revolutions=1",
        "solver.revolutions=3",
    ]
    res = runner.invoke(
        app,
        [
            "map",
            "--x",
            "operation.rpm=300:400:2",
            "--y",
            "wellbore.friction=0.1:0.3:2",
            "--workers",
            "1",
            "--out",
            str(out),
            "--quiet",
            "--report",
            *[a for s in sets for a in ("--set", s)],
        ],
    )
    assert res.exit_code == 0, res.output
    (fig,), _ = open_report(browser, out / "report.html", tmp_path / "map.png")
    assert fig["traces"] >= 2


def _study_all_folder(tmp_path: Path) -> Path:
    """The docs' 13 full-length cases where their result files are on this machine (they are
    not in git), else ``bhadyn study all`` run here in its short form."""
    cases = list(ALL_STUDIES.glob("*/cases/*"))
    if len(cases) >= 13 and all((c / "result.nc").is_file() for c in cases):
        return ALL_STUDIES
    from bhadyn.studies import load_study, run_studies

    out = tmp_path / "study-all"
    run_studies(load_study("all"), out, short=True, workers=2)
    return out


def test_thirteen_case_study_report_is_small_and_drawn(browser: Any, tmp_path: Path) -> None:
    """The 13 cases of ``bhadyn study all`` (the docs' full-length ones where present, else a
    short ``study all`` run here): under 15 MB, every figure drawn. How long it takes to draw
    is a benchmark (benchmarks/bench_report.py), not a test: it was 2 s on one machine and
    4-5 s on another with the same page, and a test may not hang on the processor."""
    page_file = tmp_path / "all.html"
    page_file.write_text(build_report(_study_all_folder(tmp_path)), encoding="utf-8")
    assert page_file.stat().st_size < 15e6
    figs, _ = open_report(browser, page_file, tmp_path / "all.png")
    assert len(figs) >= 13 + 4  # an orbit per case at 1.0 m (four for positions), the ranges
