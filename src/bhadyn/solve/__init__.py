"""Solvers: statics, modes and the transient engine.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.solve.modal import (
    ModalResult,
    solve_modes,
    whirl_stability,
)
from bhadyn.solve.simulate import (
    SimulationError,
    Solution,
    Status,
    duration_of,
    simulate,
)
from bhadyn.solve.statics import (
    SolverError,
    StaticResult,
    contact_intervals,
    solve_static,
)

__all__ = [
    "ModalResult",
    "SimulationError",
    "Solution",
    "SolverError",
    "StaticResult",
    "Status",
    "contact_intervals",
    "duration_of",
    "simulate",
    "solve_modes",
    "solve_static",
    "whirl_stability",
]
