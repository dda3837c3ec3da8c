"""Analysis of results: trajectory metrics, motion-state classification, run summaries and
the verdict on one trajectory.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.analysis.classify import (
    DEFAULT_THRESHOLDS,
    Classification,
    MotionState,
    Thresholds,
    classify,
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
from bhadyn.analysis.verdict import (
    Verdict,
    classify_trajectory,
    position_verdict,
    trajectory_verdict,
)

__all__ = [
    "Classification",
    "DEFAULT_THRESHOLDS",
    "MotionState",
    "POSITION_METRICS",
    "Thresholds",
    "TrajectoryMetrics",
    "Verdict",
    "classify",
    "classify_trajectory",
    "minimum_duration",
    "position_summary",
    "position_verdict",
    "steady_start",
    "steady_window_problem",
    "summarize",
    "trajectory_metrics",
    "trajectory_verdict",
    "transient_time",
    "windows",
]
