"""Analysis of results: trajectory metrics, motion-state classification, run summaries.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.analysis.classify import (
    DEFAULT_THRESHOLDS,
    Classification,
    MotionState,
    Thresholds,
    classify,
    classify_trajectory,
)
from bhadyn.analysis.metrics import (
    TrajectoryMetrics,
    trajectory_metrics,
)
from bhadyn.analysis.summary import (
    POSITION_METRICS,
    minimum_duration,
    position_summary,
    steady_start,
    steady_window_problem,
    summarize,
    transient_time,
    windows,
)

__all__ = [
    "Classification",
    "DEFAULT_THRESHOLDS",
    "MotionState",
    "POSITION_METRICS",
    "Thresholds",
    "TrajectoryMetrics",
    "classify",
    "classify_trajectory",
    "minimum_duration",
    "position_summary",
    "steady_start",
    "steady_window_problem",
    "summarize",
    "trajectory_metrics",
    "transient_time",
    "windows",
]
