"""The study's similarity ratios prototype / model, and its rotary-speed ratio checked.

The rules of Li et al. (Energies 2020, 13, 925): length ratio λ = l_p / l_m, WOB ratio
c_W = λ² E_p / E_m, friction ratio 1 and a *quoted* rotary-speed ratio of 0.25
(:data:`bhadyn.model.STUDY_ROTARY_SPEED_RATIO`), set beside the speed ratios dimensional analysis
gives (docs/similarity.md). Every ratio is prototype / model ("field / lab") and dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bhadyn.model import STUDY_ROTARY_SPEED_RATIO, BHAModel
from bhadyn.studies.similarity.scales import centrifugal_scale, model_scales

__all__ = ["SPEED_RATIO_TOLERANCE", "StudyRatios", "study_ratios"]

#: Speed ratios that agree within this relative difference count as "consistent".
SPEED_RATIO_TOLERANCE = 0.10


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
        rotary_speed_ratio_froude=math.sqrt(centrifugal_scale(m) / centrifugal_scale(p)),
    )
