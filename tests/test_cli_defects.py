"""The rough edges a new user hits on the command line (issue 19): tables that fit an
80-column terminal without cutting a cell, help pages that rewrap at the terminal's width,
flags without a value type, counts in the singular, the worker cap, study files refused with
a reason, and calibrate's default model.

The runs are tiny (coarse mesh, a few revolutions): a second or two each.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from rich.table import Table
from typer.testing import CliRunner

import bhadyn.cli.common as common
import bhadyn.studies as studies
import bhadyn.studies.calibration as calibration
from bhadyn.cli.app import app
from bhadyn.model import DEFAULT_MODEL, ModelError
from bhadyn.studies import Study, StudyError, available_cores, capped_workers, plan_cases
from bhadyn.studies.executors import Task, execute_pool
from conftest import TINY_SETS

#: The terminal width every check here is made at (columns).
WIDTH = 80

#: The same for a study, map or calibration (revolutions instead of a duration).
TINY_CASE = [*TINY_SETS[:5], "solver.revolutions=3"]


def sets(values: list[str]) -> list[str]:
    return [a for v in values for a in ("--set", v)]


@pytest.fixture
def narrow(monkeypatch: pytest.MonkeyPatch) -> None:
    """An 80-column terminal: COLUMNS (typer's help pages read it) and both consoles."""
    monkeypatch.setenv("COLUMNS", str(WIDTH))
    for console in (common.console, common.err_console):
        monkeypatch.setattr(console, "_width", WIDTH)


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


def assert_fits(text: str) -> None:
    """No cell cut with an ellipsis, no line wider than the terminal."""
    assert "…" not in text, text
    widest = max((len(line) for line in text.splitlines()), default=0)
    assert widest <= WIDTH, text


def invoke(runner: CliRunner, *args: str, code: int = 0) -> Any:
    res = runner.invoke(app, list(args))
    assert res.exit_code == code, res.output
    return res


@pytest.fixture(scope="module")
def run_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """A tiny run's folder and its stdout at 80 columns."""
    out = tmp_path_factory.mktemp("run")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("COLUMNS", str(WIDTH))
        mp.setattr(common.console, "_width", WIDTH)
        res = CliRunner().invoke(
            app, ["run", *sets(TINY_SETS), "--duration", "0.8", "--out", str(out), "--quiet"]
        )
    assert res.exit_code == 0, res.output
    return out, res.stdout


# ----- tables at 80 columns -----------------------------------------------------------------


def test_fitted_tables_split_columns_and_repeat_the_keys() -> None:
    table = Table(title="wide")
    for name in ("key", *(f"column {i}" for i in range(8))):
        table.add_column(name, justify="right")
    table.add_row("row-one", *(f"{-1234.5678 * i:.4f}" for i in range(8)))
    table.add_row("row-two", *("dot-like circular motion" if i == 3 else "1" for i in range(8)))
    parts = common.fitted_tables(table, WIDTH, keys=(0,))
    assert len(parts) >= 2
    seen, printed = [], ""
    for part in parts:
        assert part.columns[0].header == "key"  # every part names its rows
        seen += [str(c.header) for c in part.columns[1:]]
        with common.console.capture() as cap:
            common.console.print(part, width=WIDTH)
        assert_fits(cap.get())
        printed += cap.get()
    assert seen == [f"column {i}" for i in range(8)]  # each column once, in order
    for i in range(8):
        assert f"{-1234.5678 * i:.4f}" in printed
    assert "dot-like circular motion" in printed
    assert parts[1].title == "wide (continued)"
    # a table that fits is kept whole
    small = Table("a", "b")
    small.add_row("1", "2")
    assert len(common.fitted_tables(small, WIDTH)) == 1


def test_run_table_fits_80_columns(run_out: tuple[Path, str]) -> None:
    _, text = run_out
    assert_fits(text)
    # every number of the summary is printed whole, the mean y among them
    summary = json.loads((run_out[0] / "summary.json").read_text())
    for p in summary["positions"]:
        assert f"{p['y_mean_mm']:.3f}" in text
        assert p["state"] in text
    assert f"{summary['steps']} steps, " in text


@pytest.mark.slow
def test_directional_run_table_fits_80_columns(
    narrow: None, runner: CliRunner, tmp_path: Path
) -> None:
    """The field BHA's run (10 s simulated): its positions (9.7536, 20.7264 m) and ranges
    (11.3 mm) were cut to "9.75…", "20.7…", "11.3…"."""
    res = invoke(runner, "run", "directional-8.5in", "--quiet", "--out", str(tmp_path / "d"))
    assert_fits(res.stdout)
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    for p in summary["positions"]:
        assert f"{p['s_m']:g}" in res.stdout and f"{p['x_range_mm']:.3f}" in res.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["check"],
        ["check", "directional-8.5in"],
        ["static"],
        ["modes", "--no-wall", "--count", "4"],
        ["modes", "directional-8.5in", "--count", "4", "--rpm", "0", "--rpm", "120"],
        ["buckling"],
        ["buckling", "directional-8.5in"],
        ["scale"],
    ],
    ids=" ".join,
)
def test_model_tables_fit_80_columns(narrow: None, runner: CliRunner, args: list[str]) -> None:
    assert_fits(invoke(runner, *args).stdout)


def test_directional_components_are_printed_whole(narrow: None, runner: CliRunner) -> None:
    text = invoke(runner, "check", "directional-8.5in").stdout
    for label in ("near-bit stabiliser", "MWD in a non-magnetic collar", "80 kg at 9.754 m"):
        assert label in text


def test_classify_fits_80_columns(narrow: None, runner: CliRunner, run_out: Any) -> None:
    assert_fits(invoke(runner, "classify", str(run_out[0] / "result.nc")).stdout)


def test_study_tables_fit_80_columns(narrow: None, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "study"
    res = invoke(
        runner,
        *("study", "rpm", *sets(TINY_CASE), "--workers", "1", "--quiet", "--out", str(out)),
    )
    assert_fits(res.stdout)
    assert "operation.rpm" in res.stdout  # the axis's name, once cut to "operatio…"
    assert "4 cases (4 run, 0 already done, 0 copied)" in " ".join(res.stdout.split())


def test_map_table_fits_80_columns(narrow: None, runner: CliRunner, tmp_path: Path) -> None:
    res = invoke(
        runner,
        *("map", "--x", "operation.rpm=300,400", "--y", "wellbore.friction=0.1,0.2"),
        *(*sets(TINY_CASE), "--workers", "1", "--quiet", "--out", str(tmp_path / "map")),
    )
    assert_fits(res.stdout)
    assert "4 cells (" in res.stdout


def test_calibrate_tables_fit_80_columns(narrow: None, runner: CliRunner, tmp_path: Path) -> None:
    target = tmp_path / "target.toml"
    target.write_text(
        '[target]\nname = "tiny"\nbase = "lab-rig"\n'
        "[[target.rows]]\nposition = 0.3\nx_range_mm = 0.5\ny_range_mm = 0.2\n"
        "[[target.rows]]\nposition = 1.0\nx_range_mm = 0.8\ny_range_mm = 0.3\n"
    )
    res = invoke(
        runner,
        *("calibrate", str(target), "--fit", "wellbore.friction=0.1:0.3"),
        *(*sets(TINY_CASE), "--max-iterations", "1", "--workers", "1", "--quiet"),
        *("--out", str(tmp_path / "cal")),
    )
    assert_fits(res.stdout)
    assert "0.1 to 0.3" in res.stdout  # the bounds, no longer "0.1 … 0.3"


# ----- help pages ---------------------------------------------------------------------------

COMMANDS = [
    "check",
    "static",
    "modes",
    "buckling",
    "run",
    "classify",
    "scale",
    "study",
    "calibrate",
    "map",
    "report",
]


def ragged_lines(text: str) -> list[str]:
    """Lines of a help page broken before the terminal's width in the middle of a paragraph:
    the next line's first word would have fitted on them (a greedy wrap never does that).
    Inside a panel the column of the text is where the continuation line starts; typer's
    ``[default: ...]`` notes are lines of their own."""
    out = []
    lines = text.splitlines()
    for prev, line in zip(lines, lines[1:], strict=False):
        boxed = line.startswith("│") and prev.startswith("│")
        if boxed:
            prev, line = prev[1:-1].rstrip(), line[1:-1].rstrip()
            room = WIDTH - 3  # the borders and the right padding
        else:
            room = WIDTH - 1  # rich leaves the last column free
        body = line.lstrip()
        if not body or not prev.strip() or body.startswith(("[", "╭", "╰", "*")):
            continue
        start = len(line) - len(body)
        # a panel's row starts in its first columns (the required mark, the option or
        # command); a line that goes on the text of the line above starts further in, where
        # that text is
        if boxed and start < 4:
            continue
        if len(prev) <= start or prev[start] == " " or (start and prev[start - 1] != " "):
            continue
        before = prev[start:]
        word = body.split()[0]
        if start + len(before.rstrip()) + 1 + len(word) <= room:
            out.append(f"{prev!r} / {line!r}")
    return out


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_wraps_at_the_terminal_width(
    narrow: None, runner: CliRunner, command: str | None
) -> None:
    res = invoke(runner, *([command] if command else []), "--help")
    text = res.stdout
    assert max(len(line) for line in text.splitlines()) <= WIDTH, text
    assert ragged_lines(text) == [], text
    assert "<bool>" not in text  # a flag takes no value
    assert "--help" in text


def test_run_help_rewraps_its_second_paragraph(narrow: None, runner: CliRunner) -> None:
    text = " ".join(invoke(runner, "run", "--help").stdout.split())
    assert "(exit 130, 143); a failed run keeps its states so far (exit 1)." in text


def test_flags_show_no_value_type(narrow: None, runner: CliRunner) -> None:
    text = invoke(runner, "run", "--help").stdout
    flags = [line for line in text.splitlines() if "--json" in line or "--quiet" in line]
    assert flags and all("<" not in line for line in flags)
    assert "<path>" in text and "<float range>" in text  # options with values keep theirs


# ----- counts -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("count", "text"),
    [(1, "1 case"), (2, "2 cases"), (0, "0 cases"), (1.0, "1 case"), (1.5, "1.5 cases")],
)
def test_plural(count: float, text: str) -> None:
    assert common.plural(count, "case") == text


def test_plural_keeps_large_integers_whole() -> None:
    assert common.plural(1234567, "step") == "1234567 steps"


def test_a_one_case_study_says_1_case(narrow: None, runner: CliRunner, tmp_path: Path) -> None:
    res = invoke(
        runner,
        *("study", "positions", *sets(TINY_CASE), "--workers", "1", "--quiet"),
        *("--out", str(tmp_path / "positions")),
    )
    assert "1 case (1 run, 0 already done, 0 copied)" in " ".join(res.stdout.split())
    assert_fits(res.stdout)  # the table beside the reference among them
    assert "state named" in res.stdout


# ----- the worker cap -----------------------------------------------------------------------


def test_available_cores_is_the_affinity_of_this_process() -> None:
    if hasattr(os, "process_cpu_count"):
        assert available_cores() == os.process_cpu_count()
    elif hasattr(os, "sched_getaffinity"):
        assert available_cores() == len(os.sched_getaffinity(0))
    assert capped_workers(500) == available_cores()
    assert capped_workers(1) == 1


def test_the_pool_never_has_more_processes_than_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    import concurrent.futures

    made: list[int] = []

    class Refused(Exception):
        pass

    def pool(max_workers: int, **kw: Any) -> None:
        made.append(max_workers)
        raise Refused

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", pool)
    tasks = [Task(str(i), "", Path(".")) for i in range(600)]
    with pytest.raises(Refused):
        execute_pool(tasks, 500, lambda task, outcome: None)
    assert made == [available_cores()]


def _captured(monkeypatch: pytest.MonkeyPatch, name: str) -> list[Any]:
    """Replace the library call ``bhadyn.studies.<name>`` by one that records its
    ``workers`` and stops the command (a bad-input error, exit 2)."""
    seen: list[Any] = []

    def call(*args: Any, **kw: Any) -> None:
        seen.append(kw["workers"])
        raise StudyError("stopped by the test")

    monkeypatch.setattr(studies, name, call)
    return seen


@pytest.mark.parametrize(
    ("command", "call"),
    [
        (["study", "rpm"], "run_studies"),
        (["map"], "run_state_map"),
        (["calibrate", "li2020-model", "--fit", "wellbore.friction=0:1"], "calibrate"),
    ],
    ids=["study", "map", "calibrate"],
)
def test_workers_are_capped_at_the_cores_with_a_warning(
    monkeypatch: pytest.MonkeyPatch,
    runner: CliRunner,
    tmp_path: Path,
    command: list[str],
    call: str,
) -> None:
    seen = _captured(monkeypatch, call)
    res = invoke(
        runner, *command, "--workers", "500", "--out", str(tmp_path / "out"), "--quiet", code=2
    )
    assert seen == [available_cores()]
    err = " ".join(res.stderr.split())
    assert "warning: --workers 500" in err and f"running {available_cores()} worker" in err
    # within the cores: taken as given, no warning
    seen.clear()
    res = invoke(runner, *command, "--workers", "1", "--out", str(tmp_path / "o1"), code=2)
    assert seen == [1] and "warning" not in res.stderr


# ----- study files --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ['name = "x"\n[set]\n"operation.rpm" = 200\n', "", '[axes]\n"operation.rpm" = [100, 200]\n'],
    ids=["top-level keys", "empty", "axes only"],
)
def test_a_study_file_without_a_study_table_exits_2(
    runner: CliRunner, tmp_path: Path, text: str
) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(text)
    res = invoke(runner, "study", str(path), "--out", str(tmp_path / "out"), code=2)
    err = " ".join(res.stderr.split())
    assert str(path) in err.replace(" ", "") or str(path) in err
    assert "no [study] table" in err and "[study.axes]" in err
    assert not (tmp_path / "out").exists()  # nothing ran


def test_a_study_position_off_the_string_exits_2(runner: CliRunner, tmp_path: Path) -> None:
    path = tmp_path / "far.toml"
    path.write_text('[study]\nposition = 7.0\n[study.axes]\n"operation.rpm" = [100, 200]\n')
    res = invoke(runner, "study", str(path), "--out", str(tmp_path / "out"), code=2)
    err = " ".join(res.stderr.split())
    assert "study.position = 7 m" in err and "allowed: 0 to 2 m" in err


def test_plan_cases_checks_the_position_against_each_string() -> None:
    grid = (("operation.rpm", (100,)),)
    plan_cases(Study(name="top", axes=grid, position=2.0))  # the top end is on the string
    with pytest.raises(StudyError, match=r"study.position = 2.5 m .* allowed: 0 to 2 m"):
        plan_cases(Study(name="far", axes=grid, position=2.5))
    # on a shorter string (1.5 m) the default 1 m is fine and 1.8 m is not
    short = {"bha.sections.1.length": 1.5 - 0.05}
    base = plan_cases(Study(name="s", axes=grid), overrides=short)[0].model
    with pytest.raises(StudyError, match=f"0 to {base.length:g} m"):
        plan_cases(Study(name="s", axes=grid, position=1.8), overrides=short)


# ----- calibrate's default model ------------------------------------------------------------


def test_calibrate_defaults_to_the_default_model(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, runner: CliRunner
) -> None:
    target = tmp_path / "no-base.csv"
    target.write_text("position,x_range_mm,y_range_mm\n1.0,0.8,0.3\n")
    sources: list[Any] = []
    real = calibration.raw_model

    def raw(source: Any) -> Any:
        sources.append(source)
        raise ModelError([("", source, "stopped by the test")])

    monkeypatch.setattr(calibration, "raw_model", raw)
    with pytest.raises(studies.CalibrationError):
        studies.calibrate(target, ["wellbore.friction=0:1"], tmp_path / "out")
    assert sources == [DEFAULT_MODEL] and DEFAULT_MODEL == "li2020-model"
    monkeypatch.setattr(calibration, "raw_model", real)
    text = " ".join(invoke(runner, "calibrate", "--help").stdout.replace("│", " ").split())
    assert f"else {DEFAULT_MODEL}, the default of every command" in text
