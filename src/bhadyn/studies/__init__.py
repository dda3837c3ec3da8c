"""Jobs that write folders: a run, a parameter study, a calibration, similarity.

Other rooms import this room through this module; its own modules import each other
directly. Modules, bottom up: job (one run into a folder), definition (what a study is),
plan (its cases), store (case folders), executors (where cases run), results (what a call
returns), report (a study's table, figures and reference comparison), runner (running
studies), calibration_target, calibration_cases and calibration (fitting a model to a
table), state_map (motion-state maps), and the HTML reports: report_data (what a report reads
from a folder), html_page (the page), html_run and html_study (its sections) and html_report
(``bhadyn report``)."""

from __future__ import annotations

from bhadyn.studies.calibration import (
    CalibrationResult,
    calibrate,
)
from bhadyn.studies.calibration_target import (
    CalibrationError,
    FitParameter,
    Target,
    TargetRow,
    builtin_targets,
    load_target,
    parse_fit,
)
from bhadyn.studies.definition import (
    BUILTIN_STUDIES,
    SHORT_OVERRIDES,
    Study,
    StudyError,
    builtin_study,
    load_study,
    study_from_dict,
)
from bhadyn.studies.executors import available_cores, capped_workers
from bhadyn.studies.html_page import PlotlyMissing
from bhadyn.studies.html_report import (
    REPORT,
    ReportError,
    build_report,
    folder_kind,
    write_report,
)
from bhadyn.studies.job import RESULT, SUMMARY, run_job
from bhadyn.studies.plan import Case, model_digest, plan_cases
from bhadyn.studies.report import (
    CSV_METRICS,
    CSV_SOURCES,
    position_reference_markdown,
    position_reference_rows,
    summary_rows,
    write_summary_csv,
)
from bhadyn.studies.report_data import PROVENANCE, record_provenance
from bhadyn.studies.results import CaseResult, StudyEvent, StudyFailedError, StudyResult
from bhadyn.studies.run_output import OutputWorkers
from bhadyn.studies.runner import run_studies, run_study
from bhadyn.studies.similarity import (
    SimilarityReport,
    dimensionless_groups,
    model_scales,
    render_text,
    scale_case,
    similarity_report,
    study_ratios,
)
from bhadyn.studies.state_map import (
    DEFAULT_POSITION,
    DEFAULT_X,
    DEFAULT_Y,
    MAP_FILE,
    MAP_PNG,
    MapAxis,
    MapCell,
    StateMap,
    load_state_map,
    parse_axis,
    run_state_map,
)
from bhadyn.studies.store import CASE_FILE

__all__ = [
    "DEFAULT_POSITION",
    "DEFAULT_X",
    "DEFAULT_Y",
    "MAP_FILE",
    "MAP_PNG",
    "MapAxis",
    "MapCell",
    "OutputWorkers",
    "PROVENANCE",
    "PlotlyMissing",
    "REPORT",
    "ReportError",
    "StateMap",
    "available_cores",
    "build_report",
    "capped_workers",
    "folder_kind",
    "load_state_map",
    "parse_axis",
    "record_provenance",
    "run_state_map",
    "write_report",
    "SimilarityReport",
    "dimensionless_groups",
    "model_scales",
    "render_text",
    "scale_case",
    "similarity_report",
    "study_ratios",
    "BUILTIN_STUDIES",
    "CASE_FILE",
    "CSV_METRICS",
    "CSV_SOURCES",
    "RESULT",
    "SHORT_OVERRIDES",
    "SUMMARY",
    "CalibrationError",
    "CalibrationResult",
    "Case",
    "CaseResult",
    "FitParameter",
    "Study",
    "StudyError",
    "StudyEvent",
    "StudyFailedError",
    "StudyResult",
    "Target",
    "TargetRow",
    "builtin_study",
    "builtin_targets",
    "calibrate",
    "load_study",
    "load_target",
    "model_digest",
    "parse_fit",
    "plan_cases",
    "position_reference_markdown",
    "position_reference_rows",
    "run_job",
    "run_studies",
    "run_study",
    "study_from_dict",
    "summary_rows",
    "write_summary_csv",
]
