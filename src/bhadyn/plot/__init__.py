"""Figures (matplotlib) of results, studies and calibrations.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.plot.figures import (
    plot_campbell,
    plot_modes,
    plot_static,
    plot_timeseries,
    plot_trajectories,
    plot_trajectory_panel,
)

__all__ = [
    "plot_campbell",
    "plot_modes",
    "plot_static",
    "plot_timeseries",
    "plot_trajectories",
    "plot_trajectory_panel",
]
