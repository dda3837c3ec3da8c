"""What a calibration fits to what: a target table of measured ranges and the fitted
parameters with their bounds.

A **target** is a table of rows; each row names the case (dotted-path overrides of the base
model), the measuring position (m from the bit) and the measured peak-to-peak ranges X and Y
(mm), optionally the named motion state and the measurement window (``steady`` or
``whole_run``). The built-in targets are the published tables of
:data:`bhadyn.model.TARGET_DIR`. A **fit** is a dotted path with bounds,
``bows.0.amplitude=0:1.5 mm``, resolved to SI through the model itself.

>>> [r.position for r in load_target("li2020-model").rows][:2]
[1.0, 0.3]
"""

from __future__ import annotations

import csv
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bhadyn.analysis.classify import MotionState
from bhadyn.model import TARGET_DIR, ModelError, apply_overrides, model_from_dict, parse_override
from bhadyn.studies.plan import resolved_value

__all__ = [
    "WINDOWS",
    "CalibrationError",
    "FitParameter",
    "Target",
    "TargetRow",
    "builtin_targets",
    "load_target",
    "parse_fit",
]

#: Windows a target row may name: the steady window after the stated transient, or the
#: whole run from rest.
WINDOWS = ("steady", "whole_run")


class CalibrationError(ValueError):
    """An invalid target or fit specification, or a calibration that cannot run."""


def builtin_targets() -> list[str]:
    """Names of the built-in target tables."""
    return sorted(p.stem for p in TARGET_DIR.glob("*.toml"))


@dataclass(frozen=True)
class TargetRow:
    """One measured case: overrides, position (m from the bit), ranges (mm), state, window."""

    set: Mapping[str, Any]
    position: float
    x_range_mm: float
    y_range_mm: float
    state: str | None = None
    window: str = "steady"
    label: str = ""


@dataclass(frozen=True)
class Target:
    """A target table and the base model it refers to (None: the straight laboratory rig)."""

    name: str
    rows: tuple[TargetRow, ...]
    base: str | None = None
    source: str = ""
    #: fixed changes of the base model before fitting (the shape of the bows, the numerics)
    set: Mapping[str, Any] = field(default_factory=dict)
    title: str = ""


@dataclass(frozen=True)
class FitParameter:
    """A fitted dotted path with its bounds, in the model's SI units."""

    path: str
    low: float
    high: float

    def value(self, u: float) -> float:
        """SI value at the scaled coordinate ``u`` ∈ [0, 1]."""
        return self.low + u * (self.high - self.low)

    def scaled(self, value: float) -> float:
        """The scaled coordinate ∈ [0, 1] of the SI ``value`` (outside the bounds: beyond)."""
        return (value - self.low) / (self.high - self.low)


def _positive(name: str, value: Any, where: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise CalibrationError(f"{where}: {name} = {value!r} is not a number") from None
    if not math.isfinite(v) or v <= 0:
        raise CalibrationError(f"{where}: {name} = {value!r}; allowed: a positive number (mm)")
    return v


def _row_from_mapping(raw: Mapping[str, Any], where: str) -> TargetRow:
    known = {"set", "position", "x_range_mm", "y_range_mm", "state", "window", "label"}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise CalibrationError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}"
        )
    for key in ("position", "x_range_mm", "y_range_mm"):
        if key not in raw:
            raise CalibrationError(f"{where}: missing {key}")
    window = str(raw.get("window", "steady"))
    if window not in WINDOWS:
        raise CalibrationError(f"{where}: window = {window!r}; allowed: {', '.join(WINDOWS)}")
    sets = raw.get("set", {})
    if not isinstance(sets, Mapping):
        raise CalibrationError(f"{where}: set must be a table of dotted.path = value")
    try:
        position = float(raw["position"])
    except (TypeError, ValueError):
        raise CalibrationError(f"{where}: position = {raw['position']!r} is not a number") from None
    state = raw.get("state")
    if state is not None:
        names = [m.value for m in MotionState]
        if str(state) not in names:
            raise CalibrationError(
                f"{where}: state = {state!r}; allowed: {', '.join(repr(n) for n in names)}"
            )
    return TargetRow(
        set=dict(sets),
        position=position,
        x_range_mm=_positive("x_range_mm", raw["x_range_mm"], where),
        y_range_mm=_positive("y_range_mm", raw["y_range_mm"], where),
        state=None if state is None else str(state),
        window=window,
        label=str(raw.get("label", "")),
    )


def load_target(path: str | Path) -> Target:
    """Read a target table from TOML or CSV.

    TOML: ``[target]`` with ``name``, optional ``base`` (a model file or built-in name) and
    ``[[target.rows]]`` tables of ``position``, ``x_range_mm``, ``y_range_mm``, optional
    ``state``, ``window``, ``label`` and ``set = {"operation.rpm" = 300}``.
    CSV: a header with ``position``, ``x_range_mm``, ``y_range_mm``, optional ``state``,
    ``window``, ``label``; every other column is a dotted path of the case's overrides.
    """
    p = Path(path)
    if not p.exists() and (TARGET_DIR / f"{path}.toml").is_file():
        p = TARGET_DIR / f"{path}.toml"
    if not p.is_file():
        raise CalibrationError(
            f"target {str(p)!r}: no such file, nor a built-in target "
            f"({', '.join(builtin_targets())})"
        )
    if p.suffix.lower() == ".csv":
        with p.open(newline="") as fh:
            reader = csv.DictReader(fh)
            csv_rows: list[TargetRow] = []
            for i, rec in enumerate(reader):
                plain = {k: v for k, v in rec.items() if "." not in k and v not in ("", None)}
                sets = {k: parse_override(f"{k}={v}")[1] for k, v in rec.items() if "." in k}
                csv_rows.append(_row_from_mapping({**plain, "set": sets}, f"{p.name} row {i + 1}"))
        return Target(name=p.stem, rows=tuple(csv_rows), source=str(p))
    try:
        data = tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"target file {str(p)!r} is not valid TOML: {exc}") from None
    table = data.get("target")
    if not isinstance(table, Mapping) or not table.get("rows"):
        raise CalibrationError(f"{p.name}: needs a [target] table with [[target.rows]]")
    rows = tuple(
        _row_from_mapping(r, f"{p.name} target.rows.{i}") for i, r in enumerate(table["rows"])
    )
    base = table.get("base")
    if base is not None and not Path(str(base)).is_absolute() and (p.parent / base).is_file():
        base = str(p.parent / base)
    fixed = table.get("set", {})
    if not isinstance(fixed, Mapping):
        raise CalibrationError(f"{p.name}: target.set must be a table of dotted.path = value")
    return Target(
        name=str(table.get("name", p.stem)),
        rows=rows,
        base=base,
        source=str(p),
        set=dict(fixed),
        title=str(table.get("title", "")),
    )


def parse_fit(text: str, base: Mapping[str, Any]) -> FitParameter:
    """``PATH=LO:HI`` (values may carry units, ``bows.0.amplitude=0:1.5 mm``) → SI bounds.

    The bounds are resolved through the model itself, so units and validation are those of
    the field.
    """
    if "=" not in text or ":" not in text.split("=", 1)[1]:
        raise CalibrationError(f"--fit {text!r}: expected PATH=LO:HI")
    path, rng = (part.strip() for part in text.split("=", 1))
    lo_text, hi_text = (v.strip() for v in rng.split(":", 1))
    unit = ""
    for v in (lo_text, hi_text):
        parts = v.split(None, 1)
        if len(parts) == 2:
            unit = parts[1]
    bounds = []
    for v in (lo_text, hi_text):
        raw_value = v if (unit == "" or len(v.split()) == 2) else f"{v} {unit}"
        value = parse_override(f"{path}={raw_value}")[1]
        try:
            model = model_from_dict(apply_overrides(base, {path: value}))
        except ModelError as exc:
            raise CalibrationError(
                f"--fit {text!r}: bound {v!r} is not a valid model: {exc}"
            ) from None
        resolved = resolved_value(model, path, None)
        if not isinstance(resolved, (int, float)) or isinstance(resolved, bool):
            raise CalibrationError(f"--fit {text!r}: {path} is not a numeric model field")
        bounds.append(float(resolved))
    lo, hi = bounds
    if not hi > lo:
        raise CalibrationError(f"--fit {text!r}: the upper bound must exceed the lower bound")
    return FitParameter(path, lo, hi)
