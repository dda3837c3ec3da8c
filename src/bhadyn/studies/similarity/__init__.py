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

Modules: :mod:`~bhadyn.studies.similarity.scales` (the scales of one model),
:mod:`~bhadyn.studies.similarity.ratios` (the study's ratios),
:mod:`~bhadyn.studies.similarity.groups` (the dimensionless groups),
:mod:`~bhadyn.studies.similarity.scaling` (one case mapped between the two),
:mod:`~bhadyn.studies.similarity.report` (the report) and
:mod:`~bhadyn.studies.similarity.render` (its text).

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

from bhadyn.model import STUDY_ROTARY_SPEED_RATIO
from bhadyn.studies.similarity.groups import (
    PRESERVED_TOLERANCE,
    DimensionlessGroup,
    Verdict,
    dimensionless_groups,
)
from bhadyn.studies.similarity.ratios import (
    SPEED_RATIO_TOLERANCE,
    StudyRatios,
    study_ratios,
)
from bhadyn.studies.similarity.render import render_text
from bhadyn.studies.similarity.report import (
    SimilarityReport,
    SpeedRule,
    TableRow,
    similarity_report,
)
from bhadyn.studies.similarity.scales import ModelScales, model_scales
from bhadyn.studies.similarity.scaling import scale_case

__all__ = [
    "PRESERVED_TOLERANCE",
    "SPEED_RATIO_TOLERANCE",
    "STUDY_ROTARY_SPEED_RATIO",
    "DimensionlessGroup",
    "ModelScales",
    "SimilarityReport",
    "SpeedRule",
    "StudyRatios",
    "TableRow",
    "Verdict",
    "dimensionless_groups",
    "model_scales",
    "render_text",
    "scale_case",
    "similarity_report",
    "study_ratios",
]
