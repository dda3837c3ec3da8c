"""Unit conversion at the input boundary.

Everything a user writes (TOML, ``--set key=value``, Python keywords) passes through
:func:`to_si` once; past that point the code sees only SI floats. A bare number is taken as
SI in the field's own unit (``operation.rpm`` is the one non-SI input field: its bare numbers
are revolutions per minute, as its name says). A string is parsed by pint, so ``"5 mm"``,
``"6.75 in"``, ``"100 rpm"``, ``"30 kN"``, ``"30 klbf"`` and ``"10 ppg"`` all work.

A rotary speed (:func:`to_rpm`) given as a frequency without an angle (``"2 Hz"``, ``"2 /s"``)
counts revolutions per unit time: ``"2 Hz"`` is 120 r/min, not the 19.1 r/min of 2 rad/s.
Every value must be finite: NaN and infinities are refused here and by the model.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

__all__ = ["UnitError", "registry", "to_rpm", "to_si"]


class UnitError(ValueError):
    """A value that cannot be read as a quantity of the expected dimension."""


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint registry, with the oilfield units pint lacks (``ppg``)."""
    import pint

    ureg: Any = pint.UnitRegistry()
    ureg.define("ppg = pound / gallon")
    ureg.define("ppf = pound / foot")
    ureg.define("rev = revolution")
    return ureg


def to_si(value: Any, unit: str) -> float:
    """Convert ``value`` to a float in ``unit``.

    Parameters
    ----------
    value
        A number (already in ``unit``) or a string with a unit, e.g. ``"5 mm"``.
    unit
        The target unit as pint spells it, e.g. ``"m"``, ``"N"``, ``"rad"``, ``"rpm"``.

    Returns
    -------
    float
        The magnitude in ``unit``.

    Raises
    ------
    UnitError
        When the string cannot be parsed or has the wrong dimension.
    """
    quantity = _parse(value, unit)
    if not hasattr(quantity, "to"):
        return _finite(float(quantity), value, unit)
    try:
        magnitude = float(quantity.to(unit).magnitude)
    except OverflowError:
        raise UnitError(f"{value!r} is too large; expected a finite number in {unit}") from None
    except Exception:
        target = registry().Quantity(1, unit)
        raise UnitError(
            f"{value!r} has dimension {quantity.dimensionality}, expected {target.dimensionality} "
            f"(a quantity convertible to {unit})"
        ) from None
    return _finite(magnitude, value, unit)


def to_rpm(value: Any) -> float:
    """Convert a rotary speed to revolutions per minute.

    A bare number is already r/min. An angular speed converts as pint says (``"10 rad/s"``,
    ``"100 rpm"``, ``"3 deg/s"``); a frequency without an angle (``"2 Hz"``, ``"2 /s"``,
    ``"60 /min"``) counts revolutions per unit time.

    >>> to_rpm("2 Hz"), to_rpm("120 rpm"), to_rpm(100)
    (120.0, 120.0, 100.0)

    Raises
    ------
    UnitError
        When the value cannot be read, is not a rotary speed or a frequency, or is not finite.
    """
    quantity = _parse(value, "rpm")
    if not hasattr(quantity, "to"):
        return _finite(float(quantity), value, "rpm")
    ureg = registry()
    if not hasattr(quantity, "dimensionality") or (
        quantity.dimensionality != ureg.Quantity(1, "rpm").dimensionality
    ):
        raise UnitError(
            f"{value!r} has dimension {quantity.dimensionality}, expected 1 / [time] (a rotary "
            "speed such as '100 rpm' or '10 rad/s', or a frequency such as '2 Hz', read as "
            "revolutions per second)"
        )
    try:
        angular = "radian" in dict(quantity.to_root_units()._units)
        magnitude = float(quantity.to("rpm" if angular else "1/minute").magnitude)
    except OverflowError:
        raise UnitError(f"{value!r} is too large; expected a finite number in rpm") from None
    return _finite(magnitude, value, "rpm")


def _finite(magnitude: float, value: Any, unit: str) -> float:
    if not math.isfinite(magnitude):
        raise UnitError(f"{value!r} is not a finite quantity; expected a finite number in {unit}")
    return magnitude


def _parse(value: Any, unit: str) -> Any:
    """``value`` as a float (a number, or a string holding one) or a pint quantity."""
    if isinstance(value, bool):
        raise UnitError(f"expected a quantity in {unit}, got a boolean {value!r}")
    if isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            raise UnitError(f"{value!r} is too large; expected a finite number in {unit}") from None
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a string with a unit ({unit}), got {value!r}")
    text = value.strip()
    try:
        return float(text)
    except ValueError:
        pass
    try:
        quantity = registry().Quantity(text)
    except Exception as exc:  # pint raises several unrelated exception types
        raise UnitError(
            f"cannot read {value!r} as a quantity ({exc}); expected a number in {unit} or a "
            f"quantity convertible to {unit}, e.g. '5 {unit}'"
        ) from None
    return quantity
