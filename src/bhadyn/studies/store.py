"""The case folders of a study on disk: what makes a case finished, its ``case.json``
record, and emptying, linking and copying folders.

Resume: a case is finished when ``DIR/cases/<id>/case.json`` records the SHA-256 of the
case's resolved model (:func:`bhadyn.studies.plan.model_digest`) and ``summary.json`` and
``result.nc`` are there (a summary-only case of a calibration needs no ``result.nc``). A
folder written by ``bhadyn run --out`` (no ``case.json``) is trusted through its
``model.toml``. Case files are never modified in place: a rerun deletes its folder first.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Any

from bhadyn.studies.job import RESULT, SUMMARY
from bhadyn.studies.plan import Case
from bhadyn.version import __version__

__all__ = [
    "CASE_FILE",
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


def is_finished(directory: Path, digest: str, light: bool = False) -> bool:
    """Whether ``directory`` holds a finished run of the model with ``digest`` (``light``:
    a summary-only run, without result.nc)."""
    if not (directory / SUMMARY).is_file():
        return False
    if not light and not (directory / RESULT).is_file():
        return False
    info = read_json(directory / CASE_FILE)
    if isinstance(info, dict):
        return info.get("model_sha256") == digest and not info.get("error")
    # A folder written by `bhadyn run --out` (no case.json): trust its model.toml, which
    # run_job writes first, only together with the summary it writes after the result.
    model_file = directory / "model.toml"
    if model_file.is_file():
        return hashlib.sha256(model_file.read_bytes()).hexdigest() == digest
    return False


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
    directory.mkdir(parents=True, exist_ok=True)
    (directory / CASE_FILE).write_text(json.dumps(info, indent=2, default=str) + "\n")


def fresh_dir(directory: Path) -> None:
    """Empty a case folder before a (re)run, so no stale file survives."""
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)


def link_or_copy(source: Path, target: Path) -> None:
    """Hard-link a finished case's file (result.nc is tens of MB), else copy it. Safe because
    case files are never modified in place: a rerun deletes its folder first."""
    try:
        os.link(source, target)
    except OSError:
        shutil.copy2(source, target)
