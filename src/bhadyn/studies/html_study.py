"""The sections of an HTML report on a study folder, a ``study all`` folder, a calibration
folder and a motion-state map folder.

A study folder is read back from its ``study.json`` and case folders into the objects the
runner returns (:class:`~bhadyn.studies.Study`, :class:`~bhadyn.studies.CaseResult`), so
that the tables and figures are the same as after the call. Ranges in mm, positions in m
from the bit, relative errors in per cent.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bhadyn.model import ModelError, load_model, reference_for
from bhadyn.plot import (
    CELL_FAILED,
    CELL_OK,
    calibration_figures,
    state_map_figure,
    study_orbit_figures,
    study_ranges_figure,
    timeseries_figure,
    value_label,
)
from bhadyn.studies.definition import Study
from bhadyn.studies.html_page import (
    Cell,
    Page,
    counted,
    details,
    esc,
    number,
    state_cell,
    table,
)
from bhadyn.studies.html_run import add_model_section, add_run_sections, position_table
from bhadyn.studies.job import SUMMARY
from bhadyn.studies.plan import Case, model_digest
from bhadyn.studies.report import position_reference_rows, summary_rows
from bhadyn.studies.report_data import load_run, position_series
from bhadyn.studies.results import CaseResult
from bhadyn.studies.state_map import MapCell, StateMap, cells_grid
from bhadyn.studies.store import CASE_FILE, read_json

if TYPE_CHECKING:  # pragma: no cover
    from bhadyn.solve import Solution

__all__ = [
    "StudyFolder",
    "add_calibration_sections",
    "add_map_sections",
    "add_study_sections",
    "read_study_folder",
]


@dataclass(frozen=True)
class StudyFolder:
    """A study read back from its folder: the study, its readable cases, and the cases whose
    folder holds no model (failed before the run): ``(id, error)``."""

    study: Study
    cases: tuple[CaseResult, ...]
    broken: tuple[tuple[str, str], ...]


def read_study_folder(directory: Path) -> StudyFolder:
    """Read ``study.json`` and the case folders of a study folder.

    Raises
    ------
    ValueError
        When ``study.json`` is missing or unreadable.
    """
    info = read_json(directory / "study.json")
    if not isinstance(info, dict) or "study" not in info:
        raise ValueError(f"{directory}: no readable study.json")
    axes = tuple((str(p), tuple(v)) for p, v in (info.get("axes") or {}).items())
    study = Study(
        name=str(info["study"]),
        title=str(info.get("title") or info["study"]),
        base=None if info.get("base") is None else Path(info["base"]),
        set=dict(info.get("set") or {}),
        axes=axes,
        short=bool(info.get("short", False)),
        position=float(info.get("position_m", 1.0)),
    )
    cases, broken = [], []
    for c in info.get("cases") or []:
        d = directory / "cases" / str(c["id"])
        try:
            model = load_model(tomllib.loads((d / "model.toml").read_text()))
        except (OSError, ModelError, tomllib.TOMLDecodeError):
            record = read_json(d / CASE_FILE) or {}
            broken.append((str(c["id"]), str(c.get("error") or record.get("error") or "")))
            continue
        values = tuple((p, (c.get("values") or {}).get(p)) for p, _ in axes)
        case = Case(str(c["id"]), values, model, str(c.get("model_sha256") or model_digest(model)))
        summary = read_json(d / SUMMARY)
        cases.append(
            CaseResult(
                case,
                d,
                summary if isinstance(summary, dict) else None,
                str(c.get("how") or ""),
                c.get("error"),
            )
        )
    return StudyFolder(study, tuple(cases), tuple(broken))


def _definition(study: Study, provenance: Mapping[str, Any] | None) -> str:
    rows: list[tuple[str, str]] = [("title", study.title)]
    rows.append(("base model", str(study.base) if study.base else "the built-in rig"))
    if provenance and provenance.get("model"):
        rows.append(("--model", str(provenance["model"])))
    for s in (provenance or {}).get("overrides") or []:
        rows.append(("--set", str(s)))
    for path, value in study.set.items():
        rows.append((f"set {path}", json.dumps(value, default=str)))
    for path, values in study.axes:
        rows.append((f"axis {path}", ", ".join(value_label(v) for v in values)))
    rows.append(("short form", "yes" if study.short else "no"))
    if study.axes:
        rows.append(("figures at", f"{study.position:g} m from the bit"))
    return table(("", "as written"), rows, caption="definition (values as written)")


def add_study_sections(
    page: Page, directory: Path, provenance: Mapping[str, Any] | None, *, nested: bool = False
) -> str:
    """The sections of one study folder; returns the model hash(es) for the footer."""
    folder = read_study_folder(directory)
    study, cases = folder.study, folder.cases
    if provenance and study.base is not None and not provenance.get("model"):
        # recorded against the default model, but this study has a base of its own
        provenance = {**provenance, "given": None}

    def head(text: str) -> str:
        return f"{study.name}: {text}" if nested else text[:1].upper() + text[1:]

    rows = summary_rows(study, cases)
    case_rows: list[tuple[Any, ...]] = []
    for cr in cases:
        failed = None
        if cr.summary is None or cr.summary.get("status") != "SUCCESS":
            failed = cr.error or (cr.summary or {}).get("message") or "no summary"
        at = [r for r in rows if r["case"] == cr.case.id]
        chosen = min(at, key=lambda r: abs(r["s_m"] - study.position)) if at else {}
        case_rows.append(
            (
                cr.case.id,
                ", ".join(f"{p} = {value_label(v)}" for p, v in cr.case.values) or "—",
                state_cell(chosen.get("state"), failed=failed),
                number(chosen.get("x_range_mm")),
                number(chosen.get("y_range_mm")),
                cr.how or "—",
                Cell(f"<code>{esc(cr.case.digest[:12])}</code>"),
            )
        )
    for cid, error in folder.broken:
        case_rows.append((cid, "—", state_cell(None, failed=error[:200]), "—", "—", "error", "—"))
    where = f"at {study.position:g} m" if study.axes else "at its nearest position"
    body = _definition(study, provenance) + table(
        ("case", "swept values", f"state {where}", "X [mm]", "Y [mm]", "how", "model SHA-256"),
        case_rows,
        caption=counted(len(case_rows), "case"),
    )
    page.section(head("study"), body)
    if cases:
        add_model_section(
            page,
            cases[0].case.model,
            cases[0].case.digest,
            provenance,
            title=head("model")
            + (
                f" (of case {cases[0].case.id}; the cases differ in the swept values)"
                if study.axes
                else ""
            ),
            swept=study.axis_paths,
        )
    flat = [
        (
            r["case"],
            number(r.get("s_m"), "g"),
            state_cell(r.get("state"), failed=None if r.get("status") == "SUCCESS" else "run"),
            number(r.get("x_range_mm")),
            number(r.get("y_range_mm")),
            number(r.get("contact_fraction"), ".2f"),
            number(r.get("whirl_frequency_hz"), ".3g"),
            str(r.get("whirl_direction") or "—"),
            number(r.get("x_range_whole_mm")),
            number(r.get("y_range_whole_mm")),
            state_cell(r.get("state_whole")),
        )
        for r in rows
    ]
    blocks = [
        table(
            (
                "case",
                "position [m]",
                "state",
                "X [mm]",
                "Y [mm]",
                "contact",
                "whirl [Hz]",
                "sense",
                "X whole [mm]",
                "Y whole [mm]",
                "state whole",
            ),
            flat,
            caption="steady window, then the whole run from rest",
        )
    ]
    blocks += [
        details(
            f"{cr.case.id}: every measuring position, with the reasons behind each verdict",
            position_table(cr.summary),
        )
        for cr in cases
        if cr.summary is not None
    ]
    page.section(head("summary at the measuring positions"), "".join(blocks))
    loaded: dict[Path, Solution] = {}
    figs = [page.figure(f) for f in study_orbit_figures(study, cases, loaded=loaded)]
    if figs:
        page.section(
            head("trajectory grid"),
            "<p>Seen from the surface looking downhole; blue: the steady window, grey: the "
            "whole run from rest. Hover for the time.</p>"
            f"<div class='grid'>{''.join(figs)}</div>",
        )
    if rows and cases:
        body = page.figure(study_ranges_figure(study, rows, cases[0].case.model))
        if not study.axes:
            ref = position_reference_rows(rows, reference_for(cases[0].case.model)[1])
            body += table(
                ("position [m]", "X", "X reference", "Y", "Y reference", "state", "state named"),
                [
                    (
                        f"{r['s_m']:g}",
                        number(r["x_mm"]),
                        number(r["x_ref_mm"], ".2f"),
                        number(r["y_mm"]),
                        number(r["y_ref_mm"], ".2f"),
                        state_cell(r["state"]),
                        state_cell(r["state_ref"]),
                    )
                    for r in ref
                ],
                caption="beside the reference (Li et al., Energies 2020), ranges in mm",
            )
        page.section(head("ranges against the swept value"), body)
    if len(cases) == 1 and cases[0].result_file.is_file():
        only = cases[0]
        # the trajectory grid has read the result (and the case's summary) where it could
        sol = loaded.get(only.result_file)
        if sol is not None and only.summary is not None:
            summary = only.summary
        else:
            run = load_run(only.directory)
            sol, summary = run.solution, run.summary
        if sol is not None:
            t0 = float(((summary.get("window") or {}).get("steady") or {}).get("start_s", 0))
            fig = timeseries_figure(
                position_series(sol),
                steady_start_s=t0,
                title="at the measuring positions; shaded: the discarded start-up transient",
            )
            page.section(head("time series"), page.figure(fig))
    return cases[0].case.digest if len(cases) == 1 else ""


def add_single_case(page: Page, directory: Path, provenance: Mapping[str, Any] | None) -> str:
    """A run folder: its sections; returns its model hash."""
    run = load_run(directory)
    add_run_sections(page, run, provenance)
    return run.model_hash


@dataclass(frozen=True)
class _Named:
    name: str


@dataclass(frozen=True)
class _Calibration:
    """calibration.json read back as the figures' CalibrationView."""

    target: _Named
    rows: list[dict[str, Any]]
    mean_abs_relative_error: dict[str, float]


def add_calibration_sections(page: Page, directory: Path) -> str:
    """The sections of a calibration folder; returns the calibrated model's hash."""
    info = read_json(directory / "calibration.json")
    if not isinstance(info, dict):
        raise ValueError(f"{directory}: no readable calibration.json")
    model = load_model(tomllib.loads((directory / "model.toml").read_text()))
    digest = model_digest(model)
    params = [
        (
            p["path"],
            number(p.get("value"), ".5g"),
            number(p.get("std_error"), ".2g"),
            f"{number(p.get('low'), 'g')} … {number(p.get('high'), 'g')}",
        )
        for p in info.get("parameters") or []
    ]
    err = info.get("mean_abs_relative_error") or {}
    body = (
        f"<p>Target <b>{esc(info.get('target'))}</b> ({esc(info.get('target_source') or '')}); "
        f"{esc(info.get('method', ''))}, loss {esc(info.get('loss', ''))}; "
        f"{esc(info.get('evaluations', '—'))} case runs; {esc(info.get('message', ''))}.</p>"
        + table(("parameter", "value (SI)", "std error", "bounds"), params, caption="fitted values")
        + "<p>mean |relative error|: "
        + ", ".join(f"{esc(w)} {100 * float(v):.1f} %" for w, v in err.items())
        + "</p>"
    )
    corr = info.get("correlation") or []
    if corr and params:
        names = [p[0] for p in params]
        body += table(
            ("", *names),
            [(n, *(number(v, ".2f") for v in row)) for n, row in zip(names, corr, strict=False)],
            caption="correlation of the fitted values",
        )
    page.section("Calibration", body)
    rows = list(info.get("rows") or [])
    view = _Calibration(
        _Named(str(info.get("target"))), rows, {k: float(v) for k, v in err.items()}
    )
    figs = calibration_figures(view)
    res_rows = []
    for r in rows:
        w = r.get("window_fitted", "steady")
        res_rows.append(
            (
                number(r.get("position_m"), "g"),
                w,
                number(r.get(f"x_{w}_mm")),
                number(r.get("x_target_mm"), ".3g"),
                number(
                    100 * r[f"x_error_{w}"] if r.get(f"x_error_{w}") is not None else None, ".1f"
                ),
                number(r.get(f"y_{w}_mm")),
                number(r.get("y_target_mm"), ".3g"),
                number(
                    100 * r[f"y_error_{w}"] if r.get(f"y_error_{w}") is not None else None, ".1f"
                ),
                state_cell(r.get(f"state_{w}")),
                state_cell(r.get("state_target")),
            )
        )
    page.section(
        "Computed against target",
        page.figure(figs[0])
        + table(
            (
                "position [m]",
                "window",
                "X [mm]",
                "X target",
                "X error [%]",
                "Y [mm]",
                "Y target",
                "Y error [%]",
                "state",
                "state target",
            ),
            res_rows,
            caption="residuals in the fitted window",
        ),
    )
    page.section("Residuals", page.figure(figs[1]))
    add_model_section(page, model, digest, None, title="Calibrated model")
    return digest


def _map_cell(cell: MapCell) -> Cell:
    """A map cell's state on its colour, or why it has none (failed, not measured)."""
    if cell.status == CELL_OK:
        return state_cell(cell.state)
    why = esc(cell.message.splitlines()[0][:120]) if cell.message else ""
    if cell.status == CELL_FAILED:
        return Cell(f"<span class='bad'>solver failed</span> <small>{why}</small>")
    return Cell(f"<span class='none'>not measured</span> <small>{why}</small>")


def add_map_sections(page: Page, smap: StateMap, provenance: Mapping[str, Any] | None) -> str:
    """The sections of a motion-state map; returns the base model's hash."""
    counts = ", ".join(f"{k}: {v}" for k, v in smap.counts().items())
    page.section(
        "Motion-state map",
        f"<p>{len(smap.x_values)} × {len(smap.y_values)} = "
        f"{counted(len(smap.x_values) * len(smap.y_values), 'cell')} ({esc(counts)}), state of the "
        f"steady window at {smap.position_m:g} m from the bit. Crossed cells: the solver "
        "failed there; open circles: the run gave no steady state. Hover a cell for its "
        "values, state and ranges.</p>" + page.figure(state_map_figure(smap)),
    )
    grid = cells_grid(smap)
    rows = []
    for iy in reversed(range(len(smap.y_values))):
        row: list[Any] = [value_label(smap.y_values[iy])]
        for cell in grid[iy]:
            if cell is None:
                row.append("—")
            else:
                row.append(_map_cell(cell))
        rows.append(row)
    page.section(
        "Cells",
        table(
            (f"{smap.y_path} \\ {smap.x_path}", *(value_label(v) for v in smap.x_values)),
            rows,
            caption="state of each cell",
        )
        + details(
            "every cell: ranges (mm), contact fraction, whirl",
            table(
                (smap.x_path, smap.y_path, "state", "X", "Y", "displacement", "contact", "whirl"),
                [
                    (
                        value_label(c.x),
                        value_label(c.y),
                        _map_cell(c),
                        number(c.x_range_mm),
                        number(c.y_range_mm),
                        number(c.displacement_mm),
                        number(c.contact_fraction, ".2f"),
                        "—"
                        if c.whirl_frequency_hz is None
                        else f"{c.whirl_frequency_hz:.3g} Hz {c.whirl_direction or ''}",
                    )
                    for c in smap.cells
                ],
            ),
        ),
    )
    first = next((c for c in smap.cells), None)
    if first is not None:
        d = smap.directory / "cases" / first.case
        try:
            model = load_model(tomllib.loads((d / "model.toml").read_text()))
        except (OSError, ModelError, tomllib.TOMLDecodeError):
            model = None
        if model is not None:
            add_model_section(
                page,
                model,
                model_digest(model),
                provenance,
                title=f"Model (of cell {first.case}; the cells differ in the swept values)",
                swept=(smap.x_path, smap.y_path),
            )
    return smap.model_sha256
