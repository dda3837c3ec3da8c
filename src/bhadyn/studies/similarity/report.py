"""The similarity report of a model / prototype pair: ratios, groups, the field column.

:func:`similarity_report` maps the rig's one-factor test matrix (docs/model.md, reference
studies) to its field column by the study's rules and, beside it, by dimensional analysis, and
says in notes where the two disagree. Values SI (m, N) except ``rpm``, in revolutions per
minute; :meth:`SimilarityReport.to_dict` gives them as JSON values.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from bhadyn.jsonable import json_ready
from bhadyn.model import STUDY_ROTARY_SPEED_RATIO, BHAModel
from bhadyn.studies.similarity.groups import DimensionlessGroup, dimensionless_groups
from bhadyn.studies.similarity.ratios import StudyRatios, study_ratios
from bhadyn.studies.similarity.scales import ModelScales, model_scales

__all__ = ["SimilarityReport", "SpeedRule", "TableRow", "similarity_report"]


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
        ready: dict[str, Any] = json_ready(out)
        return ready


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
