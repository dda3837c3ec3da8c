"""A study's report: the ``summary.csv`` table, ``study.json``, the study figures and, for
the position study, the table beside the published reference.

Outputs of a study folder ``DIR``: ``DIR/summary.csv`` (one row per case and measuring
position), ``DIR/study.json`` (definition and cases), ``DIR/<study>_trajectories.png``,
``DIR/<study>_ranges.png`` and for a study without axes (the position study)
``DIR/positions_vs_reference.md``. Ranges are peak-to-peak in mm as in ``summary.json``;
everything else SI except ``operation.rpm`` (r/min).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bhadyn.analysis import steady_start
from bhadyn.io import atomic_path, save_figure, write_text
from bhadyn.model import REFERENCE_SOURCES, BHAModel, ReferencePoint, reference_for, reference_table
from bhadyn.plot import plot_study_ranges, plot_study_trajectories, value_label
from bhadyn.studies.definition import Study
from bhadyn.studies.plan import resolved_value
from bhadyn.studies.report_data import run_length
from bhadyn.studies.results import CaseResult, StudyResult
from bhadyn.version import __version__

__all__ = [
    "CSV_METRICS",
    "CSV_SOURCES",
    "finish_study",
    "position_reference_markdown",
    "position_reference_rows",
    "summary_rows",
    "write_summary_csv",
]

#: Per-position metrics in ``summary.csv``, named as in ``summary.json``: over the steady
#: window (``whirl_*`` are the keys of its ``whirl`` table), then the whole run's ranges
#: (``*_whole_mm``: its ``whole_run`` table, from rest at t = 0) and the steady window's
#: bounds (``steady_start_s``, ``steady_end_s``: its ``window.steady``). See
#: :data:`CSV_SOURCES`.
CSV_METRICS = (
    "x_range_mm",
    "y_range_mm",
    "x_range_whole_mm",
    "y_range_whole_mm",
    "x_mean_mm",
    "y_mean_mm",
    "contact_fraction",
    "mean_angle_deg",
    "whirl_frequency_hz",
    "whirl_direction",
    "whirl_forward_backward_ratio",
    "state",
    "state_whole",
    "steady_start_s",
    "steady_end_s",
)

#: Where the columns of :data:`CSV_METRICS` that are not a position's own top-level key come
#: from: ``(table, key)`` with table ``"whirl"`` or ``"whole_run"`` (of the position) or
#: ``"window.steady"`` (of the summary).
CSV_SOURCES: dict[str, tuple[str, str]] = {
    "whirl_frequency_hz": ("whirl", "frequency_hz"),
    "whirl_direction": ("whirl", "direction"),
    "whirl_forward_backward_ratio": ("whirl", "forward_backward_ratio"),
    "x_range_whole_mm": ("whole_run", "x_range_mm"),
    "y_range_whole_mm": ("whole_run", "y_range_mm"),
    "state_whole": ("whole_run", "state"),
    "steady_start_s": ("window.steady", "start_s"),
    "steady_end_s": ("window.steady", "end_s"),
}


def summary_rows(study: Study, cases: Sequence[CaseResult]) -> list[dict[str, Any]]:
    """summary.csv rows: one per case and measuring position, with the case's swept values
    as resolved (SI) and the columns of :data:`CSV_METRICS` (None where a case has none)."""
    rows = []
    for cr in cases:
        base: dict[str, Any] = {"case": cr.case.id}
        for path, raw in cr.case.values:
            base[path] = resolved_value(cr.case.model, path, raw)
        summary = cr.summary or {}
        positions = summary.get("positions") or [
            {"s_m": float(s)} for s in cr.case.model.numerics.measuring_positions
        ]
        steady = dict((summary.get("window") or {}).get("steady") or {})
        if "start_s" not in steady and summary.get("transient_discarded_s") is not None:
            steady["start_s"] = summary["transient_discarded_s"]  # an older summary.json
        for p in positions:
            row = dict(base)
            row["s_m"] = p.get("s_m")
            tables = {
                "whirl": p.get("whirl") or {},
                "whole_run": p.get("whole_run") or {},
                "window.steady": steady,
            }
            for key in CSV_METRICS:
                if key in CSV_SOURCES:
                    table, name = CSV_SOURCES[key]
                    row[key] = tables[table].get(name)
                else:
                    row[key] = p.get(key)
            row["status"] = summary.get("status") or "ERROR"
            rows.append(row)
    return rows


def write_summary_csv(path: Path, study: Study, rows: Sequence[dict[str, Any]]) -> None:
    """Write ``rows`` (:func:`summary_rows`) as ``summary.csv``: the case, the swept paths,
    ``s_m``, :data:`CSV_METRICS` and the status; None becomes an empty cell."""
    columns = ["case", *study.axis_paths, "s_m", *CSV_METRICS, "status"]
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({c: ("" if row.get(c) is None else _cell(row.get(c))) for c in columns})


def _cell(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return " ".join(value_label(v) for v in value)
    return value


def finish_study(
    study: Study, sdir: Path, cases: tuple[CaseResult, ...], *, figures: bool
) -> StudyResult:
    """Write the study's files into ``sdir`` from its finished ``cases`` (the figures only
    if ``figures`` and some case has a summary); return the :class:`StudyResult`."""
    sdir.mkdir(parents=True, exist_ok=True)
    rows = summary_rows(study, cases)
    files = [sdir / "summary.csv", sdir / "study.json"]
    write_summary_csv(files[0], study, rows)
    description = {
        "study": study.name,
        "title": study.title,
        "base": None if study.base is None else str(study.base),
        "set": dict(study.set),
        "axes": {path: list(values) for path, values in study.axes},
        "short": study.short,
        "position_m": study.position,
        "bhadyn_version": __version__,
        "cases": [
            {
                "id": c.case.id,
                "values": dict(c.case.values),
                "model_sha256": c.case.digest,
                "how": c.how,
                "status": (c.summary or {}).get("status"),
                "error": c.error,
            }
            for c in cases
        ],
    }
    write_text(files[1], json.dumps(description, indent=2, default=str) + "\n")
    if figures and any(c.summary is not None for c in cases):
        traj = sdir / f"{study.name}_trajectories.png"
        save_figure(plot_study_trajectories(study, cases), traj, 120)
        ranges = sdir / f"{study.name}_ranges.png"
        save_figure(plot_study_ranges(study, rows, cases[0].case.model), ranges, 120)
        files += [traj, ranges]
    if not study.axes:
        ref_rows = position_reference_rows(rows, reference_for(cases[0].case.model)[1])
        if ref_rows:
            md = sdir / "positions_vs_reference.md"
            reached = (cases[0].summary or {}).get("time_reached_s")
            write_text(
                md, position_reference_markdown(ref_rows, cases[0].case.model, reached)
            )
            files.append(md)
    return StudyResult(study, sdir, cases, tuple(rows), tuple(files))


def position_reference_rows(
    rows: Sequence[dict[str, Any]], reference: Sequence[ReferencePoint] | None = None
) -> list[dict[str, Any]]:
    """Computed rows (of :func:`summary_rows`) at the positions (m from the bit) of a
    reference table (default :func:`bhadyn.model.reference_table`, the study's numerical
    table), beside the reference ranges (mm) and states.

    Keys: ``s_m``, ``x_mm``, ``x_ref_mm``, ``y_mm``, ``y_ref_mm``, ``state``, ``state_ref``
    (computed values None where the case has no such position).
    """
    out = []
    for ref in reference_table() if reference is None else reference:
        match = next(
            (r for r in rows if r.get("s_m") is not None and abs(r["s_m"] - ref.s_m) < 1e-9),
            None,
        )
        if match is None and not rows:
            continue
        match = match or {}
        out.append(
            {
                "s_m": ref.s_m,
                "x_mm": match.get("x_range_mm"),
                "x_ref_mm": ref.x_range_mm,
                "y_mm": match.get("y_range_mm"),
                "y_ref_mm": ref.y_range_mm,
                "state": match.get("state"),
                "state_ref": ref.state,
            }
        )
    return out


def _num(value: Any, fmt: str = ".2f") -> str:
    return "—" if value is None else format(value, fmt)


def position_reference_markdown(
    rows: Sequence[dict[str, Any]], model: BHAModel, duration_s: float | None = None
) -> str:
    """The position study beside its reference table (:func:`bhadyn.model.reference_for` of
    ``model``), as Markdown: ranges in mm, their ratios, and the states; ``duration_s`` is
    the simulated time the run reached (s; None: the model's)."""
    m = model
    lines = [
        "# Measuring-position study beside the reference (Li et al. 2020; docs/model.md)",
        "",
        f"Computed by bhadyn {__version__}: model `{m.name}`, {m.operation.rpm:g} r/min, "
        f"WOB {m.operation.wob:g} N, μ {m.wellbore.friction:g}, {m.n_elements} elements, "
        f"{run_length(m, duration_s)} ({value_label(m.window.transient_revolutions)} "
        f"discarded), {m.solver.step_rule()}.",
        f"Reference: {REFERENCE_SOURCES[reference_for(m)[0]]}, Li, Huang, Ni, Yu, Jiang, "
        "Energies 2020, 13, 925. Lateral displacement = peak-to-peak range over the steady "
        "window, from "
        f"t = {steady_start(m):.4g} s (the ramp plus the discarded revolutions) to the end of "
        "the run, mm; `summary.csv` also has the whole run from rest (`*_whole_mm`).",
        "",
        "| position from bit (m) | X computed | X reference | X ratio | Y computed | "
        "Y reference | Y ratio | state computed | state named |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        xr = r["x_mm"] / r["x_ref_mm"] if r["x_mm"] is not None else None
        yr = r["y_mm"] / r["y_ref_mm"] if r["y_mm"] is not None else None
        lines.append(
            f"| {r['s_m']:g} | {_num(r['x_mm'], '.3f')} | {r['x_ref_mm']:.2f} | {_num(xr)} | "
            f"{_num(r['y_mm'], '.3f')} | {r['y_ref_mm']:.2f} | {_num(yr)} | "
            f"{r['state'] or '—'} | {r['state_ref'] or '—'} |"
        )
    return "\n".join(lines) + "\n"
