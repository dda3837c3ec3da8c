"""Similarity rules and dimensional analysis for the rig / field pair (docs/model.md, the rig, §7,
§8).

Hand-derived numbers are computed here from the raw docs/model.md, the rig values (5 mm, 2 m, 3 GPa,
1200 kg/m³; 215.9 mm, 347.6 mm, 86 m, 210 GPa, 7850 kg/m³), not through the module, so that a
wrong formula in :mod:`bhadyn.studies.similarity` cannot agree with itself.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from bhadyn.model import load_model
from bhadyn.studies.similarity import (
    STUDY_ROTARY_SPEED_RATIO,
    dimensionless_groups,
    render_text,
    scale_case,
    similarity_report,
    study_ratios,
)

FIELD_FILE = Path(__file__).resolve().parents[1] / "examples" / "field_prototype.toml"
G = 9.80665  # standard gravity, m/s²

# docs/model.md, the rig, by hand
L_M, D_M, HOLE_M, E_M, RHO_M = 2.0, 0.005, 0.008, 3e9, 1200.0
L_P, D_P, HOLE_P, E_P, RHO_P = 86.0, 0.2159, 0.3476, 210e9, 7850.0
C_M, C_P = (HOLE_M - D_M) / 2, (HOLE_P - D_P) / 2
RPM_M, RPM_P = 100.0, 25.0


@pytest.fixture(scope="module")
def lab():
    # The rig without its calibrated eccentricity (the field file has none): the groups below
    # were derived by hand for a pair without eccentricity.
    return load_model("lab-rig", {"eccentricity.magnitude": 0.0})


@pytest.fixture(scope="module")
def field():
    return load_model(FIELD_FILE)


@pytest.fixture(scope="module")
def report(lab, field):
    return similarity_report(lab, field)


def _omega(rpm: float) -> float:
    return rpm * 2 * math.pi / 60


def _beta_l_clamped_pinned() -> float:
    # first root of tan x = tanh x, found numerically rather than copied from a table
    return brentq(lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5, xtol=1e-14)


def _ei(e: float, d: float) -> float:
    return e * math.pi * d**4 / 64


def _w(rho: float, d: float) -> float:
    return rho * G * math.pi * d**2 / 4


def test_field_prototype_file(field):
    assert field.name == "field_prototype"
    assert_allclose(field.length, L_P, rtol=1e-12)  # 0.43 + 85.57 m, float sum
    bit, collar = field.bha.sections
    assert bit.kind == "bit" and collar.kind == "collar"
    assert_allclose(bit.length / field.length, 0.01 / 2.0, rtol=1e-12)  # the rig's bit fraction
    assert_allclose(bit.wall_contact_diameter, HOLE_P, rtol=1e-12)
    assert_allclose(collar.outer_diameter, D_P, rtol=1e-12)
    assert_allclose(field.wellbore.diameter, HOLE_P, rtol=1e-12)
    assert_allclose(field.wellbore.inclination, math.pi / 2, rtol=1e-12)
    mat = field.material(collar)
    assert (mat.density, mat.youngs_modulus, mat.poisson_ratio) == (RHO_P, E_P, 0.3)
    assert field.boundary.top == "clamped" and field.boundary.bit == "pinned"
    assert field.operation.rpm == RPM_P
    assert_allclose(field.numerics.measuring_positions, (2.15, 4.3, 12.9, 43.0), rtol=1e-12)


def test_length_and_wob_ratios(lab, field):
    r = study_ratios(lab, field)
    assert_allclose(r.length_ratio_diameter, 43.18, rtol=1e-12)  # 215.9 / 5 exactly
    assert_allclose(r.length_ratio_string, 43.0, rtol=1e-12)  # 86 / 2 exactly
    assert_allclose(r.modulus_ratio, 70.0, rtol=1e-12)
    assert_allclose(r.density_ratio, 7850 / 1200, rtol=1e-12)
    assert_allclose(r.wob_ratio, (D_P / D_M) ** 2 * E_P / E_M, rtol=1e-12)
    assert_allclose(r.wob_ratio_string, (L_P / L_M) ** 2 * E_P / E_M, rtol=1e-12)
    # The study quotes c_W ≈ 130×10³ (two significant figures): both length ratios land within
    # 0.5 % of it (130.5×10³ from the OD, 129.4×10³ from the length).
    assert_allclose(r.wob_ratio, 130e3, rtol=5e-3)
    assert_allclose(r.wob_ratio_string, 130e3, rtol=5e-3)
    assert r.friction_ratio == 1.0


def test_speed_ratios_by_hand(lab, field):
    r = study_ratios(lab, field)
    root = math.sqrt(E_P * RHO_M / (E_M * RHO_P))
    assert_allclose(r.rotary_speed_ratio_quoted, 0.25, rtol=0)
    # bending frequency ω ∝ (d/L²)√(E/ρ) for solid rods with the same supports
    assert_allclose(r.rotary_speed_ratio_bending, (D_P / D_M) * (L_M / L_P) ** 2 * root, rtol=1e-12)
    assert_allclose(r.rotary_speed_ratio_bending, 0.07639, rtol=1e-4)
    assert_allclose(r.rotary_speed_ratio_wave, root / (D_P / D_M), rtol=1e-12)
    assert_allclose(r.rotary_speed_ratio_froude, math.sqrt(C_M / C_P), rtol=1e-12)
    # the reconstruction: drop the square root and the quoted 0.25 appears (to 1 %)
    assert_allclose(r.rotary_speed_ratio_reconstructed, root**2 / (D_P / D_M), rtol=1e-12)
    assert_allclose(r.rotary_speed_ratio_reconstructed, 0.25, rtol=1e-2)


def test_spec7_field_column(report):
    rows = {row.study: row for row in report.table}
    # Positions scale with the string-length ratio 43, which is exact; so is the quoted 0.25.
    assert_allclose(rows["position"].field, (2.15, 4.3, 12.9, 43.0), rtol=1e-12)
    assert_allclose(rows["rpm"].field, (25.0, 75.0, 125.0, 175.0), rtol=1e-12)
    assert rows["friction"].field == (0.1, 0.2, 0.3, 0.4)
    # WOB: the study quotes 0, 30, 60, 90 kN, i.e. lab N × 130×10³ rounded to 10 kN. Ours,
    # with c_W = 130.5×10³ from the OD ratio, is 30.02, 60.04, 90.06 kN: within 1 % (the
    # spread between c_W from the OD and from the length), and equal after the study's rounding.
    wob_kn = [w / 1e3 for w in rows["wob"].field]
    assert_allclose(wob_kn, (0.0, 30.0, 60.0, 90.0), rtol=1e-2, atol=1e-12)
    assert [10 * round(w / 10) for w in wob_kn] == [0, 30, 60, 90]
    # dimensional analysis gives a different field speed column
    expected_dim = [
        rpm * (D_P / D_M) * (L_M / L_P) ** 2 * math.sqrt(E_P * RHO_M / (E_M * RHO_P))
        for rpm in (100, 300, 500, 700)
    ]
    assert_allclose(rows["rpm"].field_dimensional, expected_dim, rtol=1e-12)
    # and a different position column: the same fraction of the free span at the bit
    span_ratio = ((E_P * D_P**2 * C_P / RHO_P) / (E_M * D_M**2 * C_M / RHO_M)) ** 0.25
    assert_allclose(
        rows["position"].field_dimensional,
        [s * span_ratio for s in (0.05, 0.1, 0.3, 1.0)],
        rtol=1e-12,
    )


def test_groups_by_hand(report):
    beta_l = _beta_l_clamped_pinned()
    om_m, om_p = _omega(RPM_M), _omega(RPM_P)
    ei_m, ei_p = _ei(E_M, D_M), _ei(E_P, D_P)
    w_m, w_p = _w(RHO_M, D_M), _w(RHO_P, D_P)
    w1_m = beta_l**2 / L_M**2 * math.sqrt(E_M * D_M**2 / (16 * RHO_M))  # √(EI/ρA) = d/4 √(E/ρ)
    w1_p = beta_l**2 / L_P**2 * math.sqrt(E_P * D_P**2 / (16 * RHO_P))
    wob_m = 0.23  # both models have WOB 0: evaluated at the first nonzero table pair
    wob_p = wob_m * (D_P / D_M) ** 2 * E_P / E_M
    expected = {
        "elastic": (om_m / w1_m, om_p / w1_p),
        "gravity": (
            16 * RHO_M * G * L_M**4 / (E_M * D_M**2 * C_M),
            16 * RHO_P * G * L_P**4 / (E_P * D_P**2 * C_P),
        ),
        "clearance": (C_M / D_M, C_P / D_P),
        "slenderness": (L_M / D_M, L_P / D_P),
        "centrifugal": (om_m**2 * C_M / G, om_p**2 * C_P / G),
        "axial_load": (wob_m * L_M**2 / ei_m, wob_p * L_P**2 / ei_p),
        "friction": (0.2, 0.2),
        "torsion": (1 / 1.47, 1 / 1.3),  # GJ/EI = 2G/E = 1/(1+ν), ν 0.47 (PMMA), 0.3 (steel)
        # lift-off at the pinned bit: y = w ξ³(2ℓ−ξ)/(24 EI) from the touch point, y(ℓ) = c
        "free_span": (
            (24 * ei_m * C_M / w_m) ** 0.25 / L_M,
            (24 * ei_p * C_P / w_p) ** 0.25 / L_P,
        ),
        "contact_penalty": (w_m / (5e4 * C_M), w_p / (1.4e7 * C_P)),
        "friction_regularisation": (1e-3 / (om_m * D_M / 2), 1e-2 / (om_p * D_P / 2)),
    }
    for key, (lab_value, field_value) in expected.items():
        g = report.group(key)
        # same formulas in different algebra: only rounding separates them
        assert_allclose((g.lab, g.field), (lab_value, field_value), rtol=1e-10, err_msg=key)
        assert_allclose(g.ratio, field_value / lab_value, rtol=1e-10, err_msg=key)
    # the numbers quoted in docs/similarity.md
    assert_allclose(report.group("elastic").lab, 1.375, rtol=1e-3)
    assert_allclose(report.group("elastic").ratio, 3.273, rtol=1e-3)
    assert_allclose(report.group("gravity").ratio, 3.903, rtol=1e-3)
    assert_allclose(report.group("centrifugal").ratio, 2.744, rtol=1e-3)
    assert_allclose(report.group("free_span").lab * L_M, 0.346, rtol=1e-3)
    assert_allclose(report.group("free_span").field * L_P, 10.59, rtol=1e-3)


def test_verdicts(report):
    verdicts = {g.key: g.verdict for g in report.groups}
    assert verdicts == {
        "elastic": "distorted",
        "gravity": "distorted",
        "clearance": "preserved",
        "slenderness": "preserved",
        "centrifugal": "distorted",
        "axial_load": "preserved",
        "free_span": "distorted",
        "friction": "preserved",
        "torsion": "distorted",
        "buoyancy": "not exercised",
        "eccentricity": "not exercised",
        "contact_penalty": "preserved",
        "friction_regularisation": "preserved",
    }
    assert report.group("gravity").statement == "distorted by factor 3.9"
    assert report.group("elastic").statement == "distorted by factor 3.27"
    assert report.group("eccentricity").preserved is None


def test_free_span_is_the_gravity_group(report):
    # ℓ_s/L = (24/Π_gravity)^(1/4), so the two verdicts cannot disagree
    for side in ("lab", "field"):
        span = getattr(report.group("free_span"), side)
        assert_allclose(span, (24 / getattr(report.group("gravity"), side)) ** 0.25, rtol=1e-12)


def test_group_identity(lab, field):
    # Π_centrifugal · Π_gravity = ρA Ω² L⁴ / EI = (β₁L)⁴ Π_elastic², for each model
    groups = {g.key: g for g in dimensionless_groups(lab, field)}
    b4 = _beta_l_clamped_pinned() ** 4
    for side in ("lab", "field"):
        product = getattr(groups["centrifugal"], side) * getattr(groups["gravity"], side)
        assert_allclose(product, b4 * getattr(groups["elastic"], side) ** 2, rtol=1e-10)


def test_eccentricity_absent_in_one(lab, field):
    bowed = field.model_copy(
        update={"eccentricity": field.eccentricity.model_copy(update={"magnitude": 0.005})}
    )
    g = next(g for g in dimensionless_groups(lab, bowed) if g.key == "eccentricity")
    assert g.verdict == "absent in one" and g.statement == "absent in the lab"
    assert g.ratio is None and g.preserved is False


def test_speed_disagreement_is_flagged(lab, field, report):
    r = report.ratios
    assert not r.speed_ratio_consistent
    assert_allclose(r.speed_ratio_discrepancy, 0.25 / 0.07639, rtol=1e-4)
    assert any("disagrees with dimensional analysis" in n for n in report.notes)
    text = render_text(report)
    assert "disagrees with dimensional analysis" in text
    assert "0.07639" in text and "0.2478" in text
    # a quoted ratio that agrees with dimensional analysis raises no flag
    agreeing = similarity_report(lab, field, quoted_speed_ratio=r.rotary_speed_ratio_bending)
    assert agreeing.ratios.speed_ratio_consistent
    assert not any("disagrees" in n for n in agreeing.notes)


def test_speed_rules(report):
    rules = {s.name: s for s in report.speed_rules}
    quoted = rules["quoted by the study"]
    assert_allclose(quoted.field_rpm, 25.0, rtol=1e-12)
    assert_allclose(quoted.elastic_ratio, report.group("elastic").ratio, rtol=1e-10)
    assert_allclose(quoted.centrifugal_ratio, report.group("centrifugal").ratio, rtol=1e-10)
    assert_allclose(rules["keeps Ω/ω₁ (bending frequency)"].elastic_ratio, 1.0, rtol=1e-12)
    assert_allclose(rules["keeps Ω² c/g (Froude)"].centrifugal_ratio, 1.0, rtol=1e-12)


def test_scale_case_round_trip(lab, field):
    fwd = scale_case(lab, field, rpm=300, wob=0.46, positions=(0.05, 1.0), friction=0.3)
    assert_allclose(fwd["positions_m"]["to"], (2.15, 43.0), rtol=1e-12)
    assert_allclose(fwd["weight_on_bit_N"]["to"], 0.46 * (D_P / D_M) ** 2 * 70, rtol=1e-12)
    assert_allclose(fwd["rpm"]["to"], 75.0, rtol=1e-12)
    assert fwd["friction"]["to"] == 0.3
    back = scale_case(
        lab,
        field,
        rpm=fwd["rpm"]["to"],
        wob=fwd["weight_on_bit_N"]["to"],
        positions=fwd["positions_m"]["to"],
        friction=fwd["friction"]["to"],
        direction="to_lab",
    )
    assert back["from"] == "field_prototype" and back["to"] == "lab_rig"
    assert_allclose(back["positions_m"]["to"], (0.05, 1.0), rtol=1e-12)
    assert_allclose(back["weight_on_bit_N"]["to"], 0.46, rtol=1e-12)
    assert_allclose(back["rpm"]["to"], 300.0, rtol=1e-12)
    assert back["friction"]["to"] == 0.3
    # the dimensional rule round-trips on its own
    dim = scale_case(lab, field, rpm=fwd["rpm"]["to_dimensional"], direction="to_lab")
    assert_allclose(dim["rpm"]["to_dimensional"], 300.0, rtol=1e-12)


def test_scale_case_defaults_and_errors(lab, field):
    out = scale_case(lab, field)  # the lab model's own case
    assert out["rpm"]["from"] == 100.0 and out["rpm"]["to"] == STUDY_ROTARY_SPEED_RATIO * 100
    assert_allclose(out["positions_m"]["to"], (2.15, 4.3, 12.9, 43.0), rtol=1e-12)
    rev = scale_case(lab, field, direction="to_lab")  # the field model's own case
    assert_allclose(rev["rpm"]["to"], 100.0, rtol=1e-12)
    assert_allclose(rev["positions_m"]["to"], (0.05, 0.1, 0.3, 1.0), rtol=1e-12)
    with pytest.raises(ValueError, match="direction"):
        scale_case(lab, field, direction="sideways")  # type: ignore[arg-type]


def test_identity_pair_preserves_everything(lab):
    rep = similarity_report(lab, lab)
    for g in rep.groups:
        assert g.verdict in ("preserved", "not exercised"), g.key
    assert_allclose(rep.ratios.rotary_speed_ratio_bending, 1.0, rtol=1e-12)


def test_to_dict_is_json(report):
    data = json.loads(json.dumps(report.to_dict()))
    assert data["ratios"]["speed_ratio_consistent"] is False
    assert_allclose(data["ratios"]["wob_ratio"], report.ratios.wob_ratio, rtol=1e-15)
    assert {g["key"] for g in data["groups"]} >= {"elastic", "gravity", "centrifugal"}
    assert data["groups"][0]["statement"].startswith("distorted by factor")
    assert data["lab"]["first_bending_frequency"] > 0
    assert [row["study"] for row in data["table"]] == ["position", "rpm", "wob", "friction"]


def test_render_text_table(report):
    text = render_text(report)
    assert "2.15, 4.3, 12.9, 43 m" in text
    assert "25, 75, 125, 175 r/min" in text
    assert "0, 30.02, 60.04, 90.06 kN" in text
    assert "distorted by factor 3.9" in text


def test_render_text_fits_a_terminal_width(report):
    """At 80 columns no line is wider (the wide tables go a row at a time, the notes wrap),
    and nothing is lost: the same numbers as on one line per row."""
    wide, narrow = render_text(report), render_text(report, width=80)
    assert max(len(line) for line in wide.splitlines()) > 80  # the tables, one row a line
    assert max(len(line) for line in narrow.splitlines()) <= 80
    flat = " ".join(narrow.split())
    for fragment in ("2.15, 4.3, 12.9, 43 m", "distorted by factor 3.9", "0.07639", "0.2478"):
        assert fragment in flat
    assert "disagrees with dimensional analysis" in flat
