"""Calibration: fit chosen model parameters to a table of measured lateral displacements.

A **target** is a table of rows; each row names the case (dotted-path overrides of the base
model), the measuring position (m from the bit) and the measured peak-to-peak ranges X and Y
(mm), optionally the named motion state and the measurement window (``steady`` or
``whole_run``). A **fit** is a dotted path with bounds, ``bows.0.amplitude=0:1.5 mm``.

The fit minimises, by SciPy's bounded trust-region least squares (``least_squares``,
method ``trf``), the relative errors ``(computed − target) / target`` of X and Y over all rows.
The parameters are scaled to [0, 1] between their bounds. The objective is a simulation: it
is smooth in the parameters but carries a small numerical noise (contact events, adaptive
steps), so the Jacobian is taken by forward differences with a *large* step (5 % of each
bound interval, ``diff_step``) rather than at machine precision, and all its cases (rows ×
parameters) run as one parallel batch. A derivative-free method would need many times more
runs for three or four parameters.

Every case runs through the study runner (:mod:`bhadyn.studies.sweep`): a process pool or a Dask
cluster; each case is a summary-only folder ``OUT/cases/<sha>/`` keyed by the SHA-256 of its
resolved model, so an interrupted calibration resumes where it stopped and repeated points
cost nothing.

Outputs in ``OUT``: ``model.toml`` (the calibrated model, fully resolved), ``residuals.csv``
(per row: computed and target X, Y and relative errors, in both windows, and states),
``calibration.json`` (parameters, their standard errors from the Jacobian at the optimum,
the correlation matrix, the cost history, the window finding) and ``calibration.png``
(computed against target). Ranges in mm, everything else SI.
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bhadyn.model import (
    TARGET_DIR,
    BHAModel,
    ModelError,
    apply_overrides,
    dump_toml,
    model_from_dict,
    parse_override,
    raw_model,
)
from bhadyn.studies.job import SUMMARY, json_safe
from bhadyn.studies.sweep import (
    Case,
    StudyEvent,
    _dask_client,
    _read_json,
    _resolved,
    _run_groups,
    model_digest,
)

__all__ = [
    "CalibrationError",
    "CalibrationResult",
    "FitParameter",
    "Target",
    "TargetRow",
    "calibrate",
    "load_target",
    "parse_fit",
]

#: Windows a target row may name: the steady window after the stated transient, or the
#: whole run from rest.
WINDOWS = ("steady", "whole_run")



def builtin_targets() -> list[str]:
    """Names of the built-in target tables."""
    return sorted(p.stem for p in TARGET_DIR.glob("*.toml"))


#: Loss functions of the fit (scipy.optimize.least_squares), and the soft-L1 corner: a
#: relative error of 5 %.
LOSSES = ("soft_l1", "linear")
LOSS_SCALE = 0.05

#: Forward-difference step of the Jacobian, as a fraction of each parameter's bound interval.
DIFF_STEP = 0.05


class CalibrationError(ValueError):
    """An invalid target or fit specification, or a calibration that cannot run."""


@dataclass(frozen=True)
class TargetRow:
    """One measured case: overrides, position (m from the bit), ranges (mm), state, window."""

    set: Mapping[str, Any]
    position: float
    x_range_mm: float
    y_range_mm: float
    state: str | None = None
    window: str = "steady"
    label: str = ""


@dataclass(frozen=True)
class Target:
    """A target table and the base model it refers to (None: the straight laboratory rig)."""

    name: str
    rows: tuple[TargetRow, ...]
    base: str | None = None
    source: str = ""
    #: fixed changes of the base model before fitting (the shape of the bows, the numerics)
    set: Mapping[str, Any] = field(default_factory=dict)
    title: str = ""


@dataclass(frozen=True)
class FitParameter:
    """A fitted dotted path with its bounds, in the model's SI units."""

    path: str
    low: float
    high: float

    def value(self, u: float) -> float:
        """SI value at the scaled coordinate ``u`` ∈ [0, 1]."""
        return self.low + u * (self.high - self.low)

    def scaled(self, value: float) -> float:
        return (value - self.low) / (self.high - self.low)


def _positive(name: str, value: Any, where: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise CalibrationError(f"{where}: {name} = {value!r} is not a number") from None
    if not math.isfinite(v) or v <= 0:
        raise CalibrationError(f"{where}: {name} = {value!r}; allowed: a positive number (mm)")
    return v


def _row_from_mapping(raw: Mapping[str, Any], where: str) -> TargetRow:
    known = {"set", "position", "x_range_mm", "y_range_mm", "state", "window", "label"}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise CalibrationError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}"
        )
    for key in ("position", "x_range_mm", "y_range_mm"):
        if key not in raw:
            raise CalibrationError(f"{where}: missing {key}")
    window = str(raw.get("window", "steady"))
    if window not in WINDOWS:
        raise CalibrationError(f"{where}: window = {window!r}; allowed: {', '.join(WINDOWS)}")
    sets = raw.get("set", {})
    if not isinstance(sets, Mapping):
        raise CalibrationError(f"{where}: set must be a table of dotted.path = value")
    try:
        position = float(raw["position"])
    except (TypeError, ValueError):
        raise CalibrationError(f"{where}: position = {raw['position']!r} is not a number") from None
    return TargetRow(
        set=dict(sets),
        position=position,
        x_range_mm=_positive("x_range_mm", raw["x_range_mm"], where),
        y_range_mm=_positive("y_range_mm", raw["y_range_mm"], where),
        state=raw.get("state"),
        window=window,
        label=str(raw.get("label", "")),
    )


def load_target(path: str | Path) -> Target:
    """Read a target table from TOML or CSV.

    TOML: ``[target]`` with ``name``, optional ``base`` (a model file or built-in name) and
    ``[[target.rows]]`` tables of ``position``, ``x_range_mm``, ``y_range_mm``, optional
    ``state``, ``window``, ``label`` and ``set = {"operation.rpm" = 300}``.
    CSV: a header with ``position``, ``x_range_mm``, ``y_range_mm``, optional ``state``,
    ``window``, ``label``; every other column is a dotted path of the case's overrides.
    """
    p = Path(path)
    if not p.exists() and (TARGET_DIR / f"{path}.toml").is_file():
        p = TARGET_DIR / f"{path}.toml"
    if not p.is_file():
        raise CalibrationError(
            f"target {str(p)!r}: no such file, nor a built-in target "
            f"({', '.join(builtin_targets())})"
        )
    if p.suffix.lower() == ".csv":
        with p.open(newline="") as fh:
            reader = csv.DictReader(fh)
            rows = []
            for i, rec in enumerate(reader):
                plain = {k: v for k, v in rec.items() if "." not in k and v not in ("", None)}
                sets = {k: parse_override(f"{k}={v}")[1] for k, v in rec.items() if "." in k}
                rows.append(_row_from_mapping({**plain, "set": sets}, f"{p.name} row {i + 1}"))
        return Target(name=p.stem, rows=tuple(rows), source=str(p))
    try:
        data = tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"target file {str(p)!r} is not valid TOML: {exc}") from None
    table = data.get("target")
    if not isinstance(table, Mapping) or not table.get("rows"):
        raise CalibrationError(f"{p.name}: needs a [target] table with [[target.rows]]")
    rows = tuple(
        _row_from_mapping(r, f"{p.name} target.rows.{i}") for i, r in enumerate(table["rows"])
    )
    base = table.get("base")
    if base is not None and not Path(str(base)).is_absolute() and (p.parent / base).is_file():
        base = str(p.parent / base)
    fixed = table.get("set", {})
    if not isinstance(fixed, Mapping):
        raise CalibrationError(f"{p.name}: target.set must be a table of dotted.path = value")
    return Target(
        name=str(table.get("name", p.stem)),
        rows=rows,
        base=base,
        source=str(p),
        set=dict(fixed),
        title=str(table.get("title", "")),
    )


def parse_fit(text: str, base: Mapping[str, Any]) -> FitParameter:
    """``PATH=LO:HI`` (values may carry units, ``bows.0.amplitude=0:1.5 mm``) → SI bounds.

    The bounds are resolved through the model itself, so units and validation are those of
    the field.
    """
    if "=" not in text or ":" not in text.split("=", 1)[1]:
        raise CalibrationError(f"--fit {text!r}: expected PATH=LO:HI")
    path, rng = (part.strip() for part in text.split("=", 1))
    lo_text, hi_text = (v.strip() for v in rng.split(":", 1))
    unit = ""
    for v in (lo_text, hi_text):
        parts = v.split(None, 1)
        if len(parts) == 2:
            unit = parts[1]
    bounds = []
    for v in (lo_text, hi_text):
        raw_value = v if (unit == "" or len(v.split()) == 2) else f"{v} {unit}"
        value = parse_override(f"{path}={raw_value}")[1]
        try:
            model = model_from_dict(apply_overrides(base, {path: value}))
        except ModelError as exc:
            raise CalibrationError(
                f"--fit {text!r}: bound {v!r} is not a valid model: {exc}"
            ) from None
        resolved = _resolved(model, path, None)
        if not isinstance(resolved, (int, float)) or isinstance(resolved, bool):
            raise CalibrationError(f"--fit {text!r}: {path} is not a numeric model field")
        bounds.append(float(resolved))
    lo, hi = bounds
    if not hi > lo:
        raise CalibrationError(f"--fit {text!r}: the upper bound must exceed the lower bound")
    return FitParameter(path, lo, hi)


@dataclass
class CalibrationResult:
    """A finished calibration (SI; ranges in mm)."""

    target: Target
    parameters: tuple[FitParameter, ...]
    values: dict[str, float]
    std_errors: dict[str, float]
    correlation: list[list[float]]
    model: BHAModel
    rows: list[dict[str, Any]]
    mean_abs_relative_error: dict[str, float]
    history: list[dict[str, Any]] = field(default_factory=list)
    evaluations: int = 0
    message: str = ""
    loss: str = "linear"
    #: the multi-start points (parameter values, cost, mean |relative error|), if any
    scan: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return json_safe(
            {
                "target": self.target.name,
                "target_source": self.target.source,
                "method": "scipy.optimize.least_squares (trf, bounded, relative residuals)",
                "loss": self.loss,
                "parameters": [
                    {
                        "path": p.path,
                        "low": p.low,
                        "high": p.high,
                        "value": self.values[p.path],
                        "std_error": self.std_errors.get(p.path),
                    }
                    for p in self.parameters
                ],
                "correlation": self.correlation,
                "mean_abs_relative_error": self.mean_abs_relative_error,
                "rows": self.rows,
                "history": self.history,
                "start_scan": self.scan,
                "evaluations": self.evaluations,
                "message": self.message,
            }
        )


class _Evaluator:
    """Runs batches of (parameter vector × target row) cases, cached by model digest."""

    def __init__(
        self,
        target: Target,
        base: Mapping[str, Any],
        params: Sequence[FitParameter],
        out: Path,
        workers: int | None,
        client: Any,
        callback: Callable[[StudyEvent], None] | None,
    ):
        self.target, self.base, self.params = target, base, params
        self.out, self.workers, self.client, self.callback = out, workers, client, callback
        self.runs = 0

    def model(self, u: Sequence[float], row: TargetRow | None = None) -> BHAModel:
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

    def summaries(self, points: Sequence[Sequence[float]]) -> list[list[dict[str, Any]]]:
        """The summary of each row at each point (run what is not cached)."""
        groups: dict[str, list[tuple[Any, Case, Path]]] = {}
        where: list[list[Any]] = []
        study = _Named("calibration")
        for u in points:
            dirs = []
            for i, row in enumerate(self.target.rows):
                try:
                    m = self.model(u, row)
                except ModelError as exc:
                    # a point the model forbids (a bow that no longer fits, say): no run
                    dirs.append(_Invalid(str(exc)))
                    continue
                digest = model_digest(m)
                d = self.out / "cases" / digest[:20]
                if digest not in groups:
                    groups[digest] = [
                        (study, Case(f"row{i}", tuple(row.set.items()), m, digest), d)
                    ]
                dirs.append(d)
            where.append(dirs)
        how, errors = _run_groups(groups, self.workers, self.client, False, self.callback, True)
        self.runs += sum(1 for v in how.values() if v == "run")
        out = []
        for dirs in where:
            sums = []
            for d in dirs:
                if isinstance(d, _Invalid):
                    sums.append({"status": "INVALID", "message": d.message})
                    continue
                if d in errors:
                    raise CalibrationError(f"a calibration case failed ({d}): {errors[d]}")
                sums.append(_read_json(d / SUMMARY) or {})
            out.append(sums)
        return out


@dataclass(frozen=True)
class _Named:
    name: str


@dataclass(frozen=True)
class _Invalid:
    """A (point, row) whose model is invalid: it is not run and gets the penalty residual."""

    message: str


#: Relative residual given to every row of a point whose model is invalid (a wall that the
#: trust region steps back from).
INVALID_RESIDUAL = 10.0


def _computed(summary: Mapping[str, Any], row: TargetRow, window: str) -> dict[str, Any]:
    """X, Y (mm) and state at the row's position in ``window`` of a case summary."""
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
    }


def _residuals(summaries: Sequence[Mapping[str, Any]], target: Target) -> np.ndarray:
    res = []
    for row, summary in zip(target.rows, summaries, strict=True):
        if summary.get("status") == "INVALID":
            res.extend([INVALID_RESIDUAL, INVALID_RESIDUAL])
            continue
        c = _computed(summary, row, row.window)
        for key in ("x_range_mm", "y_range_mm"):
            value = c[key]
            if value is None or not math.isfinite(float(value)):
                raise CalibrationError(f"no {key} at s = {row.position} m in a calibration case")
            res.append((float(value) - getattr(row, key)) / getattr(row, key))
    return np.asarray(res)


def calibrate(
    target: Target | str | Path,
    fits: Iterable[str | FitParameter],
    out: str | Path,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    x0: Mapping[str, float] | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    max_iterations: int = 12,
    loss: str = "linear",
    starts: int = 0,
    seed: int = 0,
    callback: Callable[[StudyEvent], None] | None = None,
    figure: bool = True,
) -> CalibrationResult:
    """Fit ``fits`` so that the model reproduces ``target``; write the outputs into ``out``.

    Parameters
    ----------
    target : a :class:`Target` or a TOML/CSV file
    fits : ``"PATH=LO:HI"`` strings or :class:`FitParameter`
    out : output folder (and the case cache)
    model : base model (default: the target's ``base``, else the straight laboratory rig)
    overrides : fixed changes of the base model (after the target's ``set``), for example
        the shapes of the bows whose amplitudes are fitted
    x0 : start values (SI) by path; default the base model's values, else mid-bounds
    workers, scheduler : as for the studies (process pool; Dask address)
    max_iterations : bound on the trust-region iterations (Jacobian evaluations)
    loss : ``"linear"`` (plain least squares, the default) or ``"soft_l1"`` (a smooth
        absolute value with a 5 % corner: about the mean |relative error|, so that one number
        the model cannot reach drags the others less; flatter, and slower to converge)
    starts : if > 0, first evaluate this many Latin-hypercube points of the bounded box (one
        parallel batch, reproducible by ``seed``) besides the start value, and start the
        trust region from the best of them: the objective of a contact problem can have
        several minima
    """
    from scipy.optimize import least_squares

    tgt = target if isinstance(target, Target) else load_target(target)
    source = model if model is not None else (tgt.base or "lab-rig")
    try:
        base = apply_overrides(raw_model(source), dict(tgt.set))
        if overrides:
            pairs = (
                dict(overrides)
                if isinstance(overrides, Mapping)
                else dict(parse_override(o) for o in overrides)
            )
            base = apply_overrides(base, pairs)
        model_from_dict(base)
    except ModelError as exc:
        raise CalibrationError(str(exc)) from None
    params = tuple(f if isinstance(f, FitParameter) else parse_fit(f, base) for f in fits)
    if not params:
        raise CalibrationError("give at least one --fit PATH=LO:HI")
    if loss not in LOSSES:
        raise CalibrationError(f"loss {loss!r}; allowed: {', '.join(LOSSES)}")
    if len({p.path for p in params}) != len(params):
        raise CalibrationError("a parameter is fitted twice")
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    base_model = model_from_dict(base)
    start = []
    for p in params:
        v = (x0 or {}).get(p.path, _resolved(base_model, p.path, None))
        u = p.scaled(float(v)) if isinstance(v, (int, float)) else 0.5
        start.append(min(max(u, 0.0), 1.0))
    client, owned = _dask_client(scheduler) if scheduler is not None else (None, False)
    ev = _Evaluator(tgt, base, params, out_dir, workers, client, callback)
    history: list[dict[str, Any]] = []
    cache: dict[tuple[float, ...], np.ndarray] = {}

    def key(u: np.ndarray) -> tuple[float, ...]:
        return tuple(round(float(x), 12) for x in u)

    def batch(points: list[np.ndarray]) -> list[np.ndarray]:
        todo = [u for u in points if key(u) not in cache]
        if todo:
            for u, sums in zip(todo, ev.summaries(todo), strict=True):
                cache[key(u)] = _residuals(sums, tgt)
        return [cache[key(u)] for u in points]

    def fun(u: np.ndarray) -> np.ndarray:
        r = batch([u])[0]
        history.append(
            {
                **{p.path: p.value(float(x)) for p, x in zip(params, u, strict=True)},
                "mean_abs_relative_error": float(np.mean(np.abs(r))),
            }
        )
        return r

    def jac(u: np.ndarray) -> np.ndarray:
        steps = []
        for j in range(len(params)):
            h = DIFF_STEP if u[j] + DIFF_STEP <= 1.0 else -DIFF_STEP
            e = np.array(u, dtype=float)
            e[j] += h
            steps.append((e, h))
        results = batch([np.asarray(u, dtype=float)] + [e for e, _ in steps])
        r0 = results[0]
        return np.column_stack([(r - r0) / h for r, (_, h) in zip(results[1:], steps, strict=True)])

    def cost(r: np.ndarray) -> float:
        if loss == "linear":
            return float(r @ r)
        z = (r / LOSS_SCALE) ** 2
        return float(np.sum(2.0 * (np.sqrt(1.0 + z) - 1.0)))

    start_u = np.asarray(start, dtype=float)
    scan: list[dict[str, Any]] = []
    try:
        if starts > 0:
            from scipy.stats import qmc

            points = [start_u, *qmc.LatinHypercube(d=len(params), seed=seed).random(starts)]
            results = batch(points)
            costs = [cost(r) for r in results]
            for u, r, c in zip(points, results, costs, strict=True):
                scan.append(
                    {
                        **{p.path: p.value(float(x)) for p, x in zip(params, u, strict=True)},
                        "cost": c,
                        "mean_abs_relative_error": float(np.mean(np.abs(r))),
                    }
                )
            start_u = np.asarray(points[int(np.argmin(costs))], dtype=float)
        sol = least_squares(
            fun,
            start_u,
            jac=jac,
            bounds=(0.0, 1.0),
            method="trf",
            x_scale=1.0,
            xtol=1e-3,
            ftol=1e-3,
            max_nfev=max_iterations,
            loss=loss,
            f_scale=LOSS_SCALE,
        )
        u_best = sol.x
        J = jac(u_best)
        best_sums = ev.summaries([u_best])[0]
    finally:
        if owned and client is not None:
            client.close()
    r = cache[key(u_best)]
    m, n = r.size, len(params)
    widths = np.array([p.high - p.low for p in params])
    std: dict[str, float] = {}
    corr = np.full((n, n), math.nan)
    try:
        dof = max(m - n, 1)
        s2 = float(r @ r) / dof
        cov_u = np.linalg.pinv(J.T @ J) * s2
        cov = cov_u * np.outer(widths, widths)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        std = {p.path: float(v) for p, v in zip(params, sd, strict=True)}
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(sd, sd)
    except np.linalg.LinAlgError:
        pass
    values = {p.path: p.value(float(x)) for p, x in zip(params, u_best, strict=True)}
    calibrated = model_from_dict(apply_overrides(apply_overrides(base, values), {"name": tgt.name}))
    rows = _row_table(tgt, best_sums)
    errors = {
        w: float(np.mean([abs(rw[f"{k}_error_{w}"]) for rw in rows for k in ("x", "y")]))
        for w in WINDOWS
        if all(rw.get(f"x_error_{w}") is not None for rw in rows)
    }
    result = CalibrationResult(
        target=tgt,
        parameters=params,
        values=values,
        std_errors=std,
        correlation=corr.tolist(),
        model=calibrated,
        rows=rows,
        mean_abs_relative_error=errors,
        history=history,
        evaluations=ev.runs,
        message=str(sol.message),
        loss=loss,
        scan=scan,
    )
    _write_outputs(result, out_dir, figure)
    return result


def _row_table(target: Target, summaries: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    rows = []
    for row, summary in zip(target.rows, summaries, strict=True):
        rec: dict[str, Any] = {
            "label": row.label,
            "set": ";".join(f"{k}={v}" for k, v in row.set.items()),
            "position_m": row.position,
            "window_fitted": row.window,
            "x_target_mm": row.x_range_mm,
            "y_target_mm": row.y_range_mm,
            "state_target": row.state,
        }
        for w in WINDOWS:
            c = _computed(summary, row, w)
            for k in ("x", "y"):
                v = c[f"{k}_range_mm"]
                rec[f"{k}_{w}_mm"] = v
                rec[f"{k}_error_{w}"] = (
                    (v - getattr(row, f"{k}_range_mm")) / getattr(row, f"{k}_range_mm")
                    if v is not None
                    else None
                )
            rec[f"state_{w}"] = c["state"]
        rows.append(rec)
    return rows


def _write_outputs(result: CalibrationResult, out: Path, figure: bool) -> None:
    (out / "model.toml").write_text(
        f"# calibrated by bhadyn calibrate on {result.target.name}; see calibration.json\n"
        + dump_toml(result.model)
    )
    (out / "calibration.json").write_text(json.dumps(result.to_dict(), indent=2) + "\n")
    keys = list(result.rows[0]) if result.rows else []
    with (out / "residuals.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for row in result.rows:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    if figure and result.rows:
        plot_calibration(result).savefig(out / "calibration.png", dpi=130)


def plot_calibration(result: CalibrationResult) -> Any:
    """Computed against target X and Y (mm), one marker per row, in the fitted window."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 4.2), layout="constrained")
    for ax, k in zip(fig.subplots(1, 2), ("x", "y"), strict=True):
        tgt = [r[f"{k}_target_mm"] for r in result.rows]
        comp = [r[f"{k}_{r['window_fitted']}_mm"] for r in result.rows]
        whole = [r[f"{k}_whole_run_mm"] for r in result.rows]
        top = max([*tgt, *(c for c in comp if c is not None), 1e-3]) * 1.15
        ax.plot([0, top], [0, top], color="0.6", lw=1)
        ax.fill_between([0, top], [0, 0.85 * top], [0, 1.15 * top], color="0.92", label="±15 %")
        ax.scatter(tgt, comp, color="C0", zorder=3, label="fitted window")
        ax.scatter(tgt, whole, color="C1", marker="x", zorder=3, label="whole run from rest")
        for r, t, c in zip(result.rows, tgt, comp, strict=True):
            ax.annotate(
                f"{r['position_m']:g} m",
                (t, c),
                fontsize=7,
                xytext=(3, 3),
                textcoords="offset points",
            )
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_xlabel(f"target {k.upper()} range, mm")
        ax.set_ylabel(f"computed {k.upper()} range, mm")
        ax.set_aspect("equal")
        ax.legend(fontsize=8, loc="upper left")
    err = result.mean_abs_relative_error
    fig.suptitle(
        f"calibration on {result.target.name}: mean |relative error| "
        + ", ".join(f"{w} {100 * v:.1f} %" for w, v in err.items())
    )
    return fig
