"""Figures (matplotlib) of results, studies and calibrations.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.plot.base import (
    clearance_circle,
    new_figure,
    value_label,
)
from bhadyn.plot.calibration import (
    CalibrationView,
    plot_calibration,
)
from bhadyn.plot.run import (
    plot_timeseries,
    plot_trajectories,
    plot_trajectory_panel,
    window_text,
)
from bhadyn.plot.solve import (
    plot_campbell,
    plot_modes,
    plot_static,
)
from bhadyn.plot.study import (
    CaseResultView,
    CaseView,
    StudyView,
    plot_study_ranges,
    plot_study_trajectories,
)

__all__ = [
    "CalibrationView",
    "CaseResultView",
    "CaseView",
    "StudyView",
    "clearance_circle",
    "new_figure",
    "plot_calibration",
    "plot_campbell",
    "plot_modes",
    "plot_static",
    "plot_study_ranges",
    "plot_study_trajectories",
    "plot_timeseries",
    "plot_trajectories",
    "plot_trajectory_panel",
    "value_label",
    "window_text",
]
