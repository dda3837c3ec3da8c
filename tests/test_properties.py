"""Property-based tests of the model parser, ``--set`` and the unit conversions (hypothesis).

Whatever a user writes, the answer is a valid model or a :class:`ModelError` whose problems
each name a field; never another exception. A valid model also survives its own TOML
(``dump_toml``) unchanged, and holds no NaN or infinity.

The examples per test come from a hypothesis profile: ``ci`` (the default, 2,000 examples per
test, derandomised so that CI is reproducible) or ``dev`` (200, random); choose it with
``BHADYN_HYPOTHESIS=dev`` (or ``long``: 20,000 random examples per test, for a search).
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bhadyn.model import (
    BHAModel,
    ModelError,
    UnitError,
    apply_overrides,
    dump_toml,
    load_model,
    model_from_dict,
    parse_override,
    raw_model,
    to_si,
)
from bhadyn.model.units import to_rpm

settings.register_profile(
    "ci",
    max_examples=2000,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.register_profile("dev", max_examples=200, deadline=None, database=None)
settings.register_profile(
    "long", max_examples=20000, deadline=None, database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
PROFILE = settings.get_profile(os.environ.get("BHADYN_HYPOTHESIS", "ci"))

#: The default model's raw mapping, as read from its TOML file.
RAW = raw_model(None)


def _leaf_paths(node: Any, prefix: str = "") -> list[str]:
    """The dotted paths of every value (tables and lists included) of a raw mapping."""
    out = [prefix.rstrip(".")] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            out += _leaf_paths(value, f"{prefix}{key}.")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += _leaf_paths(value, f"{prefix}{i}.")
    return out


PATHS = _leaf_paths(RAW) + [
    "output.nodes",
    "output.precision",
    "solver.duration",
    "numerics.elements",
    "numerics.element_length",
    "bows.3.shape",
    "bows.3.amplitude",
    "bha.sections.2.length",
]
UNITS = [
    "", "m", "mm", "in", "ft", "km", "kg", "N", "kN", "lbf", "klbf", "s", "ms", "min", "Hz",
    "kHz", "rpm", "rad/s", "deg/s", "rev/min", "/s", "1/s", "rad", "deg", "Pa", "GPa", "psi",
    "ppg", "kg/m^3", "N/m^2", "N*s/m^2", "m/s", "rad/m", "parsecs", "parsnips", "[length]",
    "m m", "%", "degC",
]
NUMBERS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.5, 2, 1e-300, 1e300, 10**400]),
)


def _number_text(x: Any) -> str:
    if isinstance(x, float):
        return {math.inf: "inf", -math.inf: "-inf"}.get(x, "nan" if math.isnan(x) else repr(x))
    return str(x)


#: Right-hand sides of ``--set PATH=VALUE`` as a user types them.
VALUES = st.one_of(
    NUMBERS.map(_number_text),
    st.tuples(NUMBERS, st.sampled_from(UNITS)).map(lambda p: f'"{_number_text(p[0])} {p[1]}"'),
    st.tuples(NUMBERS, st.sampled_from(UNITS)).map(lambda p: f"{_number_text(p[0])} {p[1]}"),
    st.sampled_from(
        [
            "true", "false", "[]", "[1, 2]", "[0.05]", "[[0, 0.001, 0]]", "{a = 1}", "{}",
            '"all"', "positions", "half_sine", "bend", "profile", "pmma", "steel", "welded",
            "1979-05-27", "12:00:00", '""', "", "=", "nan mm", "1e999", "-0", "0x10", "1_000",
            "[1, 'a']", '"2 Hz"', "2 Hz", "100 rpm", "single", "double", "10",
        ]
    ),
    st.text(max_size=12),
)
#: ``--set`` paths: the model's own, with wrong indices, unknown keys and random text.
SET_PATHS = st.one_of(
    st.sampled_from(PATHS),
    st.sampled_from(PATHS).map(lambda p: p + ".x"),
    st.sampled_from(PATHS).map(lambda p: p.replace(".0", ".-1").replace(".1", ".9")),
    st.sampled_from(PATHS).map(lambda p: p.rsplit(".", 1)[0] + ".colour"),
    st.text(alphabet="abcdefgnopqrstuvw._0123456789-²", min_size=1, max_size=20),
)


def _assert_valid_or_named(result: Any) -> None:
    """``result`` is a valid, finite model that survives its TOML, or a ModelError whose
    problems each name a field."""
    if isinstance(result, ModelError):
        assert result.problems
        for path, _, message in result.problems:
            assert isinstance(path, str) and path, result
            assert isinstance(message, str) and message, result
        return
    assert isinstance(result, BHAModel)
    assert _all_finite(result.model_dump(mode="python"))
    assert model_from_dict(tomllib.loads(dump_toml(result))) == result


def _all_finite(node: Any) -> bool:
    if isinstance(node, dict):
        return all(_all_finite(v) for v in node.values())
    if isinstance(node, (list, tuple)):
        return all(_all_finite(v) for v in node)
    return not isinstance(node, float) or math.isfinite(node)


def _attempt(call: Any) -> Any:
    try:
        return call()
    except ModelError as exc:
        return exc


@settings(PROFILE)
@given(st.lists(st.tuples(SET_PATHS, VALUES), min_size=1, max_size=3))
def test_set_gives_a_model_or_names_the_field(sets: list[tuple[str, str]]) -> None:
    """``--set PATH=VALUE`` over random paths, values, types and units."""
    texts = [f"{path}={value}" for path, value in sets]
    _assert_valid_or_named(_attempt(lambda: load_model(None, texts)))


#: Values of any TOML type, as a model file may hold them.
TOML_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        NUMBERS,
        st.text(max_size=10),
        st.tuples(NUMBERS, st.sampled_from(UNITS)).map(lambda p: f"{_number_text(p[0])} {p[1]}"),
    ),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=6,
)


@settings(PROFILE)
@given(st.sampled_from(PATHS), TOML_VALUES)
def test_parser_gives_a_model_or_names_the_field(path: str, value: Any) -> None:
    """A model mapping (as read from TOML) with one value replaced by one of any type."""
    _assert_valid_or_named(
        _attempt(lambda: model_from_dict(apply_overrides(RAW, {path: value})))
    )


@settings(PROFILE)
@given(st.sampled_from(sorted({p.split(".")[0] for p in PATHS})), TOML_VALUES)
def test_parser_survives_whole_tables_replaced(table: str, value: Any) -> None:
    """A whole section of the model replaced by a value of any type, or removed."""
    raw = {k: v for k, v in RAW.items() if k != table}
    if value is not None:
        raw[table] = value
    _assert_valid_or_named(_attempt(lambda: model_from_dict(raw)))


@settings(PROFILE)
@given(st.one_of(st.text(max_size=20), st.binary(max_size=40).map(lambda b: b.decode("latin-1"))))
def test_override_text_parses_or_is_named(text: str) -> None:
    """Any ``--set`` text: parsed into a path and a value, or refused naming what was given."""
    try:
        path, _ = parse_override(text)
    except ModelError as exc:
        _assert_valid_or_named(exc)
        return
    assert path


@settings(PROFILE)
@given(
    st.one_of(
        NUMBERS,
        st.tuples(NUMBERS, st.sampled_from(UNITS)).map(lambda p: f"{_number_text(p[0])} {p[1]}"),
        st.text(max_size=12),
        st.booleans(),
        st.none(),
    ),
    st.sampled_from(["m", "N", "s", "rad", "kg/m^3", "Pa", "rpm"]),
)
def test_unit_conversion_is_finite_or_a_unit_error(value: Any, unit: str) -> None:
    """to_si / to_rpm return a finite float or raise UnitError, whatever they are given."""
    for convert in (lambda v: to_si(v, unit), to_rpm):
        try:
            result = convert(value)
        except UnitError:
            continue
        assert isinstance(result, float) and math.isfinite(result)


def test_model_files_of_any_content_load_or_are_named(tmp_path: Path) -> None:
    """A model file that is binary, a folder, empty, not TOML or TOML of another kind."""
    cases = {
        "binary.toml": b"\x00\x01\x02\xff\xfe",
        "empty.toml": b"",
        "text.toml": b"hello world",
        "study.toml": b'[study]\nname = "x"\n',
        "latin1.toml": "name = 'caf\xe9'".encode("latin-1"),
        "array.toml": b"bha = [1, 2]",
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "folder.toml").mkdir()
    for path in sorted(tmp_path.iterdir()):
        result = _attempt(lambda p=path: load_model(p))
        assert isinstance(result, ModelError), path
        _assert_valid_or_named(result)
        assert result.problems[0][0] in ("model", "bha", "wellbore") or result.problems


@pytest.mark.parametrize(
    ("text", "rpm"),
    [("2 Hz", 120.0), ("120 rpm", 120.0), ("2 /s", 120.0), ("60 /min", 60.0), ("1 rps", 60.0),
     ("120 rev/min", 120.0), (100, 100.0)],
)
def test_rotary_speed_as_a_frequency_counts_revolutions(text: Any, rpm: float) -> None:
    """A frequency given with units is revolutions per unit time: "2 Hz" is 120 r/min."""
    assert load_model(None, {"operation.rpm": text}).operation.rpm == pytest.approx(rpm)
