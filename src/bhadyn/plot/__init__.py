"""Figures of results, studies, calibrations and motion-state maps: matplotlib figures (PNG
files) and Plotly figure dicts (the interactive figures of the HTML reports).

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
from bhadyn.plot.decimate import (
    envelope_indices,
    path_indices,
    rounded,
)
from bhadyn.plot.interactive import (
    FAILED_COLOUR,
    NOT_MEASURED_COLOUR,
    STATE_COLOURS,
    PlotlyFigure,
    SeriesData,
    orbit_figure,
    plotly_text,
    timeseries_figure,
)
from bhadyn.plot.interactive_study import (
    calibration_figures,
    study_orbit_figures,
    study_ranges_figure,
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
from bhadyn.plot.state_map import (
    CELL_FAILED,
    CELL_NOT_MEASURED,
    CELL_OK,
    MapCellView,
    StateMapView,
    axis_label,
    plot_state_map,
    state_map_figure,
)
from bhadyn.plot.study import (
    CaseResultView,
    CaseView,
    StudyView,
    plot_study_ranges,
    plot_study_trajectories,
)

__all__ = [
    "CELL_FAILED",
    "CELL_NOT_MEASURED",
    "CELL_OK",
    "FAILED_COLOUR",
    "MapCellView",
    "NOT_MEASURED_COLOUR",
    "PlotlyFigure",
    "STATE_COLOURS",
    "SeriesData",
    "StateMapView",
    "axis_label",
    "calibration_figures",
    "envelope_indices",
    "orbit_figure",
    "path_indices",
    "plot_state_map",
    "plotly_text",
    "rounded",
    "state_map_figure",
    "study_orbit_figures",
    "study_ranges_figure",
    "timeseries_figure",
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
