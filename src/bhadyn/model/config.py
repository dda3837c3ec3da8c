"""Frozen, validated model description; TOML input and output; dotted-path overrides.

What a user writes is parsed once, here, into immutable pydantic models whose fields are SI
floats (m, kg/m³, Pa, N, s, rad). A unit string (``"5 mm"``, ``"30 kN"``, ``"90 deg"``) goes
through pint; a bare number is SI. ``operation.rpm`` is the one non-SI field: its bare numbers
are revolutions per minute (the name says so); the solver reads ``Operation.rotary_speed`` in
rad/s.

Sections are listed from the bit upward; axial position ``s`` is measured from the bit.
Derived quantities (areas, second moments, clearances, weights) are computed properties, never
stored fields that could disagree with the inputs.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from bhadyn.model.imperfections import Bow, Eccentricity, chord_fit_problems
from bhadyn.model.quantities import (
    GRAVITY,
    Acceleration,
    Angle,
    DampingPerLength,
    Density,
    FieldProblems,
    Force,
    Frequency,
    Frozen,
    Length,
    RotarySpeedRPM,
    Speed,
    StiffnessPerLength,
    Time,
)
from bhadyn.model.sections import BHA, MATERIALS, MAX_DIAMETER, Material, Section, buoyed_weight

__all__ = [
    "BHAModel",
    "Boundary",
    "Damping",
    "DEFAULT_ELEMENTS",
    "DEFAULT_ERROR_TOLERANCE",
    "Fluid",
    "Numerics",
    "Operation",
    "Output",
    "Solver",
    "Wellbore",
    "Window",
]


class Wellbore(Frozen):
    """The hole: diameter (m), inclination (rad, 0 vertical, π/2 horizontal), wall contact."""

    diameter: Length = Field(gt=0, le=MAX_DIAMETER, description="m")
    inclination: Angle = Field(default=math.pi / 2, ge=0.0, le=math.pi, description="rad")
    friction: float = Field(default=0.2, ge=0.0, le=5.0, description="Coulomb coefficient")
    contact_stiffness: StiffnessPerLength = Field(default=5e4, gt=0, le=1e15, description="N/m²")
    contact_damping: DampingPerLength = Field(default=5.0, ge=0, description="N·s/m²")
    friction_velocity: Speed = Field(default=1e-3, gt=0, description="regularisation, m/s")


class Fluid(Frozen):
    """Drilling fluid (kg/m³); density 0 means air. Drag: ½ ρ C_d D |v| v per unit length."""

    density: Density = Field(default=0.0, ge=0, description="kg/m³")
    added_mass_coefficient: float = Field(default=0.0, ge=0.0)
    drag_coefficient: float = Field(default=0.0, ge=0.0)


class Operation(Frozen):
    """Rotary speed (r/min, the one non-SI field), WOB (N), start-up ramp (s)."""

    rpm: RotarySpeedRPM = Field(default=100.0, ge=0.0, le=1e5, description="r/min")
    wob: Force = Field(default=0.0, ge=0.0, le=1e8, description="N")
    ramp_time: Time = Field(default=0.5, ge=0.0, description="s")

    @property
    def rotary_speed(self) -> float:
        """Ω, rad/s (positive: clockwise seen from the surface)."""
        return self.rpm * 2.0 * math.pi / 60.0


class Boundary(Frozen):
    """Supports. The top is on the hole axis, axially fixed and driven in rotation.

    ``bit``: ``pinned`` holds the bit on the hole axis (ux = uy = 0) and lets it tilt;
    ``clamped`` also holds its tilt (θx = θy = 0: a full-gauge bit held by the hole);
    ``free`` leaves it to its own wall contact. ``bit_axial``: ``free`` (default) lets the bit
    move along the hole under the WOB; ``fixed`` holds it (uz = 0), so that the WOB is a
    prestress the supports hold: it still sets the axial force and its geometric stiffness,
    but no axial load moves the string. ``bit_torsion``: ``fixed`` holds the bit's twist.
    """

    top: Literal["clamped", "pinned"] = "clamped"
    bit: Literal["pinned", "clamped", "free"] = "pinned"
    bit_axial: Literal["free", "fixed"] = "free"
    bit_torsion: Literal["free", "fixed"] = "free"


class Damping(Frozen):
    """Rayleigh damping C = α M + β K; α in 1/s, β in s."""

    alpha: Frequency = Field(default=0.5, ge=0.0, description="1/s")
    beta: Time = Field(default=1e-4, ge=0.0, description="s")
    #: βK acts in the frame that turns with the string (material damping): in fixed axes it
    #: adds the circulatory stiffness −βΩ K J on the lateral pairs (J: a 90° turn).
    internal: bool = True


class Numerics(Frozen):
    """Mesh and static-solver settings."""

    elements: int | None = Field(default=None, ge=2, le=20000)
    element_length: Length | None = Field(default=None, gt=0, description="m")
    measuring_positions: tuple[Length, ...] = (0.05, 0.1, 0.3, 1.0)
    timoshenko: bool = False
    static_tolerance: float = Field(default=1e-9, gt=0, lt=1)
    static_max_iterations: int = Field(default=200, ge=1)
    static_wall: Literal["rigid", "penalty"] = Field(
        default="rigid",
        description="wall of the static state and of the modes about it: rigid (exact gap "
        "constraint) or penalty (wellbore.contact_stiffness, the transient's wall)",
    )

    @model_validator(mode="after")
    def _check(self) -> Numerics:
        if self.elements is not None and self.element_length is not None:
            raise ValueError(
                f"give numerics.elements ({self.elements}) or numerics.element_length "
                f"({self.element_length} m), not both"
            )
        return self


#: Default number of elements when neither count nor length is given.
DEFAULT_ELEMENTS = 100


#: The default ``solver.error_tolerance``: the largest that keeps the default run's numbers
#: (ranges, means and states at the measuring positions) within 0.5 % of those of fixed 1 ms
#: steps (docs/theory.md, "Error-controlled steps").
DEFAULT_ERROR_TOLERANCE = 3e-5


class Solver(Frozen):
    """Time-integration settings (s)."""

    integrator: Literal["newmark", "hht", "generalized-alpha"] = "hht"
    rho_inf: float = Field(default=0.8, ge=0.0, le=1.0)
    dt: Time = Field(default=1e-3, gt=0, description="s")
    dt_min: Time = Field(default=1e-6, gt=0, description="s")
    newton_tolerance: float = Field(default=1e-6, gt=0, lt=1)
    newton_max_iterations: int = Field(default=12, ge=1)
    kernel: Literal["compiled", "numpy"] = Field(
        default="compiled",
        description="the step's implementation: compiled (numba) or the NumPy reference",
    )
    newton: Literal["full", "modified"] = Field(
        default="modified",
        description="full Newton, or modified Newton keeping the factors while they converge "
        "(compiled kernel only)",
    )
    error_tolerance: float | Literal["off"] = Field(
        default=DEFAULT_ERROR_TOLERANCE,
        description="local error per step held to this share of the clearance by doubling or "
        'halving the step from solver.dt; "off": fixed steps of solver.dt',
    )
    dt_max: Time | None = Field(
        default=None,
        gt=0,
        description="largest error-controlled step, s (None: the output interval)",
    )
    max_contact_change: float = Field(
        default=0.25,
        gt=0.0,
        le=1.0,
        description="share of the contact nodes that may change state in one step before "
        "it is retried at half the step",
    )
    output_interval: Time = Field(default=2e-3, gt=0, description="s")
    duration: Time | None = Field(default=None, gt=0, description="s")
    revolutions: float | None = Field(default=15.0, gt=0)

    def step_rule(self) -> str:
        """How the steps are chosen, in words (steps in s).

        >>> Solver(revolutions=15).step_rule()
        'error-controlled steps (tolerance 3e-05 of the clearance) from 0.001 s'
        >>> Solver(revolutions=15, error_tolerance="off").step_rule()
        'fixed steps of 0.001 s'
        """
        if self.error_tolerance == "off":
            return f"fixed steps of {self.dt:g} s"
        return (
            f"error-controlled steps (tolerance {self.error_tolerance:g} of the clearance) "
            f"from {self.dt:g} s"
        )

    @field_validator("error_tolerance", mode="before")
    @classmethod
    def _tolerance(cls, value: Any) -> Any:
        if isinstance(value, str) and value.strip().lower() == "off":
            return "off"
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if isinstance(value, bool) or not 0.0 < number < 1.0:
            raise ValueError(
                "allowed: a share of the clearance between 0 and 1 (exclusive), such as "
                f'{DEFAULT_ERROR_TOLERANCE:g} (the default), or "off" for fixed steps of '
                "solver.dt"
            )
        return number

    @model_validator(mode="after")
    def _check(self) -> Solver:
        if self.duration is None and self.revolutions is None:
            raise FieldProblems(
                [
                    (
                        "revolutions",
                        None,
                        "the length of a run is missing; allowed: solver.duration (s) or "
                        "solver.revolutions (turns after the ramp)",
                    )
                ]
            )
        if self.dt_min > self.dt:
            raise FieldProblems(
                [
                    (
                        "dt_min",
                        self.dt_min,
                        f"larger than solver.dt = {self.dt} s; allowed: at most solver.dt",
                    )
                ]
            )
        return self


class Output(Frozen):
    """What ``result.nc`` stores of a run; the summary and figures are the same either way.

    ``nodes``: ``"positions"`` (the default, also when absent) stores the nodes the measuring
    positions are read from; ``"all"`` every node (the full field, about ten times larger for
    the default mesh); an integer k every k-th node from the bit, the top and the measuring
    positions' nodes. ``precision``: ``"single"`` (the default) stores the velocities and the
    measuring positions' series as float32 (about 7 significant digits), ``"double"`` as
    float64. The displacements, wall forces and times that the summary, ``bhadyn classify``
    and the figures read are always float64.
    """

    nodes: Literal["positions", "all"] | Annotated[int, Field(ge=1, le=100000)] | None = None
    precision: Literal["single", "double"] | None = None


class Window(Frozen):
    """The analysis window of a run: what the summary measures, not how the run is solved.

    The steady window starts after the start-up ramp and ``transient_revolutions`` further
    revolutions; the whole-run window starts at rest (t = 0).
    """

    transient_revolutions: float = Field(
        default=5.0,
        ge=0,
        description="revolutions after the ramp discarded before the steady window",
    )


class BHAModel(Frozen):
    """A whole model: string, materials, hole, fluid, operation, supports, numerics (SI)."""

    name: str = "model"
    gravity: Acceleration = Field(
        default=GRAVITY, gt=0.0, le=100.0, description="m/s², standard gravity by default"
    )
    materials: dict[str, Material] = Field(default_factory=dict)
    bha: BHA
    wellbore: Wellbore
    fluid: Fluid = Fluid()
    operation: Operation = Operation()
    eccentricity: Eccentricity = Eccentricity()
    bows: tuple[Bow, ...] = Field(
        default=(), description="initial bends of the collar; their shapes add up"
    )
    boundary: Boundary = Boundary()
    damping: Damping = Damping()
    numerics: Numerics = Numerics()
    solver: Solver = Solver()
    window: Window = Window()
    output: Output = Output()

    @model_validator(mode="before")
    @classmethod
    def _window_from_solver(cls, data: Any) -> Any:
        """Accept the analysis window's old place, ``solver.transient_revolutions`` (older
        model files and overrides): it moves to ``window``, and wins over a
        ``window.transient_revolutions`` given beside it."""
        if isinstance(data, dict) and isinstance(data.get("solver"), dict):
            solver = dict(data["solver"])
            if "transient_revolutions" in solver:
                window = dict(data.get("window") or {})
                window["transient_revolutions"] = solver.pop("transient_revolutions")
                data = {**data, "solver": solver, "window": window}
        return data

    @model_validator(mode="after")
    def _check(self) -> BHAModel:
        problems = _cross_field_problems(self)
        if problems:
            raise FieldProblems(problems)
        return self

    # ----- derived numbers -------------------------------------------------------------
    @property
    def material_library(self) -> dict[str, Material]:
        """Built-in materials updated with the model's own."""
        return {**MATERIALS, **self.materials}

    def material(self, section: Section) -> Material:
        """The material of ``section``."""
        return self.material_library[section.material]

    @property
    def length(self) -> float:
        """String length, m."""
        return self.bha.length

    @property
    def n_elements(self) -> int:
        """Requested element count (before measuring positions add nodes)."""
        if self.numerics.elements is not None:
            return self.numerics.elements
        if self.numerics.element_length is not None:
            return max(2, math.ceil(self.length / self.numerics.element_length - 1e-9))
        return DEFAULT_ELEMENTS

    def radial_clearance(self, section: Section) -> float:
        """Radial clearance (hole diameter − contact diameter) / 2 of ``section``, m."""
        return (self.wellbore.diameter - section.wall_contact_diameter) / 2.0

    def lumped_weight(self, section: Section) -> float:
        """Buoyed weight m g (1 − ρ_f / ρ_m) of ``section``'s lumped mass, N (0 without one):
        buoyed as the component's material, whose internals displace the fluid."""
        mass = section.lumped_mass or 0.0
        return mass * self.gravity * (1.0 - self.fluid.density / self.material(section).density)

    def buoyed_weight(self, section: Section) -> float:
        """Buoyed weight per length g ρ A (1 − ρ_f / ρ_m) of ``section`` in the model's fluid,
        N/m (ρ its effective density, ρ_m its material's: the steel displaces the fluid)."""
        material = self.material(section)
        rho = section.density(material)
        return float(
            buoyed_weight(section.area, rho, self.fluid.density, self.gravity, material.density)
        )


#: Kinds of section that may be as wide as the hole (a full-gauge bit or stabiliser touches
#: the wall by design); any other section needs a clearance.
FULL_GAUGE_KINDS = ("bit", "stabiliser")
#: Most elements a mesh may have (``numerics.elements`` or the count ``element_length`` gives).
MAX_ELEMENTS = 20000

_PATH = re.compile(r"^(?P<path>[a-z_]+(?:\.[a-z0-9_]+)*): (?P<msg>.*)$", re.DOTALL)


def _cross_field_problems(m: BHAModel) -> list[tuple[str, Any, str]]:
    """What is wrong across the fields of ``m``: (field path, value, message) each (SI)."""
    out: list[tuple[str, Any, str]] = []
    known = m.material_library
    hole = m.wellbore.diameter
    for i, sec in enumerate(m.bha.sections):
        if sec.material not in known:
            out.append(
                (
                    f"bha.sections.{i}.material",
                    sec.material,
                    f"unknown material; known: {', '.join(sorted(known))}",
                )
            )
        elif (weight := sec.weight_problem(known[sec.material])) is not None:
            out.append((f"bha.sections.{i}.weight_per_length", None, weight))
        dc = sec.wall_contact_diameter
        if dc > hole * (1 + 1e-12):
            out.append(
                (
                    f"bha.sections.{i}",
                    None,
                    f"contact diameter {dc} m is wider than the hole (wellbore.diameter = "
                    f"{hole} m); allowed: at most the hole diameter",
                )
            )
        elif sec.kind not in FULL_GAUGE_KINDS and dc >= hole * (1 - 1e-12):
            out.append(
                (
                    f"bha.sections.{i}",
                    None,
                    f"a {sec.kind} with contact diameter {dc} m leaves no clearance in the hole "
                    f"(wellbore.diameter = {hole} m); allowed: less than the hole diameter "
                    f"(only a {' or '.join(FULL_GAUGE_KINDS)} may be full gauge)",
                )
            )
    total = m.bha.length
    for j, pos in enumerate(m.numerics.measuring_positions):
        if not 0.0 <= pos <= total:
            out.append(
                (
                    f"numerics.measuring_positions.{j}",
                    None,
                    f"{pos} m is outside the string; allowed: 0 to {total} m from the bit",
                )
            )
    if m.numerics.element_length is not None and m.n_elements > MAX_ELEMENTS:
        out.append(
            (
                "numerics.element_length",
                m.numerics.element_length,
                f"cuts the {total:g} m string into {m.n_elements} elements; allowed: at most "
                f"{MAX_ELEMENTS} elements (an element_length of at least "
                f"{total / MAX_ELEMENTS:.3g} m)",
            )
        )
    for text in chord_fit_problems(m.bha.sections, m.bows, m.eccentricity, hole):
        match = _PATH.match(text)
        out.append((match["path"], None, match["msg"]) if match else ("", None, text))
    return out
