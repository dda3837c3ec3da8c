"""Solvers: statics on the wall, modes and whirl stability, and the transient engine.

Other rooms import this room through this module; its own modules import each other
directly.
"""

from __future__ import annotations

from bhadyn.solve.buckling import BucklingResult, SectionBuckling, buckling_analysis
from bhadyn.solve.modal import ModalResult, solve_modes, whirl_stability
from bhadyn.solve.statics import SolverError, StaticResult, contact_intervals, solve_static
from bhadyn.solve.transient.control import StepPolicy
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.engine import TransientSettings, duration_of, record_run, simulate
from bhadyn.solve.transient.newton import NewtonPolicy
from bhadyn.solve.transient.output import NodeStream, stream_dtype
from bhadyn.solve.transient.scheme import GeneralizedAlpha, integrator
from bhadyn.solve.transient.solution import (
    Recorded,
    RunRecord,
    SimulationError,
    Solution,
    Status,
    Track,
)
from bhadyn.solve.transient.stats import Stats
from bhadyn.solve.wall_algebra import is_definite

__all__ = [
    "BucklingResult",
    "Drive",
    "GeneralizedAlpha",
    "ModalResult",
    "NewtonPolicy",
    "NodeStream",
    "Recorded",
    "RunRecord",
    "SectionBuckling",
    "SimulationError",
    "Solution",
    "SolverError",
    "StaticResult",
    "Stats",
    "Status",
    "StepPolicy",
    "Track",
    "TransientSettings",
    "buckling_analysis",
    "contact_intervals",
    "duration_of",
    "integrator",
    "is_definite",
    "record_run",
    "simulate",
    "solve_modes",
    "solve_static",
    "stream_dtype",
    "whirl_stability",
]
