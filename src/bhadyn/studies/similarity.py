"""Similarity between a laboratory model and its field prototype (docs/similarity.md).

Two things live here, kept apart on purpose:

1. **The study's rules** (Li et al., Energies 2020, 13, 925 [1]_): length ratio
   :math:`\\lambda = l_p / l_m`, WOB ratio :math:`c_W = \\lambda^2 E_p / E_m`, friction ratio 1
   and a *quoted* rotary-speed ratio of 0.25. They map the rig's test matrix (docs/model.md,
   reference studies) to its
   field column.
2. **Dimensional analysis** of the pair: the dimensionless groups that govern the lateral
   dynamics, their value in each model, and whether the pair preserves them or distorts them.

Conventions
-----------
- Subscript ``p`` is the prototype (field), ``m`` the model (laboratory); every ratio is
  prototype / model ("field / lab").
- The *characteristic section* of a string is its longest ``collar`` section (else its longest
  section); its outer diameter ``d``, material (``E``, ``ρ``) and radial clearance
  ``c = (D - d) / 2`` to the hole diameter ``D`` stand for the string. ``L`` is the string length.
- ``w = g (ρ - ρ_f) A sin(inclination)`` is the lateral buoyed weight per unit length.
- All values SI (m, kg, N, Pa, s, rad) except ``rpm`` fields, in revolutions per minute as in
  :class:`bhadyn.model.config.Operation`.

The functions are pure and return frozen dataclasses; :func:`render_text` formats a report
for people and :meth:`SimilarityReport.to_dict` for JSON. Nothing here prints.

Why the quoted speed ratio is checked rather than trusted
---------------------------------------------------------
A beam's bending frequency scales as :math:`\\omega \\sim (d / L^2) \\sqrt{E / \\rho}`, so
keeping :math:`\\Omega / \\omega_1` gives

.. math::

    \\frac{\\Omega_p}{\\Omega_m} = \\frac{d_p}{d_m} \\left(\\frac{L_m}{L_p}\\right)^2
    \\sqrt{\\frac{E_p \\rho_m}{E_m \\rho_p}},

which is 0.076 for the rig pair, not 0.25. The only rate that ``l``, ``E`` and ``ρ`` can form
is :math:`\\sqrt{E/\\rho}/l` (Buckingham), which gives the same 0.076. The quoted 0.25 is
reproduced (0.248) by :math:`(l_m/l_p)(E_p \\rho_m)/(E_m \\rho_p)`, i.e. the same formula with
the square root dropped; that is our reconstruction, not something the study states, and
:math:`E/(\\rho l)` is an acceleration, not a rate. See ``docs/similarity.md``.

References
----------
.. [1] Li, Huang, Ni, Yu, Jiang, "Lateral vibration of a BHA in a horizontal well",
   Energies 2020, 13, 925 (the laboratory rig of docs/model.md, the rig and its similarity rules).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

from bhadyn.model import GRAVITY, BHAModel, Section

__all__ = [
    "PRESERVED_TOLERANCE",
    "STUDY_ROTARY_SPEED_RATIO",
    "DimensionlessGroup",
    "ModelScales",
    "SimilarityReport",
    "SpeedRule",
    "StudyRatios",
    "TableRow",
    "dimensionless_groups",
    "model_scales",
    "render_text",
    "scale_case",
    "similarity_report",
    "study_ratios",
]

#: The rotary-speed ratio field / lab that the study quotes (100 r/min in the rig ≈ 25 r/min in
#: the field, docs/model.md, reference studies–§8). Kept as quoted so that the study's field column
#: can be reproduced;
#: :class:`StudyRatios` sets it beside what dimensional analysis gives.
STUDY_ROTARY_SPEED_RATIO = 0.25

#: A group whose field / lab ratio lies within 1 ± this is called "preserved". Ten per cent is
#: the brief's threshold: tighter than any of the distortions of the rig pair (×2.7 and more),
#: looser than the 1–2 % by which its geometry departs from exact 1:43 similarity.
PRESERVED_TOLERANCE = 0.10

#: Speed ratios that agree within this relative difference count as "consistent".
SPEED_RATIO_TOLERANCE = 0.10

#: First-mode eigenvalue β₁L of a uniform Euler–Bernoulli beam, by (top, bit) support.
#: Clamped–pinned: first root of tan x = tanh x; pinned–pinned: π; clamped–free: first root of
#: cos x cosh x = −1; pinned–free has a rigid rotation, its first bending mode has the
#: clamped–pinned root. Only ratios of frequencies matter for similarity, so any consistent
#: choice would do; the bare beam (no gravity, no wall contact) keeps it comparable across pairs.
_FIRST_MODE_BETA_L: dict[tuple[str, str], float] = {
    ("clamped", "pinned"): 3.926602312047919,
    ("pinned", "pinned"): math.pi,
    ("clamped", "free"): 1.875104068711961,
    ("pinned", "free"): 3.926602312047919,
}

Verdict = Literal["preserved", "distorted", "not exercised", "absent in one"]


# ----- scales of one model -------------------------------------------------------------


@dataclass(frozen=True)
class ModelScales:
    """The characteristic quantities of one model that the similarity rules use (SI).

    Attributes
    ----------
    name : model name
    length : string length L, m
    outer_diameter : characteristic (collar) outer diameter d, m
    inner_diameter : its bore, m
    hole_diameter : wellbore diameter D, m
    clearance : radial clearance c = (D − d) / 2 of the collar, m
    youngs_modulus : E of the collar, Pa
    poisson_ratio : ν of the collar
    density : ρ of the collar, kg/m³
    fluid_density : ρ_f, kg/m³
    area : collar cross-section A, m²
    second_moment : collar second moment of area I, m⁴
    lateral_weight : w = g (ρ − ρ_f) A sin(inclination), N/m
    rpm : rotary speed, r/min
    weight_on_bit : WOB, N
    friction : wall friction coefficient
    eccentricity : mass eccentricity magnitude e, m
    contact_stiffness : wall contact stiffness per unit length K_c, N/m²
    friction_velocity : friction regularisation velocity v_ε, m/s
    first_mode_beta_l : β₁L of the bare beam for the model's supports
    """

    name: str
    length: float
    outer_diameter: float
    inner_diameter: float
    hole_diameter: float
    clearance: float
    youngs_modulus: float
    poisson_ratio: float
    density: float
    fluid_density: float
    area: float
    second_moment: float
    lateral_weight: float
    rpm: float
    weight_on_bit: float
    friction: float
    eccentricity: float
    contact_stiffness: float
    friction_velocity: float
    first_mode_beta_l: float

    @property
    def rotary_speed(self) -> float:
        """Ω, rad/s."""
        return self.rpm * 2.0 * math.pi / 60.0

    @property
    def bending_stiffness(self) -> float:
        """EI, N·m²."""
        return self.youngs_modulus * self.second_moment

    @property
    def mass_per_length(self) -> float:
        """ρA, kg/m (structural; no fluid added mass)."""
        return self.density * self.area

    @property
    def free_span(self) -> float:
        """ℓ_s = (24 EI c / w)^(1/4): lift-off distance from a bit pinned on the hole axis, m.

        The collar leaves the pinned bit, sags under its weight w and meets the wall
        tangentially at ℓ_s. On EI y⁗ = −w with y = y′ = y″ = 0 at the touch point (the part
        on the wall is straight), y″ = 0 and y = c at the bit, w ℓ_s⁴ / (24 EI) = c.
        Infinite when there is no lateral weight.
        """
        if self.lateral_weight == 0.0:
            return math.inf
        return (24.0 * self.bending_stiffness * self.clearance / self.lateral_weight) ** 0.25

    @property
    def first_bending_frequency(self) -> float:
        """ω₁ = (β₁L)² / L² · √(EI / ρA) of the bare beam, rad/s."""
        return (
            self.first_mode_beta_l**2
            / self.length**2
            * math.sqrt(self.bending_stiffness / self.mass_per_length)
        )


def _characteristic_section(model: BHAModel) -> Section:
    """Longest collar section, else longest section (the one that sags onto the wall)."""
    sections = model.bha.sections
    collars = [s for s in sections if s.kind == "collar"]
    return max(collars or sections, key=lambda s: s.length)


def model_scales(
    model: BHAModel, *, rpm: float | None = None, wob: float | None = None
) -> ModelScales:
    """Characteristic scales of ``model`` (SI; ``rpm`` in r/min, ``wob`` in N).

    ``rpm`` and ``wob`` override the model's operating point when given.

    >>> from bhadyn import default_model
    >>> s = model_scales(default_model())
    >>> round(s.clearance * 1e3, 3), round(s.length / s.outer_diameter)
    (1.5, 400)
    """
    sec = _characteristic_section(model)
    mat = model.material(sec)
    inclination = model.wellbore.inclination
    lateral_weight = GRAVITY * (mat.density - model.fluid.density) * sec.area
    lateral_weight *= abs(math.sin(inclination))
    supports = (model.boundary.top, model.boundary.bit)
    return ModelScales(
        name=model.name,
        length=model.length,
        outer_diameter=sec.outer_diameter,
        inner_diameter=sec.inner_diameter,
        hole_diameter=model.wellbore.diameter,
        clearance=(model.wellbore.diameter - sec.wall_contact_diameter) / 2.0,
        youngs_modulus=mat.youngs_modulus,
        poisson_ratio=mat.poisson_ratio,
        density=mat.density,
        fluid_density=model.fluid.density,
        area=sec.area,
        second_moment=sec.second_moment,
        lateral_weight=lateral_weight,
        rpm=model.operation.rpm if rpm is None else float(rpm),
        weight_on_bit=model.operation.wob if wob is None else float(wob),
        friction=model.wellbore.friction,
        eccentricity=model.eccentricity.magnitude,
        contact_stiffness=model.wellbore.contact_stiffness,
        friction_velocity=model.wellbore.friction_velocity,
        first_mode_beta_l=_FIRST_MODE_BETA_L[supports],
    )


# ----- the study's ratios --------------------------------------------------------------


@dataclass(frozen=True)
class StudyRatios:
    """Ratios prototype / model by the study's rules, and the speed ratio checked
    (docs/similarity.md).

    Attributes
    ----------
    length_ratio_diameter : λ_d = d_p / d_m (collar OD), the study's ``l`` for loads
    length_ratio_string : λ_L = L_p / L_m (string length), used for positions along the string
    clearance_ratio : c_p / c_m
    modulus_ratio : E_p / E_m
    density_ratio : ρ_p / ρ_m
    wob_ratio : c_W = λ_d² E_p / E_m, the study's WOB ratio (l from the diameter ratio)
    wob_ratio_string : the same with λ_L
    wob_ratio_buckling : E_p I_p L_m² / (E_m I_m L_p²), the ratio that keeps WOB L² / EI
    friction_ratio : 1 (the study's rule)
    rotary_speed_ratio_quoted : the study's quoted Ω_p / Ω_m (0.25)
    rotary_speed_ratio_reconstructed : (1/λ_d)(E_p ρ_m)/(E_m ρ_p), our reconstruction of
        how 0.25 arises (the dimensional formula without its square root)
    rotary_speed_ratio_wave : (1/λ_d) √(E_p ρ_m / (E_m ρ_p)), the only rate l, E, ρ can form
    rotary_speed_ratio_bending : ω₁ ratio, (d_p/d_m)(L_m/L_p)² √(E_p ρ_m/(E_m ρ_p)) for solid
        rods with equal supports; keeps Ω / ω₁ (dimensional analysis)
    rotary_speed_ratio_froude : √(c_m / c_p) (with equal density ratio ρ/(ρ − ρ_f)); keeps
        the centrifugal-to-gravity group Ω² c / g
    """

    length_ratio_diameter: float
    length_ratio_string: float
    clearance_ratio: float
    modulus_ratio: float
    density_ratio: float
    wob_ratio: float
    wob_ratio_string: float
    wob_ratio_buckling: float
    friction_ratio: float
    rotary_speed_ratio_quoted: float
    rotary_speed_ratio_reconstructed: float
    rotary_speed_ratio_wave: float
    rotary_speed_ratio_bending: float
    rotary_speed_ratio_froude: float

    @property
    def speed_ratio_discrepancy(self) -> float:
        """Quoted / dimensional (bending) speed ratio; 1 when they agree."""
        return self.rotary_speed_ratio_quoted / self.rotary_speed_ratio_bending

    @property
    def speed_ratio_consistent(self) -> bool:
        """Whether the quoted speed ratio matches dimensional analysis within 10 %."""
        return abs(self.speed_ratio_discrepancy - 1.0) <= SPEED_RATIO_TOLERANCE


def study_ratios(
    lab: BHAModel, field: BHAModel, *, quoted_speed_ratio: float = STUDY_ROTARY_SPEED_RATIO
) -> StudyRatios:
    """The study's similarity ratios for the pair ``lab`` (model) → ``field`` (prototype).

    Parameters
    ----------
    lab, field
        The laboratory model and the field prototype.
    quoted_speed_ratio
        The rotary-speed ratio Ω_p / Ω_m the study quotes (0.25), checked against
        dimensional analysis in the result.

    Examples
    --------
    The rig in steel instead of PMMA (same geometry, λ = 1): the WOB ratio is the modulus
    ratio and the speed that keeps Ω/ω₁ is √(E ratio / ρ ratio) times faster.

    >>> from bhadyn import default_model, load_model
    >>> lab = default_model()
    >>> steel = load_model(overrides={"bha.sections.0.material": "steel",
    ...                               "bha.sections.1.material": "steel"})
    >>> r = study_ratios(lab, steel)
    >>> round(r.wob_ratio, 6), round(r.rotary_speed_ratio_bending, 4)
    (70.0, 3.2712)
    """
    m = model_scales(lab)
    p = model_scales(field)
    lam_d = p.outer_diameter / m.outer_diameter
    lam_l = p.length / m.length
    e_ratio = p.youngs_modulus / m.youngs_modulus
    rho_ratio = p.density / m.density
    return StudyRatios(
        length_ratio_diameter=lam_d,
        length_ratio_string=lam_l,
        clearance_ratio=p.clearance / m.clearance,
        modulus_ratio=e_ratio,
        density_ratio=rho_ratio,
        wob_ratio=lam_d**2 * e_ratio,
        wob_ratio_string=lam_l**2 * e_ratio,
        wob_ratio_buckling=(p.bending_stiffness / p.length**2)
        / (m.bending_stiffness / m.length**2),
        friction_ratio=1.0,
        rotary_speed_ratio_quoted=float(quoted_speed_ratio),
        rotary_speed_ratio_reconstructed=e_ratio / rho_ratio / lam_d,
        rotary_speed_ratio_wave=math.sqrt(e_ratio / rho_ratio) / lam_d,
        rotary_speed_ratio_bending=p.first_bending_frequency / m.first_bending_frequency,
        rotary_speed_ratio_froude=math.sqrt(_centrifugal_scale(m) / _centrifugal_scale(p)),
    )


def _centrifugal_scale(s: ModelScales) -> float:
    """ρA c / w, s² — Ω² times this is the centrifugal-to-gravity group."""
    if s.lateral_weight == 0.0:
        return math.inf
    return s.mass_per_length * s.clearance / s.lateral_weight


# ----- dimensionless groups ------------------------------------------------------------


@dataclass(frozen=True)
class DimensionlessGroup:
    """One dimensionless group of the pair.

    Attributes
    ----------
    key : identifier (``"elastic"``, ``"gravity"``, …)
    name : short description
    symbol : its definition, as text
    lab, field : its value in the model and in the prototype
    ratio : field / lab, or None when it is zero in either
    verdict : ``"preserved"``, ``"distorted"``, ``"not exercised"`` (zero in both) or
        ``"absent in one"`` (zero in exactly one)
    category : ``"physical"`` or ``"numerical"`` (a model parameter the study leaves open)
    note : what the value means, or how it was evaluated
    """

    key: str
    name: str
    symbol: str
    lab: float
    field: float
    ratio: float | None
    verdict: Verdict
    category: Literal["physical", "numerical"] = "physical"
    note: str = ""

    @property
    def preserved(self) -> bool | None:
        """True if preserved, False if distorted or absent in one, None if not exercised."""
        if self.verdict == "not exercised":
            return None
        return self.verdict == "preserved"

    @property
    def statement(self) -> str:
        """The verdict in words, e.g. ``"distorted by factor 3.27"``."""
        if self.verdict == "distorted":
            assert self.ratio is not None
            return f"distorted by factor {self.ratio:.3g}"
        if self.verdict == "absent in one":
            return "absent in the lab" if self.lab == 0.0 else "absent in the field"
        return self.verdict


def _group(
    key: str,
    name: str,
    symbol: str,
    lab: float,
    fld: float,
    *,
    category: Literal["physical", "numerical"] = "physical",
    note: str = "",
) -> DimensionlessGroup:
    verdict: Verdict
    if not (math.isfinite(lab) and math.isfinite(fld)):
        # e.g. a centrifugal-to-gravity group in a vertical well (no lateral weight)
        both_inf = not math.isfinite(lab) and not math.isfinite(fld)
        ratio, verdict = None, "not exercised" if both_inf else "absent in one"
    elif lab == 0.0 and fld == 0.0:
        ratio, verdict = None, "not exercised"
    elif lab == 0.0 or fld == 0.0:
        ratio, verdict = None, "absent in one"
    else:
        ratio = fld / lab
        verdict = "preserved" if abs(ratio - 1.0) <= PRESERVED_TOLERANCE else "distorted"
    return DimensionlessGroup(key, name, symbol, lab, fld, ratio, verdict, category, note)


def _safe_div(a: float, b: float) -> float:
    return 0.0 if a == 0.0 else a / b


def dimensionless_groups(
    lab: BHAModel,
    field: BHAModel,
    *,
    lab_rpm: float | None = None,
    field_rpm: float | None = None,
    lab_wob: float | None = None,
    field_wob: float | None = None,
) -> tuple[DimensionlessGroup, ...]:
    """The groups that govern lateral BHA dynamics, evaluated for both models.

    The operating point (``*_rpm`` in r/min, ``*_wob`` in N) defaults to each model's own.

    Groups (``w`` lateral weight per length, ``c`` radial clearance, ``Ω`` rotary speed):

    - elastic: Ω / ω₁, spin over the first bending frequency of the bare beam;
    - gravity: w L⁴ / (E I c), self-weight sag of the span in clearances (up to the beam
      constant, 1/185 for clamped–pinned);
    - clearance: c / d; slenderness: L / d;
    - centrifugal: ρA c Ω² / w (= Ω² c / g horizontal in air), centrifugal force of the collar
      whirling on the clearance circle over its weight (a Froude number);
    - axial load: WOB L² / (E I) (π² at Euler buckling of a pinned–pinned span);
    - free span: ℓ_s / L = (24 / Π_gravity)^(1/4), lift-off length at the bit (a view of the
      gravity group where the motion states are measured);
    - friction: μ; torsion: GJ / EI = 1 / (1 + ν); buoyancy: ρ_f / ρ; eccentricity: e / c;
    - numerical: contact penalty w / (K_c c), the wall penetration under self-weight in
      clearances; friction regularisation v_ε / (Ω d / 2), over the surface speed.
    """
    m = model_scales(lab, rpm=lab_rpm, wob=lab_wob)
    p = model_scales(field, rpm=field_rpm, wob=field_wob)

    def both(fn: Any) -> tuple[float, float]:
        return fn(m), fn(p)

    def surface_ratio(s: ModelScales) -> float:
        speed = s.rotary_speed * s.outer_diameter / 2.0
        return math.inf if speed == 0.0 else s.friction_velocity / speed

    groups = [
        _group(
            "elastic",
            "spin over first bending frequency",
            "Ω/ω₁, ω₁ = (β₁L)²/L² √(EI/ρA)",
            *both(lambda s: s.rotary_speed / s.first_bending_frequency),
            note="bare beam, no gravity or wall contact; keeping it fixes the speed ratio",
        ),
        _group(
            "gravity",
            "self-weight sag over clearance",
            "w L⁴/(E I c)",
            *both(lambda s: s.lateral_weight * s.length**4 / (s.bending_stiffness * s.clearance)),
            note="weight against bending stiffness; scales as λ ρ_p E_m/(ρ_m E_p) if geometric",
        ),
        _group(
            "clearance",
            "radial clearance over collar OD",
            "c/d",
            *both(lambda s: s.clearance / s.outer_diameter),
        ),
        _group(
            "slenderness",
            "string length over collar OD",
            "L/d",
            *both(lambda s: s.length / s.outer_diameter),
        ),
        _group(
            "centrifugal",
            "centrifugal over gravity (Froude)",
            "ρA c Ω²/w = Ω² c/g",
            *both(lambda s: s.rotary_speed**2 * _centrifugal_scale(s)),
            note="collar whirling on the clearance circle; Ω² c/g when horizontal in air",
        ),
        _group(
            "axial_load",
            "WOB over bending stiffness",
            "W L²/(E I)",
            *both(lambda s: s.weight_on_bit * s.length**2 / s.bending_stiffness),
            note=f"at WOB {m.weight_on_bit:.4g} N (lab), {p.weight_on_bit:.4g} N (field)",
        ),
        _group(
            "free_span",
            "lift-off length at the bit over string length",
            "ℓ_s/L = (24 EI c/w)^(1/4)/L",
            *both(lambda s: s.free_span / s.length),
            note="(24/Π_gravity)^(1/4): where the collar first rests on the wall",
        ),
        _group("friction", "wall friction coefficient", "μ", *both(lambda s: s.friction)),
        _group(
            "torsion",
            "torsional over bending stiffness",
            "GJ/(EI) = 1/(1+ν)",
            *both(lambda s: 1.0 / (1.0 + s.poisson_ratio)),
            note="couples the friction torque to the lateral motion",
        ),
        _group(
            "buoyancy",
            "fluid over collar density",
            "ρ_f/ρ",
            *both(lambda s: s.fluid_density / s.density),
        ),
        _group(
            "eccentricity",
            "mass eccentricity over clearance",
            "e/c",
            *both(lambda s: s.eccentricity / s.clearance),
            note="its centrifugal load over weight is (e/c) times the centrifugal group",
        ),
        _group(
            "contact_penalty",
            "wall penetration under self-weight over clearance",
            "w/(K_c c)",
            *both(lambda s: _safe_div(s.lateral_weight, s.contact_stiffness * s.clearance)),
            category="numerical",
            note="penalty parameter; keep it small and equal in both",
        ),
        _group(
            "friction_regularisation",
            "friction regularisation velocity over surface speed",
            "v_ε/(Ω d/2)",
            *both(surface_ratio),
            category="numerical",
            note="smoothing of Coulomb friction; keep it small and equal in both",
        ),
    ]
    return tuple(groups)


# ----- scaling of individual cases -----------------------------------------------------


def scale_case(
    lab: BHAModel,
    field: BHAModel,
    *,
    rpm: float | None = None,
    wob: float | None = None,
    positions: Sequence[float] | None = None,
    friction: float | None = None,
    direction: Literal["to_field", "to_lab"] = "to_field",
    quoted_speed_ratio: float = STUDY_ROTARY_SPEED_RATIO,
) -> dict[str, Any]:
    """Map a case between the lab model and the field prototype by the study's rules.

    Positions along the string scale with the string-length ratio λ_L, WOB with
    c_W = λ_d² E_p/E_m, rotary speed with the quoted 0.25 (``"to"``) and, beside it, with the
    dimensional-analysis ratio (``"to_dimensional"``), friction with 1.

    Parameters
    ----------
    lab, field
        The model and the prototype.
    rpm, wob, positions, friction
        The case on the source side (r/min, N, m from the bit, –); each defaults to the
        source model's own value.
    direction
        ``"to_field"`` maps lab values to field equivalents, ``"to_lab"`` the reverse.

    Returns
    -------
    dict
        Keys ``direction``, ``from``, ``to`` (model names) and one entry per quantity
        (``positions_m``, ``weight_on_bit_N``, ``rpm``, ``friction``), each with ``from``,
        ``to``, ``factor`` (to / from) and ``rule``; ``rpm`` also has ``to_dimensional`` and
        ``factor_dimensional``.

    Examples
    --------
    >>> from bhadyn import default_model
    >>> lab = default_model()
    >>> scale_case(lab, lab, rpm=300)["rpm"]["to"]
    75.0
    """
    if direction not in ("to_field", "to_lab"):
        raise ValueError(f"direction must be 'to_field' or 'to_lab', got {direction!r}")
    r = study_ratios(lab, field, quoted_speed_ratio=quoted_speed_ratio)
    source = lab if direction == "to_field" else field
    target = field if direction == "to_field" else lab
    sign = 1.0 if direction == "to_field" else -1.0

    def factor(ratio: float) -> float:
        return ratio**sign

    rpm_in = source.operation.rpm if rpm is None else float(rpm)
    wob_in = source.operation.wob if wob is None else float(wob)
    pos_in = tuple(source.numerics.measuring_positions if positions is None else positions)
    mu_in = source.wellbore.friction if friction is None else float(friction)

    f_pos = factor(r.length_ratio_string)
    f_wob = factor(r.wob_ratio)
    f_rpm = factor(r.rotary_speed_ratio_quoted)
    f_rpm_dim = factor(r.rotary_speed_ratio_bending)
    f_mu = factor(r.friction_ratio)
    return {
        "direction": direction,
        "from": source.name,
        "to": target.name,
        "positions_m": {
            "from": [float(x) for x in pos_in],
            "to": [float(x) * f_pos for x in pos_in],
            "factor": f_pos,
            "rule": "string-length ratio L_p/L_m",
        },
        "weight_on_bit_N": {
            "from": wob_in,
            "to": wob_in * f_wob,
            "factor": f_wob,
            "rule": "c_W = (d_p/d_m)² E_p/E_m",
        },
        "rpm": {
            "from": rpm_in,
            "to": rpm_in * f_rpm,
            "factor": f_rpm,
            "rule": "the study's quoted ratio (not dimensionally consistent)",
            "to_dimensional": rpm_in * f_rpm_dim,
            "factor_dimensional": f_rpm_dim,
            "rule_dimensional": "keeps Ω/ω₁: (d_p/d_m)(L_m/L_p)² √(E_p ρ_m/(E_m ρ_p))",
        },
        "friction": {
            "from": mu_in,
            "to": mu_in * f_mu,
            "factor": f_mu,
            "rule": "friction ratio 1",
        },
    }


# ----- the report ----------------------------------------------------------------------


@dataclass(frozen=True)
class TableRow:
    """One one-factor study of docs/model.md, reference studies with its field column computed.

    Attributes
    ----------
    study : ``"position"``, ``"rpm"``, ``"wob"`` or ``"friction"``
    label : heading in the table
    unit : unit of the values (``m``, ``r/min``, ``N`` or ``-``)
    lab : model values
    field : field equivalents by the study's rules
    field_dimensional : field equivalents by dimensional analysis, where they differ: rpm
        keeping Ω/ω₁, positions keeping s/ℓ_s (the fraction of the free span at the bit)
    rule : how the field values were obtained
    """

    study: str
    label: str
    unit: str
    lab: tuple[float, ...]
    field: tuple[float, ...]
    field_dimensional: tuple[float, ...] | None
    rule: str


@dataclass(frozen=True)
class SpeedRule:
    """A candidate rotary-speed ratio and what it does to the speed-dependent groups.

    Attributes
    ----------
    name : the rule
    ratio : Ω_p / Ω_m
    field_rpm : field speed for the lab model's speed, r/min
    elastic_ratio : field / lab of Ω/ω₁ under this rule
    centrifugal_ratio : field / lab of Ω² c/g under this rule
    """

    name: str
    ratio: float
    field_rpm: float
    elastic_ratio: float
    centrifugal_ratio: float


@dataclass(frozen=True)
class SimilarityReport:
    """Everything :func:`similarity_report` finds about a model/prototype pair."""

    lab: ModelScales
    field: ModelScales
    ratios: StudyRatios
    groups: tuple[DimensionlessGroup, ...]
    table: tuple[TableRow, ...]
    speed_rules: tuple[SpeedRule, ...]
    notes: tuple[str, ...] = ()

    def group(self, key: str) -> DimensionlessGroup:
        """The group called ``key``."""
        for g in self.groups:
            if g.key == key:
                return g
        raise KeyError(f"no group {key!r}; known: {', '.join(g.key for g in self.groups)}")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready mapping (SI; ``rpm`` in r/min)."""
        out = asdict(self)
        for side in ("lab", "field"):
            s: ModelScales = getattr(self, side)
            out[side].update(
                rotary_speed=s.rotary_speed,
                bending_stiffness=s.bending_stiffness,
                mass_per_length=s.mass_per_length,
                first_bending_frequency=s.first_bending_frequency,
            )
        out["ratios"].update(
            speed_ratio_discrepancy=self.ratios.speed_ratio_discrepancy,
            speed_ratio_consistent=self.ratios.speed_ratio_consistent,
        )
        for raw, g in zip(out["groups"], self.groups, strict=True):
            raw["statement"] = g.statement
        return _jsonable(out)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def similarity_report(
    lab: BHAModel,
    field: BHAModel,
    *,
    rpms: Sequence[float] = (100.0, 300.0, 500.0, 700.0),
    wobs: Sequence[float] = (0.0, 0.23, 0.46, 0.69),
    positions: Sequence[float] = (0.05, 0.1, 0.3, 1.0),
    frictions: Sequence[float] = (0.1, 0.2, 0.3, 0.4),
    quoted_speed_ratio: float = STUDY_ROTARY_SPEED_RATIO,
) -> SimilarityReport:
    """Ratios, dimensionless groups and the docs/model.md, reference studies table with its field
    column.

    Parameters
    ----------
    lab, field
        The laboratory model and the field prototype.
    rpms, wobs, positions, frictions
        The lab values of the four one-factor studies (r/min, N, m from the bit, –); the
        defaults are docs/model.md, reference studies.
    quoted_speed_ratio
        The study's rotary-speed ratio (0.25).

    Notes
    -----
    Groups are evaluated at each model's own operating point. When both models have WOB 0,
    the axial-load group is evaluated at the first nonzero ``wobs`` entry and its field
    equivalent by c_W, so that the group says whether c_W keeps WOB L²/EI.

    Examples
    --------
    >>> from bhadyn import default_model
    >>> rep = similarity_report(default_model(), default_model())
    >>> rep.group("gravity").verdict, rep.ratios.speed_ratio_consistent
    ('preserved', False)
    """
    r = study_ratios(lab, field, quoted_speed_ratio=quoted_speed_ratio)
    notes: list[str] = []

    lab_wob = field_wob = None
    if lab.operation.wob == 0.0 and field.operation.wob == 0.0:
        nonzero = [float(w) for w in wobs if w != 0.0]
        if nonzero:
            lab_wob = nonzero[0]
            field_wob = lab_wob * r.wob_ratio
            notes.append(
                f"Both models have WOB 0; the axial-load group is evaluated at {lab_wob:.4g} N "
                f"(lab) and its c_W equivalent {field_wob / 1e3:.4g} kN (field)."
            )
    groups = dimensionless_groups(lab, field, lab_wob=lab_wob, field_wob=field_wob)

    m = model_scales(lab)
    p = model_scales(field)
    span_ratio = p.free_span / m.free_span
    table = (
        TableRow(
            "position",
            "measuring position",
            "m",
            tuple(float(x) for x in positions),
            tuple(float(x) * r.length_ratio_string for x in positions),
            tuple(float(x) * span_ratio for x in positions),
            f"× L_p/L_m = {r.length_ratio_string:.4g}; × {span_ratio:.4g} keeps s/ℓ_s",
        ),
        TableRow(
            "rpm",
            "rotary speed",
            "r/min",
            tuple(float(x) for x in rpms),
            tuple(float(x) * r.rotary_speed_ratio_quoted for x in rpms),
            tuple(float(x) * r.rotary_speed_ratio_bending for x in rpms),
            f"× {r.rotary_speed_ratio_quoted:.4g} (quoted); "
            f"× {r.rotary_speed_ratio_bending:.4g} keeps Ω/ω₁",
        ),
        TableRow(
            "wob",
            "WOB",
            "N",
            tuple(float(x) for x in wobs),
            tuple(float(x) * r.wob_ratio for x in wobs),
            None,
            f"× c_W = {r.wob_ratio:.4g}",
        ),
        TableRow(
            "friction",
            "friction coefficient",
            "-",
            tuple(float(x) for x in frictions),
            tuple(float(x) * r.friction_ratio for x in frictions),
            None,
            "× 1",
        ),
    )

    elastic = _ratio_of(groups, "elastic")
    centrifugal = _ratio_of(groups, "centrifugal")
    speed_rules = []
    for name, ratio in (
        ("quoted by the study", r.rotary_speed_ratio_quoted),
        ("keeps Ω/ω₁ (bending frequency)", r.rotary_speed_ratio_bending),
        ("keeps Ω² c/g (Froude)", r.rotary_speed_ratio_froude),
    ):
        speed_rules.append(
            SpeedRule(
                name=name,
                ratio=ratio,
                field_rpm=m.rpm * ratio,
                elastic_ratio=ratio / r.rotary_speed_ratio_bending,
                centrifugal_ratio=(ratio / r.rotary_speed_ratio_froude) ** 2,
            )
        )

    if not r.speed_ratio_consistent:
        notes.append(
            "The study's rotary-speed ratio "
            f"{r.rotary_speed_ratio_quoted:.4g} disagrees with dimensional analysis. The "
            "bending frequency scales as (d/L²)√(E/ρ), so keeping Ω/ω₁ needs "
            "Ω_p/Ω_m = (d_p/d_m)(L_m/L_p)²√(E_p ρ_m/(E_m ρ_p)) = "
            f"{r.rotary_speed_ratio_bending:.4g} ((1/λ)√(E_p ρ_m/(E_m ρ_p)) = "
            f"{r.rotary_speed_ratio_wave:.4g} with λ = d_p/d_m, the only rate l, E, ρ can "
            f"form); the quoted ratio is {r.speed_ratio_discrepancy:.3g} times that. "
            f"(1/λ)(E_p ρ_m)/(E_m ρ_p) = {r.rotary_speed_ratio_reconstructed:.4g}: the quoted "
            "value matches the formula with its square root dropped (our reconstruction)."
        )
    if elastic is not None and centrifugal is not None:
        # Π_centrifugal · Π_gravity = ρA Ω² L⁴/(EI) = (β₁L)⁴ Π_elastic², exactly.
        notes.append(
            "The speed-dependent groups are tied by Π_centrifugal·Π_gravity = (β₁L)⁴ "
            "Π_elastic², so no rotary speed keeps both Ω/ω₁ and Ω² c/g unless the gravity "
            f"group is kept; this pair distorts it by {_ratio_text(_ratio_of(groups, 'gravity'))}."
        )
    span = next(g for g in groups if g.key == "free_span")
    if span.verdict == "distorted":
        notes.append(
            f"The collar lifts off the wall ℓ_s = {m.free_span:.4g} m from the bit in the lab "
            f"and {p.free_span:.4g} m in the field (ratio {span_ratio:.4g}, not "
            f"{r.length_ratio_string:.4g}); a position scaled by the length ratio lies "
            f"{r.length_ratio_string / span_ratio:.3g} times further into the free span (the "
            "dimensional column keeps s/ℓ_s instead)."
        )
    if not math.isclose(p.rpm, m.rpm * r.rotary_speed_ratio_quoted, rel_tol=1e-9):
        notes.append(
            f"The models' own speeds ({m.rpm:.4g} and {p.rpm:.4g} r/min) are not related by "
            "the quoted ratio; the groups use the models' own speeds."
        )
    return SimilarityReport(m, p, r, groups, table, tuple(speed_rules), tuple(notes))


def _ratio_of(groups: Sequence[DimensionlessGroup], key: str) -> float | None:
    return next(g.ratio for g in groups if g.key == key)


def _ratio_text(ratio: float | None) -> str:
    return "an undefined factor" if ratio is None else f"a factor {ratio:.3g}"


# ----- text ----------------------------------------------------------------------------


def _fmt(x: float) -> str:
    if x == 0.0:
        return "0"
    return f"{x:.4g}"


def _fmt_values(values: Sequence[float], scale: float = 1.0) -> str:
    return ", ".join(_fmt(v / scale) for v in values)


def _columns(rows: Sequence[Sequence[str]], indent: str = "  ") -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in rows
    ]


def render_text(report: SimilarityReport) -> str:
    """The report as a plain-text table (for ``bhadyn scale``)."""
    m, p, r = report.lab, report.field, report.ratios
    lines = [f"Similarity: {m.name} (model, lab) -> {p.name} (prototype, field)", ""]

    lines.append("Scales")
    rows = [["quantity", "lab", "field", "field/lab"]]
    for label, a, b, scale, unit in (
        ("string length L", m.length, p.length, 1.0, "m"),
        ("collar OD d", m.outer_diameter, p.outer_diameter, 1e-3, "mm"),
        ("hole diameter D", m.hole_diameter, p.hole_diameter, 1e-3, "mm"),
        ("radial clearance c", m.clearance, p.clearance, 1e-3, "mm"),
        ("Young's modulus E", m.youngs_modulus, p.youngs_modulus, 1e9, "GPa"),
        ("density ρ", m.density, p.density, 1.0, "kg/m³"),
        ("lateral weight w", m.lateral_weight, p.lateral_weight, 1.0, "N/m"),
        ("bending stiffness EI", m.bending_stiffness, p.bending_stiffness, 1.0, "N·m²"),
        ("ω₁ bare beam", m.first_bending_frequency, p.first_bending_frequency, 1.0, "rad/s"),
        ("rotary speed", m.rpm, p.rpm, 1.0, "r/min"),
    ):
        ratio = _fmt(b / a) if a else "-"
        rows.append([label, f"{_fmt(a / scale)} {unit}", f"{_fmt(b / scale)} {unit}", ratio])
    lines += _columns(rows)

    lines += ["", "Study ratios (docs/similarity.md)"]
    rows = [
        ["length ratio λ_d = d_p/d_m (collar OD)", _fmt(r.length_ratio_diameter)],
        ["length ratio λ_L = L_p/L_m (string)", _fmt(r.length_ratio_string)],
        ["WOB ratio c_W = λ_d² E_p/E_m", _fmt(r.wob_ratio)],
        ["  with λ_L", _fmt(r.wob_ratio_string)],
        ["  keeping WOB L²/EI", _fmt(r.wob_ratio_buckling)],
        ["friction ratio", _fmt(r.friction_ratio)],
        ["rotary-speed ratio, quoted by the study", _fmt(r.rotary_speed_ratio_quoted)],
        ["  (1/λ_d)(E_p ρ_m)/(E_m ρ_p), no square root", _fmt(r.rotary_speed_ratio_reconstructed)],
        ["  (1/λ_d)√(E_p ρ_m/(E_m ρ_p)), from l, E, ρ", _fmt(r.rotary_speed_ratio_wave)],
        ["  keeping Ω/ω₁ (dimensional analysis)", _fmt(r.rotary_speed_ratio_bending)],
        ["  keeping Ω² c/g (Froude)", _fmt(r.rotary_speed_ratio_froude)],
    ]
    lines += _columns(rows)

    lines += ["", "Dimensionless groups"]
    rows = [["group", "definition", "lab", "field", "field/lab", "verdict"]]
    for g in report.groups:
        label = g.key if g.category == "physical" else f"{g.key} (numerical)"
        ratio = "-" if g.ratio is None else _fmt(g.ratio)
        rows.append([label, g.symbol, _fmt(g.lab), _fmt(g.field), ratio, g.statement])
    lines += _columns(rows)

    lines += ["", "Field equivalents (docs/model.md, reference studies)"]
    rows = [["study", "model values", "field (study's rules)", "field (dimensional)", "rule"]]
    for row in report.table:
        if row.unit == "N":
            lab_txt = f"{_fmt_values(row.lab)} N"
            fld_txt = f"{_fmt_values(row.field, 1e3)} kN"
        else:
            unit = "" if row.unit == "-" else f" {row.unit}"
            lab_txt = f"{_fmt_values(row.lab)}{unit}"
            fld_txt = f"{_fmt_values(row.field)}{unit}"
        dim_txt = "same"
        if row.field_dimensional is not None:
            dim_txt = f"{', '.join(f'{v:.3g}' for v in row.field_dimensional)} {row.unit}"
        rows.append([row.label, lab_txt, fld_txt, dim_txt, row.rule])
    lines += _columns(rows)

    lines += ["", f"Rotary-speed rules (lab at {_fmt(m.rpm)} r/min)"]
    rows = [["rule", "Ω_p/Ω_m", "field r/min", "Ω/ω₁ field/lab", "Ω²c/g field/lab"]]
    for s in report.speed_rules:
        rows.append(
            [
                s.name,
                _fmt(s.ratio),
                _fmt(s.field_rpm),
                _fmt(s.elastic_ratio),
                _fmt(s.centrifugal_ratio),
            ]
        )
    lines += _columns(rows)

    if report.notes:
        lines += ["", "Notes"]
        lines += [f"  - {n}" for n in report.notes]
    return "\n".join(lines) + "\n"
