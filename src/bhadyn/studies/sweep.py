"""Parameter studies: a base model plus axes of dotted-path changes, run case by case.

A :class:`Study` is a base model (a TOML file, or the built-in laboratory rig), fixed changes
(``set``) and axes (``{dotted.path: [values]}``) whose full grid gives the cases. Each case is
a pure function of its resolved model: the model travels to the worker as TOML text, the
worker runs :func:`bhadyn.studies.job.run_job` and the files land in ``DIR/cases/<id>/`` exactly as
``bhadyn run`` writes them. The four studies of docs/model.md, reference studies ship as TOML files
in
``bhadyn/data/studies/`` (``positions``, ``rpm``, ``wob``, ``friction``).

Order in which a case's model is built (later wins)::

    base model -> study.set -> short-form overrides (if short) -> user overrides -> axis values

Resume: a case is finished when ``DIR/cases/<id>/case.json`` records the SHA-256 of the
case's resolved model (:func:`bhadyn.model.config.dump_toml`) and ``summary.json`` and
``result.nc`` are there. Finished cases are not run again; a case whose model changed is run
again. Cases with the same resolved model in different studies of one call (the base case of
``positions``, ``rpm`` and ``wob``) run once and are copied.

Executors: ``workers=1`` runs in this process; otherwise a ``ProcessPoolExecutor`` (spawned
processes, default ``os.cpu_count()``); ``scheduler="tcp://HOST:PORT"`` submits the same cases
to an existing Dask cluster, whose workers send the files back (default) or write them straight
into ``DIR`` when it is a shared filesystem (``shared_filesystem=True``).

Outputs: ``DIR/summary.csv`` (one row per case and measuring position), ``DIR/study.json``
(definition and cases), ``DIR/<study>_trajectories.png``, ``DIR/<study>_ranges.png`` and for
the position study ``DIR/positions_vs_reference.md``. The figures live here rather than in
:mod:`bhadyn.plot.figures` because they read a study's folder, not one result. Nothing here prints:
progress goes to a callback of :class:`StudyEvent`. Ranges are peak-to-peak in mm as in
``summary.json``; everything else SI except ``operation.rpm`` (r/min).
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import tempfile
import tomllib
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bhadyn.model import (
    BHAModel,
    ModelError,
    ReferencePoint,
    apply_overrides,
    dump_toml,
    model_from_dict,
    parse_override,
    raw_model,
    reference_table,
)
from bhadyn.studies.job import RESULT, SUMMARY, run_job

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = [
    "BUILTIN_STUDIES",
    "CASE_FILE",
    "CSV_METRICS",
    "CSV_SOURCES",
    "POSITION_REFERENCE",
    "SHORT_OVERRIDES",
    "Case",
    "CaseResult",
    "ReferencePoint",
    "Study",
    "StudyError",
    "StudyEvent",
    "StudyResult",
    "builtin_study",
    "load_study",
    "model_digest",
    "plan_cases",
    "plot_study_ranges",
    "plot_study_trajectories",
    "position_reference_rows",
    "position_reference_markdown",
    "run_studies",
    "run_study",
    "study_from_dict",
]

#: The studies of docs/model.md, reference studies, shipped as ``bhadyn/data/studies/<name>.toml``.
BUILTIN_STUDIES = ("positions", "rpm", "wob", "friction")

#: Folder of the built-in study files.
STUDY_DIR = Path(__file__).parents[1] / "data" / "studies"

#: Completion marker of a case folder (written last, after run_job returned).
CASE_FILE = "case.json"

#: The short form (``--short``, ``short = true``): a coarse mesh and few revolutions, so that
#: CI runs every study in seconds. The numbers are rough (ranges within tens of per cent of the
#: full form for the base case) but the states and trends are the same.
SHORT_OVERRIDES: dict[str, Any] = {
    "numerics.elements": 30,
    "solver.revolutions": 3,
    "solver.transient_revolutions": 1,
    "operation.ramp_time": 0.2,
    "solver.dt": 0.002,
    "solver.output_interval": 0.004,
}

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

#: Keys allowed in a study file's ``[study]`` table.
_STUDY_KEYS = {"name", "title", "base", "set", "axes", "short", "position"}

#: Seconds a Dask client waits for the scheduler before giving up.
DASK_CONNECT_TIMEOUT = 30


#: Lateral displacement (peak-to-peak, mm) and named motion state of the measuring-position
#: study at 100 r/min, WOB 0, μ 0.2, from the study's own numerical model (Li, Huang, Ni, Yu,
#: Jiang, Energies 2020, 13, 925), as shipped in ``data/targets/li2020-model.toml``.
POSITION_REFERENCE: tuple[ReferencePoint, ...] = reference_table("li2020-model")

#: What each shipped reference table is, for the tables and figures.
REFERENCE_SOURCES = {
    "li2020-model": "the study's own numerical model",
    "li2020-rig": "measured on the rig (laser displacement sensors)",
}


def reference_for(model: BHAModel) -> tuple[str, tuple[ReferencePoint, ...]]:
    """The reference table a model's position study is set beside: the rig's measured table
    for a model named ``li2020-rig``, else the study's numerical table."""
    name = model.name if model.name in REFERENCE_SOURCES else "li2020-model"
    return name, reference_table(name)


class StudyError(ValueError):
    """An invalid study definition, or a study that cannot be executed as asked."""


# ----- definitions -----------------------------------------------------------------------


@dataclass(frozen=True)
class Study:
    """A grid of dotted-path values over a base model.

    Attributes
    ----------
    name : short name; the figure files are ``<name>_*.png``
    title : what the study varies, for figure titles
    base : model TOML file; None is the built-in laboratory rig
    set : fixed changes, ``{dotted.path: value}``
    axes : swept values, ``((dotted.path, (v0, v1, ...)), ...)``; the cases are the full grid,
        the first axis varying slowest. No axes: one case, whose panels are its measuring
        positions (the position study)
    short : apply :data:`SHORT_OVERRIDES`
    position : measuring position (m from the bit) shown in the figures of a grid study; the
        case's nearest measuring position is used
    """

    name: str
    title: str = ""
    base: Path | None = None
    set: Mapping[str, Any] = field(default_factory=dict)
    axes: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    short: bool = False
    position: float = 1.0

    @property
    def axis_paths(self) -> tuple[str, ...]:
        """The swept dotted paths, in order."""
        return tuple(path for path, _ in self.axes)

    @property
    def n_cases(self) -> int:
        """Number of cases of the grid."""
        return math.prod(len(values) for _, values in self.axes)


def _flatten(table: Mapping[str, Any], prefix: str = "", *, stop_at_list: bool) -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``; quoted dotted keys pass through unchanged."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping) and (stop_at_list or value):
            out.update(_flatten(value, path + ".", stop_at_list=stop_at_list))
        else:
            out[path] = value
    return out


def study_from_dict(
    data: Mapping[str, Any], *, name: str = "study", root: Path | None = None
) -> Study:
    """Build a :class:`Study` from a study file's mapping (the ``[study]`` table).

    Parameters
    ----------
    data : the parsed TOML, with a ``study`` table (or the table itself)
    name : name if the table gives none (a file's stem)
    root : folder against which a relative ``base`` path is resolved
    """
    table = data.get("study", data)
    if not isinstance(table, Mapping):
        raise StudyError("a study file needs a [study] table")
    unknown = set(table) - _STUDY_KEYS
    if unknown:
        raise StudyError(
            f"study: unknown key(s) {', '.join(sorted(unknown))}; allowed: "
            f"{', '.join(sorted(_STUDY_KEYS))}"
        )
    sets = table.get("set", {})
    axes_table = table.get("axes", {})
    if not isinstance(sets, Mapping) or not isinstance(axes_table, Mapping):
        raise StudyError("study.set and study.axes must be tables of dotted.path = value")
    axes = []
    for path, values in _flatten(axes_table, stop_at_list=True).items():
        if not isinstance(values, list) or not values:
            raise StudyError(
                f"study.axes.{path}: {values!r} — an axis is a non-empty list of values"
            )
        if len({repr(v) for v in values}) != len(values):
            raise StudyError(f"study.axes.{path}: {values!r} — values repeat")
        axes.append((path, tuple(values)))
    base = table.get("base")
    if base is not None:
        if not isinstance(base, str) or not base:
            raise StudyError(f"study.base: {base!r} — a path to a model TOML file")
        base_path = Path(base)
        if not base_path.is_absolute() and root is not None:
            base_path = root / base_path
        base = base_path
    short = table.get("short", False)
    if not isinstance(short, bool):
        raise StudyError(f"study.short: {short!r} — true or false")
    position = table.get("position", 1.0)
    if not isinstance(position, (int, float)) or isinstance(position, bool) or position < 0:
        raise StudyError(f"study.position: {position!r} — metres from the bit, a number ≥ 0")
    study_name = table.get("name", name)
    if not isinstance(study_name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", study_name):
        raise StudyError(f"study.name: {study_name!r} — letters, digits, '_', '.', '-'")
    return Study(
        name=study_name,
        title=str(table.get("title", study_name)),
        base=base,
        set=_flatten(sets, stop_at_list=False),
        axes=tuple(axes),
        short=short,
        position=float(position),
    )


def _read_study_file(path: Path) -> Study:
    if not path.exists():
        raise StudyError(f"{path}: study file not found")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path}: not valid TOML: {exc}") from None
    return study_from_dict(data, name=path.stem, root=path.parent)


def builtin_study(name: str) -> Study:
    """One of :data:`BUILTIN_STUDIES` (docs/model.md, reference studies).

    >>> builtin_study("rpm").axes
    (('operation.rpm', (100, 300, 500, 700)),)
    """
    if name not in BUILTIN_STUDIES:
        raise StudyError(f"unknown study {name!r}; built-in: {', '.join(BUILTIN_STUDIES)}, all")
    return _read_study_file(STUDY_DIR / f"{name}.toml")


def load_study(spec: str | Path) -> list[Study]:
    """Studies named by ``spec``: a built-in name, ``all`` (the four), or a study TOML file."""
    text = str(spec)
    if text == "all":
        return [builtin_study(n) for n in BUILTIN_STUDIES]
    if text in BUILTIN_STUDIES:
        return [builtin_study(text)]
    path = Path(spec)
    if path.suffix.lower() != ".toml" and not path.exists():
        raise StudyError(
            f"unknown study {text!r}; built-in: {', '.join(BUILTIN_STUDIES)}, all; "
            "or a study TOML file"
        )
    return [_read_study_file(path)]


# ----- cases -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One run of a study: its id, swept values (as written), resolved model and its digest."""

    id: str
    values: tuple[tuple[str, Any], ...]
    model: BHAModel
    digest: str

    @property
    def toml(self) -> str:
        """The resolved model as TOML text (what a worker receives)."""
        return dump_toml(self.model)


def model_digest(model: BHAModel) -> str:
    """SHA-256 (hex) of the fully resolved model: equal digests, equal runs."""
    return hashlib.sha256(dump_toml(model).encode()).hexdigest()


def _label(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "+".join(_label(v) for v in value)
    return str(value)


def _case_ids(paths: Sequence[str], combos: Sequence[tuple[Any, ...]]) -> list[str]:
    """Readable, filesystem-safe, unique ids such as ``rpm-300`` or ``rpm-300_friction-0.1``."""
    if not paths:
        return ["base"]
    lasts = [p.rsplit(".", 1)[-1] for p in paths]
    names = [
        last if lasts.count(last) == 1 else path.replace(".", "-")
        for last, path in zip(lasts, paths, strict=True)
    ]
    ids = []
    for combo in combos:
        raw = "_".join(f"{n}-{_label(v)}" for n, v in zip(names, combo, strict=True))
        ids.append(re.sub(r"[^A-Za-z0-9._+-]+", "_", raw).strip("_") or "case")
    seen: dict[str, int] = {}
    unique = []
    for cid in ids:
        n = seen.get(cid, 0)
        seen[cid] = n + 1
        unique.append(cid if n == 0 else f"{cid}~{n}")
    return unique


def _as_pairs(overrides: Mapping[str, Any] | Iterable[str] | None) -> dict[str, Any]:
    if not overrides:
        return {}
    if isinstance(overrides, Mapping):
        return dict(overrides)
    return dict(parse_override(o) for o in overrides)


def plan_cases(
    study: Study,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    short: bool | None = None,
) -> list[Case]:
    """The cases of ``study`` with their resolved, validated models.

    Parameters
    ----------
    model : base model replacing ``study.base`` (a TOML file, mapping or model)
    overrides : user changes, ``{path: value}`` or ``["path=value"]``, applied after the
        study's ``set`` and the short form, before the axis values
    short : force the short form on (True) or off (False); None keeps ``study.short``

    Raises
    ------
    ModelError
        If a case's model is invalid; the message names the case.
    """
    source = model if model is not None else study.base
    raw = raw_model(source)
    raw = apply_overrides(raw, dict(study.set))
    if study.short if short is None else short:
        raw = apply_overrides(raw, SHORT_OVERRIDES)
    raw = apply_overrides(raw, _as_pairs(overrides))
    paths = study.axis_paths
    combos = list(itertools.product(*(values for _, values in study.axes)))
    cases = []
    for cid, combo in zip(_case_ids(paths, combos), combos, strict=True):
        values = tuple(zip(paths, combo, strict=True))
        try:
            resolved = model_from_dict(apply_overrides(raw, dict(values)))
        except ModelError as exc:
            problems = [(f"{study.name}/{cid}: {p}" if p else p, v, m) for p, v, m in exc.problems]
            raise ModelError(problems) from None
        cases.append(Case(cid, values, resolved, model_digest(resolved)))
    return cases


def _resolved(model: BHAModel, path: str, fallback: Any) -> Any:
    """The model's value at a dotted path (SI, as resolved), else ``fallback``."""
    node: Any = model.model_dump(mode="python")
    for key in path.split("."):
        if isinstance(node, Mapping) and key in node:
            node = node[key]
        elif isinstance(node, (list, tuple)) and key.lstrip("-").isdigit():
            node = node[int(key)]
        else:
            return fallback
    return node


# ----- running ---------------------------------------------------------------------------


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


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _is_finished(directory: Path, digest: str, light: bool = False) -> bool:
    """Whether ``directory`` holds a finished run of the model with ``digest`` (``light``:
    a summary-only run, without result.nc)."""
    if not (directory / SUMMARY).is_file():
        return False
    if not light and not (directory / RESULT).is_file():
        return False
    info = _read_json(directory / CASE_FILE)
    if isinstance(info, dict):
        return info.get("model_sha256") == digest and not info.get("error")
    # A folder written by `bhadyn run --out` (no case.json): trust its model.toml, which
    # run_job writes first, only together with the summary it writes after the result.
    model_file = directory / "model.toml"
    if model_file.is_file():
        return hashlib.sha256(model_file.read_bytes()).hexdigest() == digest
    return False


def _write_case_file(
    directory: Path, case: Case, study: str, summary: dict[str, Any] | None, error: str | None
) -> None:
    from bhadyn.version import __version__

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


def _fresh_dir(directory: Path) -> None:
    """Empty a case folder before a (re)run, so no stale file survives."""
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)


def _link_or_copy(source: Path, target: Path) -> None:
    """Hard-link a finished case's file (result.nc is tens of MB), else copy it. Safe because
    case files are never modified in place: a rerun deletes its folder first."""
    try:
        os.link(source, target)
    except OSError:
        shutil.copy2(source, target)


def _error_text(exc: BaseException) -> str:
    tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
    return f"{type(exc).__name__}: {exc}\n{''.join(tb[-3:])}".strip()


def _run_case_in_dir(model_toml: str, directory: str, light: bool = False) -> dict[str, Any]:
    """Worker task: run one case into ``directory``; return ``{"summary"}`` or ``{"error"}``.

    ``light`` writes only summary.json and model.toml (no result.nc, no figures): what a
    calibration needs of a case. Top level and fed with TOML text so that it pickles by
    reference to any process.
    """
    try:
        model = model_from_dict(tomllib.loads(model_toml))
        if light:
            return {"summary": run_job(model, directory, figures=False, result=False)}
        return {"summary": run_job(model, directory)}
    except Exception as exc:  # noqa: BLE001 - a case's failure is a value, not a crash
        return {"error": _error_text(exc)}


def _run_case_returning_files(model_toml: str, light: bool = False) -> dict[str, Any]:
    """Dask task for a worker that does not share DIR: run in a scratch folder and return the
    summary and every file's bytes, ``{"summary", "files": {name: bytes}}``."""
    with tempfile.TemporaryDirectory(prefix="bhadyn-case-") as tmp:
        out = _run_case_in_dir(model_toml, tmp, light)
        if "error" not in out:
            out["files"] = {p.name: p.read_bytes() for p in sorted(Path(tmp).iterdir())}
        return out


@dataclass(frozen=True)
class _Task:
    key: str
    model_toml: str
    directory: Path
    light: bool = False


Outcome = dict[str, Any]
_Done = Callable[[_Task, Outcome], None]


def _execute_serial(tasks: Sequence[_Task], done: _Done) -> None:
    for task in tasks:
        done(task, _run_case_in_dir(task.model_toml, str(task.directory), task.light))


def _execute_pool(tasks: Sequence[_Task], workers: int, done: _Done) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # "spawn": fresh interpreters, no fork of a parent that may run threads (rich's refresh
    # thread, a Dask client); costs one import of bhadyn per worker.
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(tasks)), mp_context=multiprocessing.get_context("spawn")
    )
    try:
        futures = {
            pool.submit(_run_case_in_dir, t.model_toml, str(t.directory), t.light): t for t in tasks
        }
        for fut in as_completed(futures):
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - a dead worker fails its case only
                outcome = {"error": _error_text(exc)}
            done(futures[fut], outcome)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _dask_client(scheduler: Any) -> tuple[Any, bool]:
    """A Dask client for ``scheduler`` (an address or a client); and whether we own it."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise StudyError("--scheduler needs Dask: pip install 'bhadyn[distributed]'") from None
    if not isinstance(scheduler, str):
        return scheduler, False
    try:
        return Client(scheduler, timeout=DASK_CONNECT_TIMEOUT), True
    except (OSError, TimeoutError) as exc:
        raise StudyError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def _execute_dask(
    tasks: Sequence[_Task], client: Any, shared_filesystem: bool, done: _Done
) -> None:
    from dask.distributed import as_completed

    if shared_filesystem:
        futures = [
            client.submit(
                _run_case_in_dir, t.model_toml, str(t.directory.resolve()), t.light, pure=False
            )
            for t in tasks
        ]
    else:
        futures = [
            client.submit(_run_case_returning_files, t.model_toml, t.light, pure=False)
            for t in tasks
        ]
    by_future = dict(zip(futures, tasks, strict=True))
    try:
        for fut in as_completed(futures):
            task = by_future[fut]
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker fails its case only
                outcome = {"error": _error_text(exc)}
            for name, blob in outcome.pop("files", {}).items():
                (task.directory / name).write_bytes(blob)
            done(task, outcome)
    except BaseException:
        client.cancel(futures)
        raise


def run_studies(
    studies: Sequence[Study],
    out: str | Path,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    short: bool | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    shared_filesystem: bool = False,
    callback: Callable[[StudyEvent], None] | None = None,
    figures: bool = True,
    nest: bool | None = None,
) -> list[StudyResult]:
    """Run studies and write their folders; the cases of all of them run as one batch.

    Parameters
    ----------
    studies : the studies
    out : output folder; each study writes into ``out/<name>/`` when ``nest`` (default: when
        there is more than one study), else into ``out``
    model, overrides, short : see :func:`plan_cases`
    workers : processes of the local pool (default ``os.cpu_count()``); 1 runs in this process
    scheduler : a Dask scheduler address ``tcp://HOST:PORT`` (or a ``Client``); overrides
        ``workers``
    shared_filesystem : Dask workers write straight into ``out`` (which they must see at the
        same path) instead of sending the files back
    callback : receives a :class:`StudyEvent` when the batch is planned and after each case
    figures : write the study figures (the case figures are always written)

    Returns
    -------
    One :class:`StudyResult` per study. Cases that fail are reported there, not raised.
    """
    out = Path(out)
    nest = len(studies) > 1 if nest is None else nest
    if len({s.name for s in studies}) != len(studies):
        raise StudyError("two studies of one call share a name")
    plans = [
        (
            s,
            out / s.name if nest else out,
            plan_cases(s, model=model, overrides=overrides, short=short),
        )
        for s in studies
    ]
    # Group the case folders of all studies by model digest: each model runs at most once.
    groups: dict[str, list[tuple[Study, Case, Path]]] = {}
    for study, sdir, cases in plans:
        for case in cases:
            groups.setdefault(case.digest, []).append((study, case, sdir / "cases" / case.id))
    # Connect before touching any folder, so that a wrong address changes nothing.
    client, owned = _dask_client(scheduler) if scheduler is not None else (None, False)
    try:
        how, errors = _run_groups(groups, workers, client, shared_filesystem, callback)
    finally:
        if owned and client is not None:
            client.close()
    results = []
    for study, sdir, cases in plans:
        case_results = []
        for case in cases:
            d = sdir / "cases" / case.id
            summary = _read_json(d / SUMMARY) if how.get(d) != "error" else None
            case_results.append(CaseResult(case, d, summary, how.get(d, "error"), errors.get(d)))
        results.append(_finish_study(study, sdir, tuple(case_results), figures=figures))
    return results


def _run_groups(
    groups: Mapping[str, list[tuple[Study, Case, Path]]],
    workers: int | None,
    client: Any,
    shared_filesystem: bool,
    callback: Callable[[StudyEvent], None] | None,
    light: bool = False,
) -> tuple[dict[Path, str], dict[Path, str]]:
    """Run each digest's model once (unless finished), copy it to its other folders; return
    how each folder got its result, and the errors. ``light``: summary-only cases."""
    how: dict[Path, str] = {}
    errors: dict[Path, str] = {}
    tasks: list[_Task] = []
    for digest, members in groups.items():
        for study, case, d in members:
            if _is_finished(d, digest, light):
                how[d] = "skipped"
                if not (d / CASE_FILE).is_file():
                    _write_case_file(d, case, study.name, _read_json(d / SUMMARY), None)
        if not any(d in how for _, _, d in members):
            _, case, first = members[0]
            _fresh_dir(first)
            tasks.append(_Task(digest, case.toml, first, light))
    total = len(tasks)
    if callback:
        callback(StudyEvent("planned", total=total, skipped=len(how)))
    n_done = 0

    def copy_group(digest: str) -> None:
        members = groups[digest]
        source = next((d for _, _, d in members if how.get(d) in ("run", "skipped")), None)
        for study, case, d in members:
            if d in how or source is None:
                continue
            _fresh_dir(d)
            for f in source.iterdir():
                if f.name != CASE_FILE:
                    _link_or_copy(f, d / f.name)
            _write_case_file(d, case, study.name, _read_json(d / SUMMARY), None)
            how[d] = "copied"

    def done(task: _Task, outcome: Outcome) -> None:
        nonlocal n_done
        n_done += 1
        error = outcome.get("error")
        members = groups[task.key]
        study, case, _ = members[0]
        _write_case_file(task.directory, case, study.name, outcome.get("summary"), error)
        if error:
            for _, _, d in members:
                how[d] = "error"
                errors[d] = error
        else:
            how[task.directory] = "run"
            copy_group(task.key)
        if callback:
            kind = "failed" if error else "finished"
            message = error.splitlines()[0] if error else ""
            callback(StudyEvent(kind, total=total, done=n_done, case=case.id, message=message))

    for digest in groups:
        copy_group(digest)  # models finished in one study's folder but not in another's
    if not tasks:
        pass
    elif client is not None:
        _execute_dask(tasks, client, shared_filesystem, done)
    elif (workers or os.cpu_count() or 1) == 1 or len(tasks) == 1:
        # One process is enough for one case, and spares spawning an interpreter.
        _execute_serial(tasks, done)
    else:
        _execute_pool(tasks, workers or os.cpu_count() or 1, done)
    return how, errors


def run_study(study: Study | str | Path, out: str | Path, **kw: Any) -> StudyResult:
    """Run one study into ``out`` (see :func:`run_studies` for the keywords)."""
    if not isinstance(study, Study):
        found = load_study(study)
        if len(found) != 1:
            raise StudyError("run_study runs one study; use run_studies for 'all'")
        study = found[0]
    return run_studies([study], out, nest=False, **kw)[0]


# ----- tables and files ------------------------------------------------------------------


def _rows(study: Study, cases: Sequence[CaseResult]) -> list[dict[str, Any]]:
    """summary.csv rows: one per case and measuring position."""
    rows = []
    for cr in cases:
        base: dict[str, Any] = {"case": cr.case.id}
        for path, raw in cr.case.values:
            base[path] = _resolved(cr.case.model, path, raw)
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


def _write_csv(path: Path, study: Study, rows: Sequence[dict[str, Any]]) -> None:
    columns = ["case", *study.axis_paths, "s_m", *CSV_METRICS, "status"]
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({c: ("" if row.get(c) is None else _cell(row.get(c))) for c in columns})


def _cell(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return " ".join(_label(v) for v in value)
    return value


def _finish_study(
    study: Study, sdir: Path, cases: tuple[CaseResult, ...], *, figures: bool
) -> StudyResult:
    from bhadyn.version import __version__

    sdir.mkdir(parents=True, exist_ok=True)
    rows = _rows(study, cases)
    files = [sdir / "summary.csv", sdir / "study.json"]
    _write_csv(files[0], study, rows)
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
    files[1].write_text(json.dumps(description, indent=2, default=str) + "\n")
    if figures and any(c.summary is not None for c in cases):
        traj = sdir / f"{study.name}_trajectories.png"
        plot_study_trajectories(study, cases).savefig(traj, dpi=120)
        ranges = sdir / f"{study.name}_ranges.png"
        plot_study_ranges(study, rows, cases[0].case.model).savefig(ranges, dpi=120)
        files += [traj, ranges]
    if not study.axes:
        ref_rows = position_reference_rows(rows, reference_for(cases[0].case.model)[1])
        if ref_rows:
            md = sdir / "positions_vs_reference.md"
            md.write_text(position_reference_markdown(ref_rows, cases[0].case.model))
            files.append(md)
    return StudyResult(study, sdir, cases, tuple(rows), tuple(files))


def position_reference_rows(
    rows: Sequence[dict[str, Any]], reference: Sequence[ReferencePoint] = POSITION_REFERENCE
) -> list[dict[str, Any]]:
    """Computed rows at the positions of a reference table (default
    :data:`POSITION_REFERENCE`), beside the reference.

    Keys: ``s_m``, ``x_mm``, ``x_ref_mm``, ``y_mm``, ``y_ref_mm``, ``state``, ``state_ref``
    (computed values None where the case has no such position).
    """
    out = []
    for ref in reference:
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


def position_reference_markdown(rows: Sequence[dict[str, Any]], model: BHAModel) -> str:
    """The position study beside its reference table (:func:`reference_for`), as Markdown."""
    from bhadyn.analysis import steady_start
    from bhadyn.version import __version__

    m = model
    lines = [
        "# Measuring-position study beside the reference (Li et al. 2020; docs/model.md)",
        "",
        f"Computed by bhadyn {__version__}: model `{m.name}`, {m.operation.rpm:g} r/min, "
        f"WOB {m.operation.wob:g} N, μ {m.wellbore.friction:g}, {m.n_elements} elements, "
        f"{_label(m.solver.revolutions)} revolutions after a {m.operation.ramp_time:g} s ramp "
        f"({_label(m.solver.transient_revolutions)} discarded), dt {m.solver.dt:g} s.",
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


# ----- figures ---------------------------------------------------------------------------


def _value_text(study: Study, values: Sequence[tuple[str, Any]]) -> str:
    return ", ".join(f"{p.rsplit('.', 1)[-1]} = {_label(v)}" for p, v in values)


def _panels(study: Study, cases: Sequence[CaseResult]) -> list[tuple[CaseResult, float, str]]:
    """(case, position, title) for each panel of the trajectory grid."""
    panels = []
    for cr in cases:
        if cr.summary is None:
            continue
        positions = [float(p) for p in cr.case.model.numerics.measuring_positions]
        if not positions:
            continue
        if study.axes:
            shown = [min(positions, key=lambda s: abs(s - study.position))]
        else:
            shown = positions
        for s in shown:
            head = _value_text(study, cr.case.values)
            title = f"{head}, {s:g} m from the bit" if head else f"{s:g} m from the bit"
            panels.append((cr, s, title))
    return panels


def plot_study_trajectories(study: Study, cases: Sequence[CaseResult]) -> Figure:
    """A grid of trajectory panels, one per swept value (per measuring position for a study
    without axes), each inside its clearance circle, seen from the surface (docs/model.md,
    conventions)."""
    import numpy as np

    from bhadyn.analysis import transient_time, windows
    from bhadyn.io import load_result
    from bhadyn.plot.figures import _figure, plot_trajectory_panel

    panels = _panels(study, cases)
    n = max(len(panels), 1)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig = _figure(figsize=(3.3 * cols, 3.6 * rows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    loaded: dict[Path, Any] = {}
    for ax, (cr, s, title) in zip(axes, panels, strict=False):
        if cr.directory not in loaded:
            loaded[cr.directory] = load_result(cr.directory / RESULT)
        sol = loaded[cr.directory]
        t, x, y = sol.trajectory(s)
        node = int(np.argmin(np.abs(sol.s - s)))
        info: dict[str, Any] = next(
            (p for p in (cr.summary or {}).get("positions", []) if abs(p["s_m"] - s) < 1e-9), {}
        )
        t0 = transient_time(sol)
        if info.get("x_range_mm") is not None:
            title += f"\nsteady t ≥ {t0:.3g} s: X {info['x_range_mm']:.2f}, "
            title += f"Y {info['y_range_mm']:.2f} mm\n{info.get('state') or ''}"
        elif not windows(sol)["steady"]["measured"]:
            title += f"\nsteady window t ≥ {t0:.3g} s too short"
        c_mm = float(sol.clearance[node]) * 1e3
        plot_trajectory_panel(ax, t, x, y, c_mm, t0, title, whole_run=True)
    for ax in axes[len(panels) :]:
        ax.set_visible(False)
    fig.suptitle(
        f"{study.title} — seen from the surface looking downhole, string turning clockwise\n"
        "blue: the steady window (after the ramp and the discarded revolutions)\n"
        "grey: the whole run from rest (t ≥ 0)",
        fontsize=10,
    )
    return fig


def _nan(value: Any) -> float:
    return math.nan if value is None else float(value)


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def plot_study_ranges(
    study: Study, rows: Sequence[dict[str, Any]], model: BHAModel | None = None
) -> Figure:
    """X and Y ranges (mm) against the swept parameter: the first axis (or the measuring
    position for a study without axes); one line per value of the other axes. The position
    study also shows the reference points of its table (:func:`reference_for` of ``model``).
    Solid lines: the
    steady window (after
    the start-up transient); dotted, open markers: the whole run from rest."""
    import numpy as np

    from bhadyn.plot.figures import _figure

    fig = _figure(figsize=(9, 3.8), layout="constrained")
    ax_x, ax_y = fig.subplots(1, 2)
    good = [
        r for r in rows if r.get("x_range_mm") is not None or r.get("x_range_whole_mm") is not None
    ]
    if study.axes:
        xkey = study.axis_paths[0]
        others = study.axis_paths[1:]
        # Rows at the figure position of each case.
        by_case: dict[str, list[dict[str, Any]]] = {}
        for r in good:
            by_case.setdefault(r["case"], []).append(r)
        chosen = [min(rs, key=lambda r: abs(r["s_m"] - study.position)) for rs in by_case.values()]
        xlabel = f"{xkey} (at {study.position:g} m from the bit)"
    else:
        xkey, others, chosen = "s_m", (), good
        xlabel = "measuring position from the bit [m]"
    xs_all = [r[xkey] for r in chosen]
    categorical = not _numeric(xs_all)
    cats = list(dict.fromkeys(_label(v) for v in xs_all))
    lines: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in chosen:
        lines.setdefault(tuple(_label(r[o]) for o in others), []).append(r)
    for i, (key, rs) in enumerate(lines.items()):
        rs = sorted(rs, key=lambda r: cats.index(_label(r[xkey])) if categorical else r[xkey])
        xs = [cats.index(_label(r[xkey])) if categorical else r[xkey] for r in rs]
        label = ", ".join(f"{o.rsplit('.', 1)[-1]} = {k}" for o, k in zip(others, key, strict=True))
        for ax, metric in ((ax_x, "x_range_mm"), (ax_y, "y_range_mm")):
            whole = metric.replace("_range_mm", "_range_whole_mm")
            steady_ys = [_nan(r.get(metric)) for r in rs]
            whole_ys = [_nan(r.get(whole)) for r in rs]
            name = f"{label}, " if label else ""
            ax.plot(xs, steady_ys, f"C{i}o-", label=f"{name}steady window")
            if any(math.isfinite(v) for v in whole_ys):
                ax.plot(
                    xs,
                    whole_ys,
                    f"C{i}o:",
                    mfc="none",
                    alpha=0.6,
                    label=f"{name}whole run from rest",
                )
    if not study.axes:
        for ax, attr in ((ax_x, "x_range_mm"), (ax_y, "y_range_mm")):
            ref_name, table = (
                reference_for(model) if model is not None else ("li2020-model", POSITION_REFERENCE)
            )
            ref = sorted(table, key=lambda p: p.s_m)
            ax.plot(
                [p.s_m for p in ref],
                [getattr(p, attr) for p in ref],
                "kx--",
                label=f"reference (Li et al. 2020, {ref_name})",
            )
    for ax, name in ((ax_x, "X"), (ax_y, "Y")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{name} range (peak-to-peak) [mm]")
        # From zero, with headroom: a flat trend must look flat, not fill the axes.
        top = max(
            (float(np.nanmax(line.get_ydata(), initial=0.0)) for line in ax.get_lines()),
            default=1.0,
        )
        ax.set_ylim(0, 1.15 * float(top) if top > 0 else 1.0)
        ax.grid(alpha=0.3)
        if categorical:
            ax.set_xticks(range(len(cats)), cats)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"{study.title}: lateral displacement\nsolid: steady window (after the ramp and the "
        "discarded revolutions); dotted: whole run from rest",
        fontsize=10,
    )
    return fig
