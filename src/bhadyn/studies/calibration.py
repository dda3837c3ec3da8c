"""Calibration: fit chosen model parameters to a table of measured lateral displacements.

The target table and the fitted parameters are those of
:mod:`bhadyn.studies.calibration_target`; the cases and residuals those of
:mod:`bhadyn.studies.calibration_cases`.

The fit minimises, by SciPy's bounded trust-region least squares (``least_squares``,
method ``trf``), the relative errors ``(computed − target) / target`` of X and Y over all rows.
The parameters are scaled to [0, 1] between their bounds. The objective is a simulation: it
is smooth in the parameters but carries a small numerical noise (contact events, adaptive
steps), so the Jacobian is taken by forward differences with a *large* step (5 % of each
bound interval, ``diff_step``) rather than at machine precision, and all its cases (rows ×
parameters) run as one parallel batch. A derivative-free method would need many times more
runs for three or four parameters.

Every case runs through the study runner (:mod:`bhadyn.studies.runner`): a process pool or
a Dask cluster; each case is a summary-only folder ``OUT/cases/<sha>/`` keyed by the SHA-256
of its resolved model, so an interrupted calibration resumes where it stopped and repeated
points cost nothing.

Outputs in ``OUT``: ``model.toml`` (the calibrated model, fully resolved), ``residuals.csv``
(per row: computed and target X, Y and relative errors, in both windows, and states),
``calibration.json`` (parameters, their standard errors from the Jacobian at the optimum,
the correlation matrix, the cost history, the window finding) and ``calibration.png``
(computed against target, :func:`bhadyn.plot.plot_calibration`). Ranges in mm, everything
else SI.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.io import atomic_path, save_figure, write_text
from bhadyn.jsonable import json_ready
from bhadyn.model import (
    DEFAULT_MODEL,
    BHAModel,
    ModelError,
    apply_overrides,
    dump_toml,
    model_from_dict,
    raw_model,
)
from bhadyn.plot import plot_calibration
from bhadyn.studies.calibration_cases import Evaluator, computed_at, residuals
from bhadyn.studies.calibration_target import (
    WINDOWS,
    CalibrationError,
    FitParameter,
    Target,
    load_target,
    parse_fit,
)
from bhadyn.studies.executors import DaskClient, dask_client
from bhadyn.studies.plan import override_pairs, resolved_value
from bhadyn.studies.results import StudyEvent

__all__ = [
    "DIFF_STEP",
    "LOSSES",
    "LOSS_SCALE",
    "CalibrationResult",
    "calibrate",
]

#: Loss functions of the fit (scipy.optimize.least_squares), and the soft-L1 corner: a
#: relative error of 5 %.
LOSSES = ("soft_l1", "linear")
LOSS_SCALE = 0.05

#: Forward-difference step of the Jacobian, as a fraction of each parameter's bound interval.
DIFF_STEP = 0.05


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
    #: weight of the state residuals (0: the ranges alone) and the margin they ask for
    state_weight: float = 0.0
    state_margin: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """``calibration.json``: the fit, its parameters (SI) with standard errors, the
        correlation matrix, the per-row residuals, the cost history; plain JSON values."""
        out: dict[str, Any] = json_ready(
            {
                "target": self.target.name,
                "target_source": self.target.source,
                "method": "scipy.optimize.least_squares (trf, bounded, relative residuals)",
                "loss": self.loss,
                "state_weight": self.state_weight,
                "state_margin": self.state_margin,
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
        return out


def calibrate(
    target: Target | str | Path,
    fits: Iterable[str | FitParameter],
    out: str | Path,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    x0: Mapping[str, float] | None = None,
    workers: int | None = None,
    scheduler: str | DaskClient | None = None,
    max_iterations: int = 12,
    loss: str = "linear",
    starts: int = 0,
    seed: int = 0,
    state_weight: float = 1.0,
    state_margin: float = 0.1,
    callback: Callable[[StudyEvent], None] | None = None,
    figure: bool = True,
) -> CalibrationResult:
    """Fit ``fits`` so that the model reproduces ``target``; write the outputs into ``out``.

    Parameters
    ----------
    target : a :class:`Target` or a TOML/CSV file
    fits : ``"PATH=LO:HI"`` strings or :class:`FitParameter`
    out : output folder (and the case cache)
    model : base model (default: the target's ``base``, else
        :data:`bhadyn.model.DEFAULT_MODEL`, the default of every command)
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
    state_weight : weight of the state residuals: for each row that names a motion state,
        ``state_weight`` × :func:`bhadyn.analysis.classify.state_miss` (0 when the classifier
        names the row's state) joins the residuals, so that the fit keeps the named states;
        0 fits the ranges alone. The reported mean |relative error| is over X and Y only.
    state_margin : how far inside its named state a row must be for its state residual to
        vanish, in the units of :func:`~bhadyn.analysis.classify.state_miss` (0.1 c, 10°, half
        a crossing per cycle, an octave of the sense ratio): room so that the calibrated
        model does not sit on a threshold
    """
    from scipy.optimize import least_squares

    tgt = target if isinstance(target, Target) else load_target(target)
    source = model if model is not None else (tgt.base or DEFAULT_MODEL)
    try:
        base = apply_overrides(raw_model(source), dict(tgt.set))
        if overrides:
            base = apply_overrides(base, override_pairs(overrides))
        model_from_dict(base)
    except ModelError as exc:
        raise CalibrationError(str(exc)) from None
    params = tuple(f if isinstance(f, FitParameter) else parse_fit(f, base) for f in fits)
    if not params:
        raise CalibrationError("give at least one --fit PATH=LO:HI")
    if not (math.isfinite(state_weight) and state_weight >= 0.0):
        raise CalibrationError(f"state weight {state_weight!r}; allowed: a number >= 0")
    if not (math.isfinite(state_margin) and 0.0 <= state_margin <= 1.0):
        raise CalibrationError(f"state margin {state_margin!r}; allowed: 0 to 1")
    if loss not in LOSSES:
        raise CalibrationError(f"loss {loss!r}; allowed: {', '.join(LOSSES)}")
    if len({p.path for p in params}) != len(params):
        raise CalibrationError("a parameter is fitted twice")
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    base_model = model_from_dict(base)
    start = []
    for p in params:
        v = (x0 or {}).get(p.path, resolved_value(base_model, p.path, None))
        u = p.scaled(float(v)) if isinstance(v, (int, float)) else 0.5
        start.append(min(max(u, 0.0), 1.0))
    client, owned = dask_client(scheduler) if scheduler is not None else (None, False)
    ev = Evaluator(tgt, base, params, out_dir, workers, client, callback)
    history: list[dict[str, Any]] = []
    n_ranges = 2 * len(tgt.rows)  # X and Y per row; the state residuals follow
    cache: dict[tuple[float, ...], NDArray[np.float64]] = {}

    def key(u: NDArray[np.float64]) -> tuple[float, ...]:
        return tuple(round(float(x), 12) for x in u)

    def batch(points: list[NDArray[np.float64]]) -> list[NDArray[np.float64]]:
        todo = [u for u in points if key(u) not in cache]
        if todo:
            for u, sums in zip(todo, ev.summaries(todo), strict=True):
                cache[key(u)] = residuals(sums, tgt, state_weight, state_margin)
        return [cache[key(u)] for u in points]

    def record(u: NDArray[np.float64], r: NDArray[np.float64], **extra: Any) -> dict[str, Any]:
        """A point's line of the history or the scan: the parameters (SI), ``extra``, the
        ranges' mean |relative error| and, with named states, their residual."""
        entry = {
            **{p.path: p.value(float(x)) for p, x in zip(params, u, strict=True)},
            **extra,
            "mean_abs_relative_error": float(np.mean(np.abs(r[:n_ranges]))),
        }
        if r.size > n_ranges:
            entry["state_residual"] = float(np.sum(r[n_ranges:]))
        return entry

    def fun(u: NDArray[np.float64]) -> NDArray[np.float64]:
        r = batch([u])[0]
        history.append(record(u, r))
        return r

    def jac(u: NDArray[np.float64]) -> NDArray[np.float64]:
        steps = []
        for j in range(len(params)):
            h = DIFF_STEP if u[j] + DIFF_STEP <= 1.0 else -DIFF_STEP
            e = np.array(u, dtype=float)
            e[j] += h
            steps.append((e, h))
        results = batch([np.asarray(u, dtype=float)] + [e for e, _ in steps])
        r0 = results[0]
        return np.column_stack([(r - r0) / h for r, (_, h) in zip(results[1:], steps, strict=True)])

    def cost(r: NDArray[np.float64]) -> float:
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
            for point, res, point_cost in zip(points, results, costs, strict=True):
                scan.append(record(point, res, cost=point_cost))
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
    # the uncertainty is that of the ranges: the state residuals are 0 at a point that keeps
    # the named states, and their jumps would pass for a steep, well-determined objective
    r = cache[key(u_best)][:n_ranges]
    J = J[:n_ranges]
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
        state_weight=state_weight,
        state_margin=state_margin,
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
            c = computed_at(summary, row, w)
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
    write_text(
        out / "model.toml",
        f"# calibrated by bhadyn calibrate on {result.target.name}; see calibration.json\n"
        + dump_toml(result.model),
    )
    write_text(out / "calibration.json", json.dumps(result.to_dict(), indent=2) + "\n")
    keys = list(result.rows[0]) if result.rows else []
    with atomic_path(out / "residuals.csv") as tmp, tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for row in result.rows:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    if figure and result.rows:
        save_figure(plot_calibration(result), out / "calibration.png", 130)
