"""What a study call reports and returns: progress events, the cases after the call, and
each study's folder, rows and files.

Ranges in the rows are peak-to-peak in mm as in ``summary.json``; everything else SI except
``operation.rpm`` (r/min).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bhadyn.studies.definition import Study
from bhadyn.studies.job import RESULT
from bhadyn.studies.plan import Case

__all__ = ["CaseResult", "StudyEvent", "StudyFailedError", "StudyResult"]


@dataclass(frozen=True)
class StudyEvent:
    """Progress of a study call.

    ``kind`` is ``"planned"`` (once: ``total`` cases to run, ``skipped`` already finished),
    ``"finished"`` or ``"failed"`` (one case: ``case``, and ``done`` of ``total`` so far).
    """

    kind: str
    total: int
    done: int = 0
    skipped: int = 0
    case: str = ""
    message: str = ""


@dataclass(frozen=True)
class CaseResult:
    """A case after a study call: where it is, its summary, and how it got there.

    ``how`` is ``"run"``, ``"skipped"`` (already finished in DIR), ``"copied"`` (same model as
    a case of another study of the call) or ``"error"`` (``error`` says why).
    """

    case: Case
    directory: Path
    summary: dict[str, Any] | None
    how: str
    error: str | None = None

    @property
    def result_file(self) -> Path:
        """The case's ``result.nc`` (there unless the case failed or is summary-only)."""
        return self.directory / RESULT

    @property
    def ok(self) -> bool:
        """True when the case has a summary of a successful simulation."""
        return self.summary is not None and self.summary.get("status") == "SUCCESS"


@dataclass(frozen=True)
class StudyResult:
    """A study after a call: its folder, cases, table rows and the files written."""

    study: Study
    directory: Path
    cases: tuple[CaseResult, ...]
    rows: tuple[dict[str, Any], ...]
    files: tuple[Path, ...]

    @property
    def failed(self) -> tuple[CaseResult, ...]:
        """Cases without a successful simulation."""
        return tuple(c for c in self.cases if not c.ok)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (rows as in summary.csv)."""
        return {
            "study": self.study.name,
            "directory": str(self.directory),
            "cases": [
                {
                    "id": c.case.id,
                    "how": c.how,
                    "status": (c.summary or {}).get("status"),
                    "error": c.error,
                }
                for c in self.cases
            ],
            "rows": list(self.rows),
            "files": [str(f) for f in self.files],
        }


class StudyFailedError(RuntimeError):
    """A study call that produced nothing to trust: every case failed, or the process pool
    broke (a worker process died or could not start), so that cases were never run.

    Raised after the study folders are written (their failed cases recorded, the finished
    ones kept for a resume); ``results`` holds the :class:`StudyResult` of each study as
    :func:`bhadyn.studies.run_studies` would have returned it.
    """

    def __init__(self, message: str, results: list[StudyResult]):
        super().__init__(message)
        self.results = results
