"""The start-up and measurement windows of a run (bhadyn.analysis.summary): the steady window after
the
stated transient and the whole run from rest, both reported in summary.json and summary.csv
and named in the figures; a run too short for its steady window is never shrunk silently.

One short simulation (30 elements, 300 r/min, 1.2 s) serves every test: the too-short cases
reuse its solution with a model that asks for a longer transient.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import bhadyn
from bhadyn import BhadynWarning
from bhadyn.analysis.summary import (
    POSITION_METRICS,
    minimum_duration,
    steady_start,
    steady_window_problem,
    summarize,
    transient_time,
)
from bhadyn.cli.app import app
from bhadyn.plot import (
    plot_study_ranges,
    plot_study_trajectories,
    plot_timeseries,
    plot_trajectories,
)
from bhadyn.studies.definition import Study
from bhadyn.studies.job import run_job
from bhadyn.studies.plan import Case, model_digest
from bhadyn.studies.report import (
    CSV_METRICS,
    position_reference_rows,
    summary_rows,
    write_summary_csv,
)
from bhadyn.studies.results import CaseResult

RPM = 300.0
RAMP = 0.2
TRANSIENT_REVS = 1.0
DURATION = 1.2
SHORT: dict[str, Any] = {
    "numerics.elements": 30,
    "operation.rpm": RPM,
    "operation.ramp_time": RAMP,
    "window.transient_revolutions": TRANSIENT_REVS,
    "solver.duration": DURATION,
    "solver.dt": 0.002,
    "solver.output_interval": 0.004,
    "numerics.measuring_positions": [0.05, 0.1, 0.3, 1.0],
}
RANGES = ("x_range_mm", "y_range_mm")


@pytest.fixture(scope="module")
def job(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any, dict[str, Any]]:
    out = tmp_path_factory.mktemp("windows")
    model = bhadyn.load_model(None, SHORT)
    return out, model, run_job(model, out)


@pytest.fixture(scope="module")
def sol(job: tuple[Path, Any, dict[str, Any]]) -> Any:
    return bhadyn.load_result(job[0] / "result.nc")


def _with_transient(sol: Any, revolutions: float) -> Any:
    """The same solution, read with a model that discards ``revolutions`` revolutions."""
    model = bhadyn.load_model(sol.model, {"window.transient_revolutions": revolutions})
    return dataclasses.replace(sol, model=model)


def test_both_windows_in_summary_json(job: tuple[Path, Any, dict[str, Any]]) -> None:
    out, _, _ = job
    summary = json.loads((out / "summary.json").read_text())
    steady, whole = summary["window"]["steady"], summary["window"]["whole_run"]
    assert steady["start_s"] == pytest.approx(RAMP + TRANSIENT_REVS * 60.0 / RPM, rel=1e-12)
    assert steady["end_s"] == pytest.approx(DURATION)
    assert steady["transient_revolutions"] == TRANSIENT_REVS
    assert steady["ramp_time_s"] == RAMP
    assert steady["measured"] is True and steady["note"] is None
    assert steady["revolutions"] == pytest.approx((DURATION - steady["start_s"]) * RPM / 60)
    assert whole["start_s"] == 0.0 and whole["end_s"] == steady["end_s"]
    assert whole["samples"] > steady["samples"] >= 16
    # The old key stays, and is the steady window's start (no longer capped at half the run).
    assert summary["transient_discarded_s"] == steady["start_s"]
    for p in summary["positions"]:
        assert set(POSITION_METRICS) <= set(p)
        assert set(POSITION_METRICS) <= set(p["whole_run"])
        assert p["state"] and p["whole_run"]["state"]
        assert p["measures"]["duration_s"] == pytest.approx(DURATION - steady["start_s"], abs=0.01)
        assert p["whole_run"]["measures"]["duration_s"] == pytest.approx(DURATION)


def test_whole_run_range_is_at_least_the_steady_range(
    job: tuple[Path, Any, dict[str, Any]],
) -> None:
    _, _, summary = job
    for p in summary["positions"]:
        for key in RANGES:
            assert p["whole_run"][key] >= p[key] > 0.0, (p["s_m"], key)


def test_steady_start_is_ramp_plus_transient_revolutions() -> None:
    for rpm, ramp, n in ((100.0, 0.5, 5.0), (300.0, 0.2, 1.0), (700.0, 0.5, 2.5), (60.0, 0, 0)):
        model = bhadyn.load_model(
            None,
            {
                "operation.rpm": rpm,
                "operation.ramp_time": ramp,
                "window.transient_revolutions": n,
            },
        )
        assert steady_start(model) == pytest.approx(ramp + n * 60.0 / rpm, rel=1e-12)
        assert minimum_duration(model) == pytest.approx(ramp + (n + 1) * 60.0 / rpm, rel=1e-12)
    # A string that does not turn: only the ramp is discarded.
    still = bhadyn.load_model(None, {"operation.rpm": 0, "operation.ramp_time": 0.3})
    assert steady_start(still) == 0.3


def test_steady_window_is_not_capped_at_half_the_run(sol: Any) -> None:
    # 3.5 revolutions after a 0.2 s ramp end at 0.9 s, past half of the 1.2 s run.
    late = _with_transient(sol, 3.5)
    summary = summarize(late)
    steady = summary["window"]["steady"]
    assert transient_time(late) == steady["start_s"] == pytest.approx(0.9)
    assert steady["measured"] and steady["revolutions"] == pytest.approx(1.5)
    for p in summary["positions"]:
        assert p["measures"]["duration_s"] == pytest.approx(0.3, abs=0.01)


@pytest.mark.parametrize(
    ("revolutions", "why"),
    [(4.5, "0.5 revolution"), (6.0, "not shorter than the run"), (10.0, "not shorter")],
)
def test_too_short_steady_window_warns_and_does_not_shrink(
    sol: Any, revolutions: float, why: str
) -> None:
    short = _with_transient(sol, revolutions)
    with pytest.warns(BhadynWarning, match="steady-window metrics are reported as absent"):
        summary = summarize(short)
    steady = summary["window"]["steady"]
    assert steady["start_s"] == pytest.approx(RAMP + revolutions * 60.0 / RPM)  # not shrunk
    assert steady["end_s"] == pytest.approx(DURATION)
    assert steady["measured"] is False
    assert why in steady["note"] and "window.transient_revolutions" in steady["note"]
    assert summary["transient_discarded_s"] == steady["start_s"]
    for p in summary["positions"]:
        assert all(p[key] is None for key in POSITION_METRICS)
        # The whole run from rest is still measured.
        assert p["whole_run"]["x_range_mm"] > 0.0 and p["whole_run"]["state"]
    # The figures still draw, and say that there is no steady window.
    fig = plot_trajectories(short, summary)
    assert "too short" in fig.get_suptitle()
    plot_timeseries(short)


def test_steady_window_problem_thresholds() -> None:
    model = bhadyn.load_model(None, SHORT)
    minimum = minimum_duration(model)  # 0.2 s + 2 revolutions of 0.2 s
    assert minimum == pytest.approx(0.6)
    assert steady_window_problem(model, minimum) is None  # exactly one revolution passes
    assert steady_window_problem(model, DURATION) is None
    assert "0.75 revolution" in steady_window_problem(model, 0.55)
    assert "not shorter than the run" in steady_window_problem(model, 0.3)
    assert "output sample" in steady_window_problem(model, DURATION, samples=5)


def test_cli_run_refuses_a_run_too_short_for_its_window(tmp_path: Path) -> None:
    sets = [f"--set={k}={v}" for k, v in SHORT.items() if k != "solver.duration"]
    runner = CliRunner()
    res = runner.invoke(app, ["run", *sets, "--duration", "0.5", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    text = " ".join((res.stderr or res.output).split())
    for needle in ("--duration ≥ 0.6 s", "window.transient_revolutions", "--revolutions ≥ 2"):
        assert needle in text, text
    assert not (tmp_path / "o" / "result.nc").exists()
    res = runner.invoke(app, ["run", *sets, "--revolutions", "1.5", "--out", str(tmp_path / "p")])
    assert res.exit_code == 2, res.output


def test_summary_csv_has_both_windows(job: tuple[Path, Any, dict[str, Any]], tmp_path: Path):
    out, model, summary = job
    study = Study(name="w", title="window test")
    case = CaseResult(Case("base", (), model, model_digest(model)), out, summary, "run")
    rows = summary_rows(study, [case])
    assert len(rows) == len(summary["positions"])
    for row, p in zip(rows, summary["positions"], strict=True):
        assert row["x_range_mm"] == p["x_range_mm"]
        assert row["x_range_whole_mm"] == p["whole_run"]["x_range_mm"]
        assert row["y_range_whole_mm"] == p["whole_run"]["y_range_mm"]
        assert row["state_whole"] == p["whole_run"]["state"]
        assert row["steady_start_s"] == summary["window"]["steady"]["start_s"]
        assert row["steady_end_s"] == summary["window"]["steady"]["end_s"]
    write_summary_csv(tmp_path / "summary.csv", study, rows)
    with (tmp_path / "summary.csv").open() as fh:
        header = next(csv.reader(fh))
    assert header == ["case", "s_m", *CSV_METRICS, "status"]
    i = header.index("y_range_mm")
    assert header[i + 1 : i + 3] == ["x_range_whole_mm", "y_range_whole_mm"]
    # The reference helpers still read the steady ranges.
    ref = {r["s_m"]: r for r in position_reference_rows(rows)}
    assert ref[1.0]["x_mm"] == summary["positions"][-1]["x_range_mm"]
    # The study figures name the window.
    assert "steady window" in plot_study_ranges(study, rows).get_suptitle()
    assert "whole run" in plot_study_trajectories(study, [case]).get_suptitle()


def test_csv_row_of_a_summary_without_steady_metrics(
    job: tuple[Path, Any, dict[str, Any]], sol: Any
) -> None:
    out, model, _ = job
    with pytest.warns(BhadynWarning):
        summary = summarize(_with_transient(sol, 6.0))
    study = Study(name="w", title="window test")
    case = CaseResult(Case("base", (), model, model_digest(model)), out, summary, "run")
    rows = summary_rows(study, [case])
    assert all(r["x_range_mm"] is None and r["x_range_whole_mm"] > 0 for r in rows)
    plot_study_ranges(study, rows)  # whole-run lines only; does not fail
