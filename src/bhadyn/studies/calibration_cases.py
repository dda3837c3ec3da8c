"""The cases of a calibration and their residuals.

Each (parameter point × target row) is a case: the base model with the point's values and
the row's overrides, with the row's measuring position added where the model lacks it. The
cases run through the study runner (:func:`bhadyn.studies.runner.run_groups`) as
summary-only folders ``OUT/cases/<sha>/`` keyed by the SHA-256 of the resolved model, so an
interrupted calibration resumes where it stopped and repeated points cost nothing. A
residual is the relative error ``(computed − target) / target`` of a row's X or Y range
(peak-to-peak, mm) in the row's window.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.analysis.classify import state_miss
from bhadyn.model import BHAModel, ModelError, apply_overrides, model_from_dict
from bhadyn.studies.calibration_target import CalibrationError, FitParameter, Target, TargetRow
from bhadyn.studies.definition import Study
from bhadyn.studies.executors import DaskClient
from bhadyn.studies.job import SUMMARY
from bhadyn.studies.plan import Case, model_digest
from bhadyn.studies.results import StudyEvent
from bhadyn.studies.runner import Member, run_groups
from bhadyn.studies.store import read_json

__all__ = [
    "INVALID_RESIDUAL",
    "Evaluator",
    "Invalid",
    "Point",
    "computed_at",
    "residuals",
]

#: A point of the fit: one scaled coordinate ∈ [0, 1] per fitted parameter.
Point = Sequence[float] | NDArray[np.float64]

#: The study name that the case records (``case.json``) of a calibration carry.
_CALIBRATION = Study("calibration")


class Evaluator:
    """Runs batches of (parameter point × target row) cases into ``out/cases/``, cached by
    model digest; ``runs`` counts the cases actually run. A :data:`Point` holds one scaled
    coordinate ∈ [0, 1] per parameter (:meth:`FitParameter.value`)."""

    def __init__(
        self,
        target: Target,
        base: Mapping[str, Any],
        params: Sequence[FitParameter],
        out: Path,
        workers: int | None,
        client: DaskClient | None,
        callback: Callable[[StudyEvent], None] | None,
    ):
        self.target, self.base, self.params = target, base, params
        self.out, self.workers, self.client, self.callback = out, workers, client, callback
        self.runs = 0

    def model(self, u: Point, row: TargetRow | None = None) -> BHAModel:
        """The resolved model at the point ``u`` for ``row`` (None: without row overrides)."""
        values = {p.path: p.value(float(x)) for p, x in zip(self.params, u, strict=True)}
        raw = apply_overrides(self.base, dict(row.set) if row is not None else {})
        raw = apply_overrides(raw, values)
        # the measuring position of the row must be one of the model's
        if row is not None:
            positions = list(model_from_dict(raw).numerics.measuring_positions)
            if not any(abs(p - row.position) < 1e-9 for p in positions):
                raw = apply_overrides(
                    raw, {"numerics.measuring_positions": [*positions, row.position]}
                )
        return model_from_dict(raw)

    def summaries(self, points: Sequence[Point]) -> list[list[dict[str, Any]]]:
        """The summary of each row at each point (run what is not cached)."""
        groups: dict[str, list[Member]] = {}
        where: list[list[Path | Invalid]] = []
        for u in points:
            dirs: list[Path | Invalid] = []
            for i, row in enumerate(self.target.rows):
                try:
                    m = self.model(u, row)
                except ModelError as exc:
                    # a point the model forbids (a bow that no longer fits, say): no run
                    dirs.append(Invalid(str(exc)))
                    continue
                digest = model_digest(m)
                d = self.out / "cases" / digest[:20]
                if digest not in groups:
                    groups[digest] = [
                        (_CALIBRATION, Case(f"row{i}", tuple(row.set.items()), m, digest), d)
                    ]
                dirs.append(d)
            where.append(dirs)
        how, errors = run_groups(groups, self.workers, self.client, False, self.callback, True)
        self.runs += sum(1 for v in how.values() if v == "run")
        out = []
        for entries in where:
            sums = []
            for entry in entries:
                if isinstance(entry, Invalid):
                    sums.append({"status": "INVALID", "message": entry.message})
                    continue
                if entry in errors:
                    raise CalibrationError(f"a calibration case failed ({entry}): {errors[entry]}")
                sums.append(read_json(entry / SUMMARY) or {})
            out.append(sums)
        return out


@dataclass(frozen=True)
class Invalid:
    """A (point, row) whose model is invalid: it is not run and gets the penalty residual."""

    message: str


#: Relative residual given to every row of a point whose model is invalid (a wall that the
#: trust region steps back from).
INVALID_RESIDUAL = 10.0


def computed_at(summary: Mapping[str, Any], row: TargetRow, window: str) -> dict[str, Any]:
    """X, Y (mm), state and the classifier's measures at the row's position in ``window`` of
    a case summary."""
    if summary.get("status") != "SUCCESS":
        raise CalibrationError(
            f"a calibration case did not complete: {summary.get('message', 'no summary')}"
        )
    pos = min(summary["positions"], key=lambda p: abs(p["s_m"] - row.position))
    block = pos if window == "steady" else pos.get("whole_run", {})
    return {
        "x_range_mm": block.get("x_range_mm"),
        "y_range_mm": block.get("y_range_mm"),
        "state": block.get("state"),
        "measures": block.get("measures", {}),
    }


def residuals(
    summaries: Sequence[Mapping[str, Any]],
    target: Target,
    state_weight: float = 0.0,
    state_margin: float = 0.0,
) -> NDArray[np.float64]:
    """The residuals of one point from its case ``summaries``: first the relative errors of X
    and Y, row by row (:data:`INVALID_RESIDUAL` for both of a row whose model is invalid);
    then, if ``state_weight`` > 0, one per row that names a state: ``state_weight`` times
    :func:`bhadyn.analysis.classify.state_miss` of the row's window, asked with
    ``state_margin`` (0 when the state is the one named, and holds by that margin)."""
    res: list[float] = []
    states: list[float] = []
    for row, summary in zip(target.rows, summaries, strict=True):
        named = state_weight > 0.0 and row.state not in (None, "irregular")
        if summary.get("status") == "INVALID":
            res.extend([INVALID_RESIDUAL, INVALID_RESIDUAL])
            if named:
                states.append(state_weight * INVALID_RESIDUAL)
            continue
        c = computed_at(summary, row, row.window)
        for key in ("x_range_mm", "y_range_mm"):
            value = c[key]
            if value is None or not math.isfinite(float(value)):
                raise CalibrationError(f"no {key} at s = {row.position} m in a calibration case")
            res.append((float(value) - getattr(row, key)) / getattr(row, key))
        if named:
            if state_margin == 0.0 and c["state"] == row.state:
                miss = 0.0  # the verdict itself (its measures lost an infinite ratio to JSON)
            else:
                miss = state_miss(c["measures"], str(row.state), margin=state_margin)
            states.append(state_weight * miss)
    return np.asarray(res + states)
