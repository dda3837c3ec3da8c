"""Model description (bhadyn.model.config, bhadyn.model.units): units, validation messages, TOML
round trip.

Bad input must be refused before any computation with a :class:`ModelError` whose message
names the dotted field path, the value and what is allowed (issue 2, STYLE §3).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from bhadyn.model import (
    MATERIALS,
    BHAModel,
    ModelError,
    UnitError,
    default_model,
    derived_numbers,
    dump_toml,
    load_model,
    parse_override,
    raw_model,
    to_si,
)
from conftest import (
    GRAVITY,
    LAB_AREA,
    LAB_CLEARANCE,
    LAB_EI,
    LAB_HOLE,
    LAB_LENGTH,
    LAB_MASS_PER_LENGTH,
    LAB_OD,
    MATERIAL_VALUES,
    uniform_dict,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _one_line(text: str) -> str:
    """Collapse whitespace (rich wraps long lines on the terminal)."""
    return " ".join(text.split())


# ----- units -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "unit", "expected"),
    [
        ("5 mm", "m", 0.005),
        ("6.75 in", "m", 6.75 * 0.0254),
        ("30 klbf", "N", 30e3 * 0.45359237 * GRAVITY),
        ("30 kN", "N", 30e3),
        ("100 rpm", "rpm", 100.0),
        ("90 deg", "rad", math.pi / 2),
        ("10 ppg", "kg/m^3", 10 * 0.45359237 / 3.785411784e-3),
        (0.25, "m", 0.25),  # a bare number is SI
        ("0.25", "m", 0.25),
    ],
)
def test_unit_strings(text, unit, expected):
    # Exact conversion factors (inch, pound, US gallon): agree to rounding.
    assert_allclose(to_si(text, unit), expected, rtol=1e-12)


@pytest.mark.parametrize("text", ["abc mm", "5 parsnips", "5 kg", True])
def test_unreadable_quantities(text):
    with pytest.raises(UnitError):
        to_si(text, "m")


def test_parsec_is_a_length():
    # pint knows the parsec: "5 parsecs" is a (silly but valid) length, not a unit error.
    assert_allclose(to_si("5 parsecs", "m"), 5 * 3.0856775814913673e16, rtol=1e-9)


def test_units_inside_a_model():
    raw = uniform_dict(od=0.2, material="steel", hole=0.35)
    raw["bha"]["sections"][0].update(outer_diameter="6.75 in", length="30 ft")
    raw["wellbore"].update(diameter="12.25 in", inclination="60 deg")
    raw["operation"] = {"rpm": "100 rpm", "wob": "30 klbf"}
    raw["fluid"] = {"density": "10 ppg"}
    m = load_model(raw)
    sec = m.bha.sections[0]
    assert_allclose(sec.outer_diameter, 0.17145, rtol=1e-12)
    assert_allclose(sec.length, 9.144, rtol=1e-12)
    assert_allclose(m.wellbore.inclination, math.radians(60), rtol=1e-12)
    assert_allclose(m.operation.rpm, 100.0, rtol=1e-12)
    assert_allclose(m.operation.rotary_speed, 100 * 2 * math.pi / 60, rtol=1e-12)
    assert_allclose(m.operation.wob, 133446.66, rtol=1e-6)
    assert_allclose(m.fluid.density, 1198.264, rtol=1e-6)
    # "5 mm" and 0.005 give the same model.
    a = load_model(None, {"bha.sections.1.outer_diameter": "5 mm"})
    assert a == load_model(None, {"bha.sections.1.outer_diameter": 0.005})


# ----- the default model -----------------------------------------------------------------


def test_default_model_is_the_lab_rig():
    m = default_model()
    assert_allclose(m.length, LAB_LENGTH, rtol=1e-12)
    assert m.wellbore.diameter == LAB_HOLE
    assert_allclose(m.wellbore.inclination, math.pi / 2, rtol=1e-15)
    assert m.fluid.density == 0.0
    assert (m.boundary.top, m.boundary.bit) == ("clamped", "pinned")
    assert m.operation.rpm == 100.0 and m.operation.wob == 0.0
    assert m.wellbore.friction == 0.2
    bit, collar = m.bha.sections
    assert bit.kind == "bit" and bit.wall_contact_diameter == 0.008
    assert collar.outer_diameter == LAB_OD and collar.inner_diameter == 0.0
    assert MATERIALS["pmma"].model_dump() == dict(
        zip(("density", "youngs_modulus", "poisson_ratio"), MATERIAL_VALUES["pmma"], strict=True)
    )


def test_derived_numbers_of_the_lab_rig():
    d = derived_numbers(default_model())
    # By hand from docs/model.md, the rig: m = ρπd²/4 = 0.02356 kg/m, EI = Eπd⁴/64 = 0.0920 N·m².
    assert_allclose(d["mass_kg"], LAB_MASS_PER_LENGTH * LAB_LENGTH, rtol=1e-12)
    assert_allclose(d["buoyed_weight_N"], LAB_MASS_PER_LENGTH * GRAVITY * LAB_LENGTH, rtol=1e-12)
    assert_allclose(d["lateral_weight_N"], d["buoyed_weight_N"], rtol=1e-12)
    collar = d["sections"][1]
    assert_allclose(collar["EI_Nm2"], LAB_EI, rtol=1e-12)
    assert_allclose(collar["EI_Nm2"], 0.0920, rtol=1e-3)
    assert_allclose(collar["mass_per_length_kg_m"], 0.02356, rtol=1e-3)
    assert_allclose(collar["EA_N"], 3e9 * LAB_AREA, rtol=1e-12)
    assert_allclose(collar["radial_clearance_m"], LAB_CLEARANCE, rtol=1e-12)
    assert d["sections"][0]["radial_clearance_m"] == 0.0  # full-gauge bit


def test_buoyancy_reduces_the_weight():
    m = load_model(None, {"fluid.density": 1000.0})
    # w_b = g A (ρ − ρ_f): 200/1200 of the dry weight.
    assert_allclose(
        derived_numbers(m)["buoyed_weight_N"],
        derived_numbers(default_model())["buoyed_weight_N"] / 6,
        rtol=1e-12,
    )


def test_lab_rig_example_file_matches_the_builtin_straight_rig():
    path = EXAMPLES / "lab_rig.toml"
    if not path.exists():
        pytest.skip("examples/lab_rig.toml is not in the repository yet")
    assert load_model(path) == load_model("lab-rig")
    # the default model is the same rig with its calibrated bows
    default = default_model()
    assert default.bha == load_model("lab-rig").bha
    assert default.wellbore == load_model("lab-rig").wellbore


# ----- TOML round trip and overrides -----------------------------------------------------


def _roundtrip(model: BHAModel, tmp_path: Path) -> BHAModel:
    path = tmp_path / "model.toml"
    path.write_text(dump_toml(model))
    return load_model(path)


def test_toml_round_trip_of_the_default(tmp_path):
    m = default_model()
    assert _roundtrip(m, tmp_path) == m


def test_toml_round_trip_of_a_changed_model(tmp_path):
    m = load_model(
        None,
        [
            "operation.rpm=300",
            "operation.wob='0.46 N'",
            "wellbore.friction=0.3",
            "boundary.top='pinned'",
            "numerics.elements=80",
            "materials.glass={density=2500.0, youngs_modulus=7e10, poisson_ratio=0.22}",
            "bha.sections.1.material='glass'",
        ],
    )
    assert m.operation.wob == 0.46 and m.materials["glass"].density == 2500.0
    assert _roundtrip(m, tmp_path) == m


def test_field_prototype_round_trip(tmp_path):
    path = EXAMPLES / "field_prototype.toml"
    if not path.exists():
        pytest.skip("examples/field_prototype.toml is missing")
    m = load_model(path)
    assert_allclose(m.length, 86.0, rtol=1e-12)
    assert _roundtrip(m, tmp_path) == m


def test_override_parsing():
    assert parse_override("operation.rpm=300") == ("operation.rpm", 300)
    assert parse_override("boundary.top=pinned") == ("boundary.top", "pinned")
    assert parse_override("wellbore.diameter=8 mm") == ("wellbore.diameter", "8 mm")
    with pytest.raises(ModelError, match="dotted.path=value"):
        parse_override("operation.rpm")


def test_required_key_names_exist():
    m = load_model(
        None,
        {
            "operation.rpm": 50,
            "operation.wob": 0.1,
            "wellbore.friction": 0.1,
            "wellbore.inclination": 1.0,
            "wellbore.contact_stiffness": 1e5,
            "boundary.top": "pinned",
            "boundary.bit": "free",
            "numerics.elements": 30,
        },
    )
    assert (m.operation.rpm, m.operation.wob, m.wellbore.friction) == (50, 0.1, 0.1)
    assert (m.wellbore.inclination, m.wellbore.contact_stiffness) == (1.0, 1e5)
    assert (m.boundary.top, m.boundary.bit, m.n_elements) == ("pinned", "free", 30)


def test_models_are_frozen():
    m = default_model()
    with pytest.raises(Exception):  # noqa: B017 - pydantic raises ValidationError
        m.operation.rpm = 5.0  # type: ignore[misc]


# ----- bad input -------------------------------------------------------------------------

#: (case id, overrides on the lab rig, fragments the message must contain: path, value, rule)
BAD_INPUTS = [
    (
        "negative length",
        {"bha.sections.1.length": -1.0},
        ["bha.sections.1.length", "-1.0", "greater than 0"],
    ),
    (
        "zero length",
        {"bha.sections.1.length": 0.0},
        ["bha.sections.1.length", "0.0", "greater than 0"],
    ),
    (
        "negative diameter",
        {"bha.sections.1.outer_diameter": -0.005},
        ["bha.sections.1.outer_diameter", "-0.005", "greater than 0"],
    ),
    (
        "zero diameter",
        {"bha.sections.1.outer_diameter": 0},
        ["bha.sections.1.outer_diameter", "0", "greater than 0"],
    ),
    ("zero hole", {"wellbore.diameter": 0}, ["wellbore.diameter", "0", "greater than 0"]),
    (
        "negative inner diameter",
        {"bha.sections.1.inner_diameter": -0.001},
        ["bha.sections.1.inner_diameter", "-0.001", "greater than or equal to 0"],
    ),
    (
        "ID >= OD",
        {"bha.sections.1.inner_diameter": 0.006},
        ["bha.sections.1", "inner_diameter 0.006", "smaller than outer_diameter 0.005"],
    ),
    (
        "ID == OD",
        {"bha.sections.1.inner_diameter": 0.005},
        ["bha.sections.1", "inner_diameter 0.005", "smaller than outer_diameter 0.005"],
    ),
    (
        "collar wider than hole",
        {"bha.sections.1.outer_diameter": 0.009},
        ["bha.sections.1", "0.009", "wellbore.diameter", "at most the hole diameter"],
    ),
    (
        "bit gauge wider than hole",
        {"bha.sections.0.contact_diameter": 0.0085},
        ["bha.sections.0", "0.0085", "at most the hole diameter"],
    ),
    (
        "measuring position beyond the top",
        {"numerics.measuring_positions": [0.05, 3.0]},
        ["numerics.measuring_positions.1", "3.0", "0 to 2.0 m"],
    ),
    (
        "measuring position below the bit",
        {"numerics.measuring_positions": [-0.1]},
        ["numerics.measuring_positions.0", "-0.1", "0 to 2.0 m"],
    ),
    ("unknown key", {"wellbore.colour": "red"}, ["wellbore.colour", "'red'", "unknown key"]),
    ("unknown table", {"gearbox.ratio": 3}, ["gearbox", "unknown key"]),
    (
        "unknown unit",
        {"bha.sections.1.length": "abc mm"},
        ["bha.sections.1.length", "'abc mm'", "cannot read"],
    ),
    (
        "unknown unit word",
        {"bha.sections.1.length": "5 parsnips"},
        ["bha.sections.1.length", "'5 parsnips'", "cannot read"],
    ),
    (
        "wrong dimension",
        {"wellbore.diameter": "8 kg"},
        ["wellbore.diameter", "'8 kg'", "convertible to m"],
    ),
    (
        "negative friction",
        {"wellbore.friction": -0.1},
        ["wellbore.friction", "-0.1", "greater than or equal to 0"],
    ),
    (
        "negative WOB",
        {"operation.wob": -1.0},
        ["operation.wob", "-1.0", "greater than or equal to 0"],
    ),
    (
        "unknown boundary",
        {"boundary.top": "welded"},
        ["boundary.top", "'welded'", "'clamped' or 'pinned'"],
    ),
    (
        "unknown material",
        {"bha.sections.1.material": "unobtainium"},
        ["bha.sections.1.material", "unobtainium", "known: aluminium"],
    ),
    (
        "too few elements",
        {"numerics.elements": 1},
        ["numerics.elements", "1", "greater than or equal to 2"],
    ),
]


@pytest.mark.parametrize(
    ("overrides", "fragments"), [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS]
)
def test_bad_input_is_refused_with_path_value_and_rule(overrides, fragments):
    with pytest.raises(ModelError) as info:
        load_model(None, overrides)
    msg = str(info.value)
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"
    assert info.value.problems  # machine-readable too


def test_bad_input_from_a_raw_dict_lists_every_problem():
    raw = uniform_dict()
    raw["bha"]["sections"][0]["length"] = -2.0
    raw["wellbore"]["friction"] = -1.0
    with pytest.raises(ModelError) as info:
        load_model(raw)
    paths = [p for p, _, _ in info.value.problems]
    assert "bha.sections.0.length" in paths and "wellbore.friction" in paths


def test_bad_toml_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[wellbore\ndiameter = 1")
    with pytest.raises(ModelError, match="not valid TOML"):
        load_model(bad)
    with pytest.raises(ModelError, match="file not found"):
        load_model(tmp_path / "missing.toml")


def test_bad_override_index():
    with pytest.raises(ModelError, match="index out of range"):
        load_model(None, {"bha.sections.7.length": 1.0})


def test_unknown_key_message_lists_the_allowed_keys():
    with pytest.raises(ModelError) as info:
        load_model(None, {"wellbore.colour": "red"})
    assert "friction" in str(info.value) and "contact_stiffness" in str(info.value)


def test_unparseable_unit_message_says_what_is_allowed():
    with pytest.raises(ModelError) as info:
        load_model(None, {"bha.sections.1.length": "abc mm"})
    assert "convertible to m" in str(info.value)


def test_analysis_window_has_its_own_section_and_accepts_its_old_place() -> None:
    """The steady window is analysis, not solver policy: ``window.transient_revolutions``.
    The old path ``solver.transient_revolutions`` (older model files, overrides) still works
    and wins over the new one given beside it; a resolved model writes only the new one."""
    m = load_model(None, ["window.transient_revolutions=3"])
    assert m.window.transient_revolutions == 3.0
    assert not hasattr(m.solver, "transient_revolutions")
    old = load_model(None, ["solver.transient_revolutions=2"])
    assert old.window.transient_revolutions == 2.0
    both = load_model(
        {"solver": {"transient_revolutions": 1.5}, "window": {"transient_revolutions": 4.0}}
        | {k: v for k, v in raw_model(None).items() if k not in ("solver", "window")}
    )
    assert both.window.transient_revolutions == 1.5
    text = dump_toml(old)
    assert "[window]\ntransient_revolutions = 2.0" in text
    assert "transient_revolutions" not in text.split("[solver]")[1].split("[window]")[0]
    with pytest.raises(ModelError, match="window.transient_revolutions"):
        load_model(None, ["solver.transient_revolutions=-1"])
