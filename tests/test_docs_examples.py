"""Every shell and Python example of README.md and docs/*.md runs as written.

The fenced ```bash and ```python blocks are read from the files; each command of a bash
block (continuation lines joined) and each whole Python block is one test. A command runs in
``bash`` and a Python block as a script (``python example.py``, as a reader would paste it
into a file), each in a fresh folder that holds copies of the repository's ``examples/``,
``docs/``, ``scripts/`` and ``tests/golden/`` (so that relative paths work as in a checkout
and nothing the example writes, ``--out docs/studies/...`` included, reaches the
repository), with the installed ``bhadyn`` and ``python`` first on the PATH. An example
passes when it exits 0.

What the test changes, and nothing else:

- the scheduler address of a Dask example (``tcp://HOST:8786``, ``tcp://10.0.0.5:8786``) is
  replaced by that of a real local cluster (``dask scheduler`` and two ``dask worker``
  processes on loopback, :func:`conftest.start_dask_processes`);
- the examples in :data:`SHORT_FORM` get the extra arguments given there (the script's own
  short form), because as written they run for minutes;
- an example in :data:`NEEDS` first runs the example it builds on (a report of a map folder
  needs the map), and the motion-state example gets the sensor file it reads
  (:func:`_sensor_csv`, standing in for the reader's measurement).

Install lines and the lines that start a cluster are exempt (:data:`EXEMPT`, with the reason).
The full-form studies and maps, the cluster's examples and the two heaviest short ones are
marked slow (:data:`SLOW`); every README example runs in the default suite (about a minute
of the default part's two to three minutes on two cores).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import pytest

T = TypeVar("T")

ROOT = Path(__file__).resolve().parents[1]
FILES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: Folders of the checkout copied into each example's folder (read as relative paths).
INPUTS = ("examples", "docs", "scripts", "tests/golden")
#: Seconds an example may run before it fails.
TIMEOUT = 480

#: Examples that are not run: (file, a piece of the command) -> why.
EXEMPT = {
    ("README.md", "pip install . && bhadyn run"): "installs the package (bhadyn run: below)",
    ("README.md", 'pip install ".[test]"'): "installs the package and runs this test suite",
    ("docs/studies.md", 'pip install "bhadyn[distributed]"'): "installs the package",
    ("docs/studies.md", "dask scheduler"): "starts a cluster: a local one stands in",
    ("docs/studies.md", "dask worker tcp://HOST:8786"): "starts a cluster: a local one stands in",
    ("docs/calibration.md", "bhadyn calibrate TARGET --fit PATH=LO:HI"): (
        "the command's synopsis, with placeholders"
    ),
}

#: Examples that run in the slow suite only: full-form studies and maps (tens of runs), the
#: cluster's, the two heaviest short ones (on 2 cores shared with other work: 70 s for
#: ``study all --short``, 35 s for the map and its report) and one that repeats others.
SLOW = {
    ("docs/studies.md", "bhadyn study all --short"),  # 10 short runs and 4 studies' files
    ("docs/reports.md", "bhadyn report bhadyn-map"),  # a short map first
    # the full position run of docs/studies.md again, with a report as `run --report` has
    ("docs/reports.md", "bhadyn study positions --report"),
    ("docs/studies.md", "bhadyn study rpm "),  # 4 full runs
    ("docs/studies.md", "bhadyn study wob "),  # 4 full runs
    ("docs/studies.md", "bhadyn study friction "),  # 4 full runs
    ("docs/studies.md", "bhadyn study all --out study/ "),  # 10 full runs
    ("docs/studies.md", "bhadyn study examples/study_custom.toml"),  # 6 full runs
    ("docs/studies.md", "bhadyn study all --scheduler"),  # 10 full runs, on the cluster
    ("docs/studies.md", 'scheduler="tcp://10.0.0.5:8786"'),  # the same, from Python
    ("docs/studies.md", "--model li2020-model --out docs/studies/li2020-model"),
    ("docs/studies.md", "--model li2020-rig   --out docs/studies/li2020-rig"),
    ("docs/reports.md", "bhadyn study all --out study --report"),
    ("docs/reports.md", "bhadyn map      "),  # 48 cells
    ("docs/reports.md", "bhadyn map --position 0.1"),  # 48 cells
    ("docs/reports.md", "bhadyn map li2020-rig"),  # 52 cells
    ("docs/transient_verification.md", "convergence_table.py  "),
    ("docs/transient_verification.md", "convergence_table.py --revolutions 10"),
}

#: Examples run in a short form: the arguments appended (argparse takes the last).
SHORT_FORM = {
    # 15 runs of 30 (10) revolutions: minutes; the script's own short form
    ("docs/transient_verification.md", "convergence_table.py  "): " --revolutions 3 --jobs 1",
    ("docs/transient_verification.md", "convergence_table.py --revolutions 10"): (
        " --revolutions 3 --jobs 1"
    ),
}

#: Examples that build on another, which runs first in the same folder.
NEEDS = {
    ("docs/reports.md", "bhadyn report bhadyn-map"): (
        "docs/reports.md",
        "bhadyn map --x operation.rpm=100,300,500",
    ),
}

#: The scheduler addresses of the Dask examples, replaced by the local cluster's.
SCHEDULERS = ("tcp://HOST:8786", "tcp://10.0.0.5:8786")


@dataclass(frozen=True)
class Example:
    """One command of a bash block, or one Python block, of a documentation file."""

    file: str
    line: int
    lang: str
    code: str

    @property
    def id(self) -> str:
        return f"{self.file}:{self.line}"

    def matches(self, key: tuple[str, str]) -> bool:
        return self.file == key[0] and key[1] in self.code


def _examples() -> list[Example]:
    found = []
    fence = re.compile(r"^```(bash|python)[^\n]*\n(.*?)^```", re.S | re.M)
    for path in FILES:
        text = path.read_text()
        name = str(path.relative_to(ROOT))
        for m in fence.finditer(text):
            first = text[: m.start()].count("\n") + 2  # the block's first line
            if m.group(1) == "python":
                found.append(Example(name, first, "python", m.group(2)))
                continue
            lines = m.group(2).splitlines()
            i = 0
            while i < len(lines):
                start, command = i, lines[i]
                while command.endswith("\\") and i + 1 < len(lines):
                    i += 1
                    command += "\n" + lines[i]  # bash joins the lines itself
                i += 1
                if command.strip() and not command.lstrip().startswith("#"):
                    found.append(Example(name, first + start, "bash", command))
    return found


EXAMPLES = _examples()


def _lookup(example: Example, table: dict[tuple[str, str], T]) -> T | None:
    """The value of the first key of ``table`` that names ``example``, or None."""
    return next((v for k, v in table.items() if example.matches(k)), None)


def _one(key: tuple[str, str]) -> Example:
    (example,) = [e for e in EXAMPLES if e.matches(key)]
    return example


def _params() -> list[object]:
    params = []
    for e in EXAMPLES:
        if _lookup(e, EXEMPT) is not None:
            continue
        slow = any(e.matches(k) for k in SLOW)
        params.append(pytest.param(e, id=e.id, marks=[pytest.mark.slow] if slow else []))
    return params


def _sensor_csv(path: Path) -> None:
    """A sensor file as the motion-state example reads it: a circular arc swing of ±0.35 mm
    on the low side of a 1.5 mm clearance at 100 r/min, 10 s at 500 Hz, in mm."""
    f = 100 / 60  # Hz
    rows = ["t_s,x_mm,y_mm"]
    for i in range(5000):
        t = i / 500
        phi = 0.25 * math.sin(2 * math.pi * f * t)  # rad along the wall from the bottom
        rows.append(f"{t:.4f},{1.45 * math.sin(phi):.6f},{-1.45 * math.cos(phi):.6f}")
    path.write_text("\n".join(rows) + "\n")


def _run(example: Example, folder: Path, request: pytest.FixtureRequest) -> None:
    code = example.code
    extra = _lookup(example, SHORT_FORM)
    if extra is not None:  # the arguments go before the line's comment
        command, hash_, comment = code.partition(" #")
        code = command.rstrip() + extra + hash_ + comment
    if any(address in code for address in SCHEDULERS):
        cluster = request.getfixturevalue("dask_processes_shared")
        for address in SCHEDULERS:
            code = code.replace(address, cluster.address)
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
        "MPLBACKEND": "Agg",
        "OPENBLAS_NUM_THREADS": "1",
    }
    if example.lang == "python":
        (folder / "example.py").write_text(code)
        argv = [sys.executable, "example.py"]
    else:
        argv = ["bash", "-c", code]
    try:
        proc = subprocess.run(
            argv, cwd=folder, env=env, capture_output=True, text=True, timeout=TIMEOUT
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"{example.id}: still running after {TIMEOUT} s:\n{code}")
    assert proc.returncode == 0, (
        f"{example.id} exits {proc.returncode}:\n{code}\n--- stdout\n{proc.stdout[-3000:]}"
        f"\n--- stderr\n{proc.stderr[-3000:]}"
    )


@pytest.mark.parametrize("example", _params())
def test_example_runs_as_written(
    example: Example, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    for name in INPUTS:
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("*.nc"))
    _sensor_csv(tmp_path / "sensor_0.3m.csv")
    need = _lookup(example, NEEDS)
    if need is not None:
        _run(_one(need), tmp_path, request)
    _run(example, tmp_path, request)


def test_every_listed_example_exists_once() -> None:
    """The lists above name examples that are there, each once (a doc edit that drops or
    doubles one must update them)."""
    keys = [*EXEMPT, *SLOW, *SHORT_FORM, *NEEDS, *NEEDS.values()]
    for key in keys:
        assert len([e for e in EXAMPLES if e.matches(key)]) == 1, key
    assert not any(e.file == "README.md" and any(e.matches(k) for k in SLOW) for e in EXAMPLES)


def test_the_docs_have_examples_of_both_kinds() -> None:
    """The extraction finds the README's examples (a broken pattern would pass vacuously)."""
    readme = [e for e in EXAMPLES if e.file == "README.md"]
    assert {e.lang for e in readme} == {"bash", "python"}
    assert len(readme) >= 12


def test_the_readme_bend_fits_with_or_without_the_models_bows() -> None:
    """The README's bend replaces the list of bows, so it runs on the default model whatever
    bows it ships with, none included: one bend at 0.8 m, inside the clearance."""
    import shlex

    from bhadyn.model import load_model, parse_override

    (example,) = [e for e in EXAMPLES if e.file == "README.md" and "shape=\"bend\"" in e.code]
    words = shlex.split(example.code, comments=True)
    sets = dict(parse_override(words[i + 1]) for i, w in enumerate(words) if w == "--set")
    for base in ({}, {"bows": []}):  # the default as shipped, and a straight one
        model = load_model(load_model(None, base), sets)  # validated: it fits in the hole
        (bow,) = model.bows
        assert (bow.shape, bow.position) == ("bend", 0.8)
