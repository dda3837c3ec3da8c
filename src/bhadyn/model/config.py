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
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from bhadyn.model.units import UnitError, to_si

__all__ = [
    "BHA",
    "BHAModel",
    "Boundary",
    "Bow",
    "Damping",
    "Eccentricity",
    "Fluid",
    "MATERIALS",
    "Material",
    "ModelError",
    "Numerics",
    "Operation",
    "Section",
    "Solver",
    "Wellbore",
    "apply_overrides",
    "default_model",
    "dump_toml",
    "load_model",
    "model_from_dict",
    "parse_override",
]

#: Standard gravity, m/s².
GRAVITY = 9.80665


def _quantity(unit: str) -> BeforeValidator:
    """A pydantic pre-validator turning a number or unit string into a float in ``unit``."""

    def convert(value: Any) -> Any:
        if value is None:
            return None
        try:
            return to_si(value, unit)
        except UnitError as exc:
            raise ValueError(str(exc)) from None

    return BeforeValidator(convert)


Length = Annotated[float, _quantity("m")]
Density = Annotated[float, _quantity("kg/m^3")]
Pressure = Annotated[float, _quantity("Pa")]
Force = Annotated[float, _quantity("N")]
Time = Annotated[float, _quantity("s")]
Angle = Annotated[float, _quantity("rad")]
AnglePerLength = Annotated[float, _quantity("rad/m")]
Speed = Annotated[float, _quantity("m/s")]
StiffnessPerLength = Annotated[float, _quantity("N/m^2")]
DampingPerLength = Annotated[float, _quantity("N*s/m^2")]
Frequency = Annotated[float, _quantity("1/s")]
RotarySpeedRPM = Annotated[float, _quantity("rpm")]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True)


class Material(_Frozen):
    """An isotropic elastic material (SI: kg/m³, Pa)."""

    density: Density = Field(gt=0, description="kg/m³")
    youngs_modulus: Pressure = Field(gt=0, description="Pa")
    poisson_ratio: float = Field(ge=0.0, lt=0.5)

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


#: Built-in materials; a model may add its own under ``[materials.NAME]``.
MATERIALS: dict[str, Material] = {
    "steel": Material(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.30),
    "nonmagnetic_steel": Material(density=8000.0, youngs_modulus=193e9, poisson_ratio=0.29),
    "aluminium": Material(density=2800.0, youngs_modulus=72e9, poisson_ratio=0.33),
    "pmma": Material(density=1200.0, youngs_modulus=3e9, poisson_ratio=0.47),
}


class Section(_Frozen):
    """One piece of the BHA (m). ``contact_diameter`` is the OD that meets the wall."""

    kind: Literal["bit", "collar", "stabiliser", "tubular"] = "collar"
    name: str | None = None
    length: Length = Field(gt=0, description="m")
    outer_diameter: Length = Field(gt=0, description="m")
    inner_diameter: Length = Field(default=0.0, ge=0, description="m")
    material: str = "steel"
    contact_diameter: Length | None = Field(default=None, gt=0, description="m")

    @model_validator(mode="after")
    def _check(self) -> Section:
        if self.inner_diameter >= self.outer_diameter:
            raise ValueError(
                f"inner_diameter {self.inner_diameter} m must be smaller than "
                f"outer_diameter {self.outer_diameter} m"
            )
        if self.contact_diameter is not None and self.contact_diameter < self.outer_diameter:
            raise ValueError(
                f"contact_diameter {self.contact_diameter} m must not be smaller than "
                f"outer_diameter {self.outer_diameter} m"
            )
        return self

    @property
    def wall_contact_diameter(self) -> float:
        """Diameter that touches the wellbore, m."""
        return self.outer_diameter if self.contact_diameter is None else self.contact_diameter

    @property
    def area(self) -> float:
        """Cross-section area, m²."""
        return math.pi / 4.0 * (self.outer_diameter**2 - self.inner_diameter**2)

    @property
    def second_moment(self) -> float:
        """Second moment of area about a diameter, m⁴."""
        return math.pi / 64.0 * (self.outer_diameter**4 - self.inner_diameter**4)


class BHA(_Frozen):
    """The string, as sections from the bit upward."""

    sections: tuple[Section, ...] = Field(min_length=1)

    @property
    def length(self) -> float:
        """Total length, m."""
        return sum(sec.length for sec in self.sections)


class Wellbore(_Frozen):
    """The hole: diameter (m), inclination (rad, 0 vertical, π/2 horizontal), wall contact."""

    diameter: Length = Field(gt=0, description="m")
    inclination: Angle = Field(default=math.pi / 2, ge=0.0, le=math.pi, description="rad")
    friction: float = Field(default=0.2, ge=0.0, le=5.0, description="Coulomb coefficient")
    contact_stiffness: StiffnessPerLength = Field(default=5e4, gt=0, description="N/m²")
    contact_damping: DampingPerLength = Field(default=5.0, ge=0, description="N·s/m²")
    friction_velocity: Speed = Field(default=1e-3, gt=0, description="regularisation, m/s")


class Fluid(_Frozen):
    """Drilling fluid (kg/m³); density 0 means air. Drag: ½ ρ C_d D |v| v per unit length."""

    density: Density = Field(default=0.0, ge=0, description="kg/m³")
    added_mass_coefficient: float = Field(default=0.0, ge=0.0)
    drag_coefficient: float = Field(default=0.0, ge=0.0)


class Operation(_Frozen):
    """Rotary speed (r/min, the one non-SI field), WOB (N), start-up ramp (s)."""

    rpm: RotarySpeedRPM = Field(default=100.0, ge=0.0, le=1e5, description="r/min")
    wob: Force = Field(default=0.0, ge=0.0, description="N")
    ramp_time: Time = Field(default=0.5, ge=0.0, description="s")

    @property
    def rotary_speed(self) -> float:
        """Ω, rad/s (positive: clockwise seen from the surface)."""
        return self.rpm * 2.0 * math.pi / 60.0


class Eccentricity(_Frozen):
    """Mass eccentricity e (m) of the sections, phase (rad) at the bit, twist (rad/m).

    ``shape = "uniform"`` gives e everywhere; ``"half_sine"`` gives e·sin(π s / L). The mass
    centre of a section sits e from its geometric centre, at the angle ψ0 + twist·s in the
    section, and turns with it. Physically e is well inside the section: the model rejects
    e ≥ the outer radius. No eccentricity by default.
    """

    magnitude: Length = Field(default=0.0, ge=0.0, description="m")
    phase: Angle = Field(default=0.0, description="rad")
    twist: AnglePerLength = Field(default=0.0, description="rad/m")
    shape: Literal["uniform", "half_sine"] = "uniform"


class Bow(_Frozen):
    """Initial bend of the collar: its stress-free centreline, turning with the string (m, rad).

    The elastic force acts on the displacement from the bowed shape, K·(q − q₀(ψ)); q₀ turns
    with each section's rotation angle ψ. Shapes (offsets are in the direction ``phase``,
    measured in the section from +x at t = 0, counterclockwise seen from the surface):

    - ``"none"``: a straight collar (the default);
    - ``"half_sine"``: offset ``amplitude``·sin(π (s − start)/(end − start)) on
      [start, end], straight and on the axis line outside;
    - ``"bend"``: a local bend (a bent sub) of ``angle`` at ``position`` from the bit, the
      collar straight on both sides;
    - ``"profile"``: a measured table of rows (s, offset, phase), interpolated by a natural
      cubic spline between its first and last rows; straight (continuing the end tangents)
      outside them.
    """

    shape: Literal["none", "half_sine", "bend", "profile"] = "none"
    amplitude: Length = Field(default=0.0, ge=0.0, description="half-sine peak offset, m")
    start: Length = Field(default=0.0, ge=0.0, description="half-sine start, m from the bit")
    end: Length | None = Field(default=None, gt=0.0, description="half-sine end, m from bit")
    position: Length = Field(default=0.0, ge=0.0, description="bend position, m from the bit")
    angle: Angle = Field(default=0.0, ge=0.0, le=0.5, description="bend angle, rad")
    phase: Angle = Field(default=0.0, description="direction of the offset at t = 0, rad")
    profile: tuple[tuple[Length, Length, Angle], ...] = Field(
        default=(), description="rows of (s m, offset m, phase rad)"
    )

    @model_validator(mode="after")
    def _check(self) -> Bow:
        if self.end is not None and self.end <= self.start:
            raise ValueError(
                f"bow.end {self.end} m must be above bow.start {self.start} m"
            )
        if self.shape == "profile":
            if len(self.profile) < 2:
                raise ValueError("bow.profile needs at least two rows (s, offset, phase)")
            ss = [row[0] for row in self.profile]
            if any(b <= a for a, b in zip(ss, ss[1:], strict=False)):
                raise ValueError("bow.profile: s must increase strictly from row to row")
        return self


class Boundary(_Frozen):
    """Supports. The top is on the hole axis, axially fixed and driven in rotation."""

    top: Literal["clamped", "pinned"] = "clamped"
    bit: Literal["pinned", "free"] = "pinned"
    bit_torsion: Literal["free", "fixed"] = "free"


class Damping(_Frozen):
    """Rayleigh damping C = α M + β K; α in 1/s, β in s."""

    alpha: Frequency = Field(default=0.5, ge=0.0, description="1/s")
    beta: Time = Field(default=1e-4, ge=0.0, description="s")
    #: βK acts in the frame that turns with the string (material damping): in fixed axes it
    #: adds the circulatory stiffness −βΩ K J on the lateral pairs (J: a 90° turn).
    internal: bool = True


class Numerics(_Frozen):
    """Mesh and static-solver settings."""

    elements: int | None = Field(default=None, ge=2, le=20000)
    element_length: Length | None = Field(default=None, gt=0, description="m")
    measuring_positions: tuple[Length, ...] = (0.05, 0.1, 0.3, 1.0)
    timoshenko: bool = False
    static_tolerance: float = Field(default=1e-9, gt=0, lt=1)
    static_max_iterations: int = Field(default=200, ge=1)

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


class Solver(_Frozen):
    """Time-integration settings (s)."""

    integrator: Literal["newmark", "hht", "generalized-alpha"] = "hht"
    rho_inf: float = Field(default=0.8, ge=0.0, le=1.0)
    dt: Time = Field(default=1e-3, gt=0, description="s")
    dt_min: Time = Field(default=1e-6, gt=0, description="s")
    newton_tolerance: float = Field(default=1e-6, gt=0, lt=1)
    newton_max_iterations: int = Field(default=12, ge=1)
    output_interval: Time = Field(default=2e-3, gt=0, description="s")
    duration: Time | None = Field(default=None, gt=0, description="s")
    revolutions: float | None = Field(default=15.0, gt=0)
    transient_revolutions: float = Field(default=5.0, ge=0)


class BHAModel(_Frozen):
    """A whole model: string, materials, hole, fluid, operation, supports, numerics (SI)."""

    name: str = "model"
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

    @model_validator(mode="after")
    def _check(self) -> BHAModel:
        known = self.material_library
        for i, sec in enumerate(self.bha.sections):
            if sec.material not in known:
                raise ValueError(
                    f"bha.sections.{i}.material: unknown material {sec.material!r}; "
                    f"known: {', '.join(sorted(known))}"
                )
            if sec.wall_contact_diameter > self.wellbore.diameter * (1 + 1e-12):
                raise ValueError(
                    f"bha.sections.{i}: contact diameter {sec.wall_contact_diameter} m is wider "
                    f"than the hole (wellbore.diameter = {self.wellbore.diameter} m); allowed: "
                    f"at most the hole diameter"
                )
        total = self.bha.length
        for j, pos in enumerate(self.numerics.measuring_positions):
            if not 0.0 <= pos <= total:
                raise ValueError(
                    f"numerics.measuring_positions.{j}: {pos} m is outside the string; "
                    f"allowed: 0 to {total} m from the bit"
                )
        from bhadyn.physics.imperfections import chord_fit_problems

        problems = chord_fit_problems(self)
        if problems:
            raise ValueError("; ".join(problems))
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

    def derived(self) -> dict[str, Any]:
        """Mass, clearance, EI, buoyed weight per section and in total; the bows' largest
        offset and the eccentricity's centrifugal-to-gravity ratio (SI)."""
        from bhadyn.physics.imperfections import magnitude_note

        rows = []
        total_mass = 0.0
        total_buoyed = 0.0
        for sec in self.bha.sections:
            mat = self.material(sec)
            mass = mat.density * sec.area * sec.length
            buoyed = GRAVITY * (mat.density - self.fluid.density) * sec.area
            total_mass += mass
            total_buoyed += buoyed * sec.length
            rows.append(
                {
                    "kind": sec.kind,
                    "length_m": sec.length,
                    "mass_kg": mass,
                    "mass_per_length_kg_m": mat.density * sec.area,
                    "EI_Nm2": mat.youngs_modulus * sec.second_moment,
                    "EA_N": mat.youngs_modulus * sec.area,
                    "GJ_Nm2": mat.shear_modulus * 2.0 * sec.second_moment,
                    "radial_clearance_m": (self.wellbore.diameter - sec.wall_contact_diameter)
                    / 2.0,
                    "buoyed_weight_N_m": buoyed,
                }
            )
        return {
            "length_m": self.length,
            "mass_kg": total_mass,
            "buoyed_weight_N": total_buoyed,
            "lateral_weight_N": total_buoyed * math.sin(self.wellbore.inclination),
            "axial_weight_N": total_buoyed * math.cos(self.wellbore.inclination),
            "rotary_speed_rad_s": self.operation.rotary_speed,
            "sections": rows,
            "imperfections": magnitude_note(self),
        }


# ----- errors ---------------------------------------------------------------------------


class ModelError(ValueError):
    """Invalid model input. ``problems`` lists ``(field path, value, message)``."""

    def __init__(self, problems: list[tuple[str, Any, str]]):
        self.problems = problems
        lines = [_problem_line(path, value, msg) for path, value, msg in problems]
        super().__init__("invalid model:\n  " + "\n  ".join(lines))


def _problem_line(path: str, value: Any, msg: str) -> str:
    if not path:
        return msg
    if value is None:
        return f"{path}: {msg}"
    return f"{path}: {value!r} — {msg}"


def _allowed_keys(loc: tuple[Any, ...]) -> list[str]:
    """Field names of the model class found at ``loc`` inside a BHAModel, if any."""
    import typing

    cls: Any = BHAModel
    for part in loc:
        if isinstance(part, int):
            continue
        info = getattr(cls, "model_fields", {}).get(part)
        if info is None:
            return []
        ann = info.annotation
        for arg in (ann, *typing.get_args(ann)):
            inner = typing.get_args(arg) or (arg,)
            found = [a for a in inner if isinstance(a, type) and issubclass(a, BaseModel)]
            if found:
                cls = found[0]
                break
        else:
            return []
    return list(getattr(cls, "model_fields", {}))


def _from_validation_error(err: ValidationError) -> ModelError:
    problems = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            allowed = _allowed_keys(e["loc"][:-1])
            msg = "unknown key (not part of the model description)" + (
                f"; allowed here: {', '.join(allowed)}" if allowed else ""
            )
        value = e.get("input") if loc else None
        if isinstance(value, (dict, list)):
            value = None
        problems.append((loc, value, msg))
    return ModelError(problems)


# ----- construction ----------------------------------------------------------------------


def _lab_rig_dict() -> dict[str, Any]:
    """The laboratory rig of Li et al. (Energies 2020, 13, 925), straight and without
    imperfections: the geometry and materials the study states (docs/model.md)."""
    return {
        "name": "lab_rig",
        "bha": {
            "sections": [
                {
                    "kind": "bit",
                    "length": 0.01,
                    "outer_diameter": 0.005,
                    "contact_diameter": 0.008,
                    "material": "pmma",
                },
                {"kind": "collar", "length": 1.99, "outer_diameter": 0.005, "material": "pmma"},
            ]
        },
        "wellbore": {"diameter": 0.008, "inclination": math.pi / 2, "friction": 0.2},
        "operation": {"rpm": 100.0, "wob": 0.0},
        "boundary": {"top": "clamped", "bit": "pinned"},
    }


def model_from_dict(data: Mapping[str, Any]) -> BHAModel:
    """Validate a raw mapping (as read from TOML) into a :class:`BHAModel`.

    Raises
    ------
    ModelError
        Listing each field path, its value and what is allowed.
    """
    try:
        return BHAModel.model_validate(data)
    except ValidationError as err:
        raise _from_validation_error(err) from None


def default_model() -> BHAModel:
    """The default model: the laboratory rig of Li et al. (2020), calibrated
    (:data:`DEFAULT_MODEL`).

    >>> m = default_model()
    >>> round(m.length, 3), m.wellbore.diameter
    (2.0, 0.008)
    """
    return model_from_dict(raw_model(None))


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``"a.b.c=value"``; the value is read as a TOML literal, else kept as a string."""
    if "=" not in text:
        raise ModelError([(text, text, "an override must look like dotted.path=value")])
    path, raw = text.split("=", 1)
    path, raw = path.strip(), raw.strip()
    if not path:
        raise ModelError([(text, text, "empty dotted path before '='")])
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Return a deep copy of the raw mapping ``data`` with dotted-path values set.

    Paths are those of the model (``operation.rpm``, ``bha.sections.1.length``); list
    elements are addressed by index, and the index one past the end appends a table
    (``bows.0.shape`` on a model without bows). Paths are applied in path order.
    """
    import copy

    out = copy.deepcopy(dict(data))
    # Path order (list indices numerically), so that a table is set before what lies inside
    # it and ``bows.0`` is appended before ``bows.1``, whatever order the caller gave.
    def order(item: tuple[str, Any]) -> tuple[tuple[int, int, str], ...]:
        return tuple((0, int(p), "") if p.isdigit() else (1, 0, p) for p in item[0].split("."))

    for path, value in sorted(overrides.items(), key=order):
        parts = path.split(".")
        node: Any = out
        for depth, key in enumerate(parts[:-1]):
            if isinstance(node, list):
                if key.isdigit() and int(key) == len(node):
                    node.append({})  # one past the end appends a new table
                idx = _index(node, key, parts[: depth + 1])
                if node[idx] is None:
                    node[idx] = {}
                node = node[idx]
            else:
                if key not in node or node[key] is None:
                    node[key] = [] if parts[depth + 1].isdigit() else {}
                node = node[key]
        last = parts[-1]
        if isinstance(node, list):
            if last.isdigit() and int(last) == len(node):
                node.append(value)  # one past the end appends
            else:
                node[_index(node, last, parts)] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ModelError([(path, value, f"{'.'.join(parts[:-1])} is not a table")])
    return out


def _index(seq: list[Any], key: str, parts: list[str]) -> int:
    try:
        idx = int(key)
    except ValueError:
        raise ModelError([(".".join(parts), key, "expected a list index")]) from None
    if not -len(seq) <= idx < len(seq):
        raise ModelError(
            [(".".join(parts), idx, f"index out of range; allowed 0 to {len(seq) - 1}")]
        )
    return idx


#: Folder of the built-in model files.
MODEL_DIR = Path(__file__).parents[1] / "data" / "models"

#: The built-in models, accepted wherever a model file is (``bhadyn run li2020-rig``):
#: name → file in ``bhadyn/data/models`` (None: the straight laboratory rig, made in code).
BUILTIN_MODELS: dict[str, str | None] = {
    "lab-rig": None,
    "li2020-model": "li2020-model.toml",
    "li2020-rig": "li2020-rig.toml",
    "field-prototype": "field-prototype.toml",
}

#: The model that ``bhadyn run`` runs with no argument.
DEFAULT_MODEL = "li2020-model"


def builtin_model_dict(name: str) -> dict[str, Any]:
    """The raw mapping of a built-in model (see :data:`BUILTIN_MODELS`)."""
    if name not in BUILTIN_MODELS:
        raise ModelError(
            [("model", name, f"unknown built-in model; built-in: {', '.join(BUILTIN_MODELS)}")]
        )
    file = BUILTIN_MODELS[name]
    if file is None:
        return _lab_rig_dict()
    if not (MODEL_DIR / file).is_file():
        raise ModelError([("model", name, f"the built-in model file {file} is missing")])
    with (MODEL_DIR / file).open("rb") as fh:
        return tomllib.load(fh)


def raw_model(source: str | Path | Mapping[str, Any] | BHAModel | None = None) -> dict[str, Any]:
    """The raw mapping behind a model source: a file path, a built-in model's name, a mapping,
    a model, or None (the default model, :data:`DEFAULT_MODEL`)."""
    if source is None:
        return builtin_model_dict(DEFAULT_MODEL)
    if isinstance(source, BHAModel):
        return source.model_dump(mode="python")
    if isinstance(source, Mapping):
        return dict(source)
    path = Path(source)
    if not path.exists() and str(source) in BUILTIN_MODELS:
        return builtin_model_dict(str(source))
    if not path.exists():
        raise ModelError(
            [
                (
                    "model",
                    str(path),
                    f"file not found (nor a built-in model: {', '.join(BUILTIN_MODELS)})",
                )
            ]
        )
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError([("model", str(path), f"not valid TOML: {exc}")]) from None


def load_model(
    source: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
) -> BHAModel:
    """Load and validate a model.

    Parameters
    ----------
    source
        A TOML file, a raw mapping, an existing model, or None for the built-in laboratory rig.
    overrides
        ``{"operation.rpm": 300}`` or ``["operation.rpm=300", "wellbore.friction=0.3"]``.
    """
    data = raw_model(source)
    if overrides:
        if isinstance(overrides, Mapping):
            pairs = dict(overrides)
        else:
            pairs = dict(parse_override(o) for o in overrides)
        data = apply_overrides(data, pairs)
    return model_from_dict(data)


def _strip_none(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _strip_none(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_strip_none(v) for v in obj]
    return obj


def dump_toml(model: BHAModel) -> str:
    """The fully resolved model as TOML (SI numbers); it loads back to an equal model."""
    import tomli_w

    return tomli_w.dumps(_strip_none(model.model_dump(mode="python")))
