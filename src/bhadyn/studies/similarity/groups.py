"""The dimensionless groups that govern lateral BHA dynamics, and whether a pair keeps them.

Each group is evaluated in the model (lab) and in the prototype (field); its ratio field / lab
decides the verdict: ``"preserved"`` within 1 ± :data:`PRESERVED_TOLERANCE`, else
``"distorted"``; ``"not exercised"`` when zero in both, ``"absent in one"`` when zero in exactly
one. Operating points are SI (N) except ``rpm``, in revolutions per minute.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from bhadyn.model import BHAModel
from bhadyn.studies.similarity.scales import ModelScales, centrifugal_scale, model_scales

__all__ = ["PRESERVED_TOLERANCE", "DimensionlessGroup", "Verdict", "dimensionless_groups"]

#: A group whose field / lab ratio lies within 1 ± this is called "preserved". Ten per cent is
#: the brief's threshold: tighter than any of the distortions of the rig pair (×2.7 and more),
#: looser than the 1–2 % by which its geometry departs from exact 1:43 similarity.
PRESERVED_TOLERANCE = 0.10

Verdict = Literal["preserved", "distorted", "not exercised", "absent in one"]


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

    def both(fn: Callable[[ModelScales], float]) -> tuple[float, float]:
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
            *both(lambda s: s.rotary_speed**2 * centrifugal_scale(s)),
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
