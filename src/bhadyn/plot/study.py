"""Figures of a parameter study (:mod:`bhadyn.studies`): the grid of trajectory panels and
the ranges against the swept parameter. They read a study's cases (their summaries and
``result.nc`` files), not one result; nothing is shown.

The figures need only what :class:`StudyView` and :class:`CaseResultView` name, which
``bhadyn.studies.Study`` and ``bhadyn.studies.CaseResult`` provide: this room sits below the
studies. Lateral views are seen from the surface looking downhole (docs/model.md,
conventions); ranges are peak-to-peak in mm, positions in m from the bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from bhadyn.analysis import transient_time, windows
from bhadyn.io import load_result
from bhadyn.model import BHAModel, nearest_node, reference_for
from bhadyn.plot.base import new_figure, value_label
from bhadyn.plot.run import plot_trajectory_panel

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from bhadyn.solve import Solution

__all__ = [
    "CaseResultView",
    "CaseView",
    "StudyView",
    "plot_study_ranges",
    "plot_study_trajectories",
]


class StudyView(Protocol):
    """What the study figures read of a study."""

    @property
    def title(self) -> str:
        """What the study varies, for the figure titles."""

    @property
    def axes(self) -> tuple[tuple[str, tuple[Any, ...]], ...]:
        """The swept dotted paths and their values; empty for the position study."""

    @property
    def axis_paths(self) -> tuple[str, ...]:
        """The swept dotted paths, in order."""

    @property
    def position(self) -> float:
        """Measuring position shown in the figures of a grid study, m from the bit."""


class CaseView(Protocol):
    """What the study figures read of a planned case."""

    @property
    def values(self) -> tuple[tuple[str, Any], ...]:
        """The swept values of the case, as written in the study."""

    @property
    def model(self) -> BHAModel:
        """The case's resolved model."""


class CaseResultView(Protocol):
    """What the study figures read of a case after a study call."""

    @property
    def case(self) -> CaseView:
        """The planned case."""

    @property
    def summary(self) -> dict[str, Any] | None:
        """The case's ``summary.json`` (None: no result)."""

    @property
    def result_file(self) -> Path:
        """The case's ``result.nc``."""


def _value_text(values: Sequence[tuple[str, Any]]) -> str:
    return ", ".join(f"{p.rsplit('.', 1)[-1]} = {value_label(v)}" for p, v in values)


def _panels(
    study: StudyView, cases: Sequence[CaseResultView]
) -> list[tuple[CaseResultView, float, str]]:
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
            head = _value_text(cr.case.values)
            title = f"{head}, {s:g} m from the bit" if head else f"{s:g} m from the bit"
            panels.append((cr, s, title))
    return panels


def plot_study_trajectories(study: StudyView, cases: Sequence[CaseResultView]) -> Figure:
    """A grid of trajectory panels, one per swept value (per measuring position for a study
    without axes), each inside its clearance circle, seen from the surface (docs/model.md,
    conventions). Titles give the steady peak-to-peak ranges (mm)."""
    panels = _panels(study, cases)
    n = max(len(panels), 1)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig = new_figure(figsize=(3.3 * cols, 3.6 * rows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    loaded: dict[Path, Solution] = {}
    for ax, (cr, s, title) in zip(axes, panels, strict=False):
        if cr.result_file not in loaded:
            loaded[cr.result_file] = load_result(cr.result_file)
        sol = loaded[cr.result_file]
        t, x, y = sol.trajectory(s)
        node = nearest_node(sol.s, s)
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


def numeric(values: Sequence[Any]) -> bool:
    """Whether every value is a number (not a bool): a numeric axis, else a categorical one."""
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def range_rows(
    study: StudyView, rows: Sequence[dict[str, Any]]
) -> tuple[str, tuple[str, ...], list[dict[str, Any]], str]:
    """What a ranges figure draws from a study's ``summary.csv`` rows: the x key (the first
    axis, or ``s_m`` for a study without axes), the other axes (one line per value), the rows
    drawn (each case's row nearest the study's position, m from the bit; rows without ranges
    left out) and the x label."""
    good = [
        r for r in rows if r.get("x_range_mm") is not None or r.get("x_range_whole_mm") is not None
    ]
    if not study.axes:
        return "s_m", (), good, "measuring position from the bit [m]"
    by_case: dict[str, list[dict[str, Any]]] = {}
    for r in good:
        by_case.setdefault(r["case"], []).append(r)
    chosen = [min(rs, key=lambda r: abs(r["s_m"] - study.position)) for rs in by_case.values()]
    xkey = study.axis_paths[0]
    xlabel = f"{xkey} (at {study.position:g} m from the bit)"
    return xkey, tuple(study.axis_paths[1:]), chosen, xlabel


def plot_study_ranges(
    study: StudyView, rows: Sequence[dict[str, Any]], model: BHAModel | None = None
) -> Figure:
    """X and Y ranges (peak-to-peak, mm) against the swept parameter: the first axis (or the
    measuring position, m from the bit, for a study without axes); one line per value of the
    other axes. ``rows`` are those of the study's ``summary.csv``. The position study also
    shows the reference points of its table (:func:`bhadyn.model.reference_for` of
    ``model``). Solid lines: the steady window (after the start-up transient); dotted, open
    markers: the whole run from rest."""
    fig = new_figure(figsize=(9, 3.8), layout="constrained")
    ax_x, ax_y = fig.subplots(1, 2)
    xkey, others, chosen, xlabel = range_rows(study, rows)
    xs_all = [r[xkey] for r in chosen]
    categorical = not numeric(xs_all)
    cats = list(dict.fromkeys(value_label(v) for v in xs_all))
    lines: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in chosen:
        lines.setdefault(tuple(value_label(r[o]) for o in others), []).append(r)
    for i, (key, rs) in enumerate(lines.items()):
        rs = sorted(rs, key=lambda r: cats.index(value_label(r[xkey])) if categorical else r[xkey])
        xs = [cats.index(value_label(r[xkey])) if categorical else r[xkey] for r in rs]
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
            ref_name, table = reference_for(model)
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
