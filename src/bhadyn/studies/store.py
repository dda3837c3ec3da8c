"""The case folders of a study on disk: what makes a case finished, its ``case.json``
record, and emptying, linking and copying folders.

Resume: a case is finished when it is verified, not merely present: ``case.json`` (or, in
a folder written by ``bhadyn run --out``, ``model.toml``) records the SHA-256 of the case's
resolved model (:func:`bhadyn.studies.plan.model_digest`) and no error; ``summary.json``
reads back, with status SUCCESS and the run's end reached; and ``result.nc`` opens, every
array in it reads back (checksums), it holds the same model and it reached the end
(:func:`bhadyn.io.result_problem`; a summary-only case of a calibration has no ``result.nc``).
A case that fails any check is run again. Case files are written atomically and never
modified in place: a rerun deletes its folder first.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Any

from bhadyn.io import atomic_path, is_internal, result_problem, write_text
from bhadyn.studies.job import RESULT, SUMMARY, is_complete
from bhadyn.studies.plan import Case
from bhadyn.version import __version__

__all__ = [
    "CASE_FILE",
    "case_problem",
    "fresh_dir",
    "is_finished",
    "link_or_copy",
    "read_json",
    "write_case_file",
]

#: Completion marker of a case folder (written last, after run_job returned).
CASE_FILE = "case.json"


def read_json(path: Path) -> Any:
    """The JSON value in ``path``, or None if it is missing or unreadable (a case stopped
    while writing)."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def case_problem(
    directory: Path, digest: str, light: bool = False, t_end: float | None = None
) -> str | None:
    """Why ``directory`` does not hold a finished, intact run of the model with ``digest``
    that reached ``t_end`` s (None: any end), or None when it does (``light``: a
    summary-only run, without result.nc)."""
    summary = read_json(directory / SUMMARY)
    if not isinstance(summary, dict):
        return f"{directory / SUMMARY}: missing or unreadable"
    if t_end is not None and not is_complete(summary, t_end):
        return f"{directory / SUMMARY}: the run did not complete ({summary.get('status')})"
    info = read_json(directory / CASE_FILE)
    model_file = directory / "model.toml"
    if isinstance(info, dict):
        if info.get("model_sha256") != digest or info.get("error"):
            return f"{directory / CASE_FILE}: another model, or a failed case"
    elif not model_file.is_file():
        return f"{directory}: neither {CASE_FILE} nor model.toml"
    # A folder written by `bhadyn run --out` has no case.json: its model.toml (written first)
    # names the model; a case folder's must agree with its case.json.
    if model_file.is_file() and hashlib.sha256(model_file.read_bytes()).hexdigest() != digest:
        return f"{model_file}: another model"
    if light:
        return None
    return result_problem(directory / RESULT, digest, t_end)


def is_finished(
    directory: Path, digest: str, light: bool = False, t_end: float | None = None
) -> bool:
    """Whether ``directory`` holds a finished, intact run (see :func:`case_problem`)."""
    return case_problem(directory, digest, light, t_end) is None


def write_case_file(
    directory: Path, case: Case, study: str, summary: dict[str, Any] | None, error: str | None
) -> None:
    """Write ``case.json`` into ``directory``: the case, its study's name, model digest,
    status and wall time (s) from ``summary``, the bhadyn version and the ``error`` if any."""
    info = {
        "id": case.id,
        "study": study,
        "values": dict(case.values),
        "model_sha256": case.digest,
        "status": (summary or {}).get("status"),
        "wall_time_s": (summary or {}).get("wall_time_s"),
        "bhadyn_version": __version__,
        "error": error,
    }
    write_text(directory / CASE_FILE, json.dumps(info, indent=2, default=str) + "\n")


def fresh_dir(directory: Path) -> None:
    """Empty a case folder before a (re)run, so no stale file survives."""
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)


def link_or_copy(source: Path, target: Path) -> None:
    """Hard-link a finished case's file (result.nc may be tens of MB), else copy it. Safe
    because case files are never modified in place: a rerun deletes its folder first. The
    lock and temporary files of :mod:`bhadyn.io.files` are not outputs and are skipped."""
    if is_internal(source):
        return
    try:
        os.link(source, target)
    except OSError:
        with atomic_path(target) as tmp:
            shutil.copy2(source, tmp)
