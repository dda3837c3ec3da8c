"""The statistics of a transient run, and the solver settings it ran with."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

__all__ = ["Counts", "Stats"]

StatValue = int | float | str


@dataclass(frozen=True)
class Stats(Mapping[str, StatValue]):
    """Counts, timing and settings of a run; reads as a mapping of its field names too.

    steps, rejected_steps : accepted and rejected time steps
    newton_iterations, factorisations : Newton iterations and banded LU factorisations
    wall_time_s : wall-clock time of the run, s; simulated_time_s : time reached, s
    integrator, alpha_m, alpha_f, beta, gamma : the scheme
    max_error_estimate : largest local error estimate of an accepted step, as a share of the
        clearance; error_tolerance : the tolerance steps were held to (0: fixed steps)
    dt, dt_min, output_interval : nominal and smallest step, output interval, s
    newton_tolerance, newton_max_iterations : the Newton policy
    """

    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    factorisations: int = 0
    wall_time_s: float = 0.0
    simulated_time_s: float = 0.0
    integrator: str = ""
    alpha_m: float = 0.0
    alpha_f: float = 0.0
    beta: float = 0.0
    gamma: float = 0.0
    dt: float = 0.0
    dt_min: float = 0.0
    newton_tolerance: float = 0.0
    newton_max_iterations: int = 0
    output_interval: float = 0.0
    #: Largest local error estimate of an accepted step, relative to the clearance.
    max_error_estimate: float = 0.0
    error_tolerance: float = 0.0

    def __getitem__(self, key: str) -> StatValue:
        if key not in self._names():
            raise KeyError(key)
        value: StatValue = getattr(self, key)
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())

    @classmethod
    def _names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Stats:
        """Stats from a mapping such as a result file's ``solver_settings`` (unknown keys
        are ignored, missing ones keep their defaults).

        >>> Stats.from_mapping({"steps": 3, "other": 1})["steps"]
        3
        """
        known = set(cls._names())
        return replace(cls(), **{k: v for k, v in data.items() if k in known})


@dataclass
class Counts:
    """What a run has done so far: accepted and rejected steps, Newton iterations and
    factorisations."""

    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    factorisations: int = 0
    max_error: float = 0.0

    def accepted(self, error: float) -> None:
        """Count an accepted step and its local error estimate (share of the clearance)."""
        self.steps += 1
        self.max_error = max(self.max_error, error)

    def attempted(self, iterations: int, factorisations: int) -> None:
        """Count the work of one attempted step."""
        self.newton_iterations += iterations
        self.factorisations += factorisations
