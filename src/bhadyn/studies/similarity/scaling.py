"""Scaling of one case between the lab model and the field prototype by the study's rules.

Positions along the string (m from the bit) scale with the string-length ratio, WOB (N) with
c_W, rotary speed (r/min) with the quoted ratio and, beside it, the dimensional-analysis one,
friction with 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

from bhadyn.model import STUDY_ROTARY_SPEED_RATIO, BHAModel
from bhadyn.studies.similarity.ratios import study_ratios

__all__ = ["scale_case"]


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
        scaled: float = ratio**sign
        return scaled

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
