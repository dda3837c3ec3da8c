"""Unit conversion at the input boundary.

Everything a user writes (TOML, ``--set key=value``, Python keywords) passes through
:func:`to_si` once; past that point the code sees only SI floats. A bare number is taken as
SI in the field's own unit (``operation.rpm`` is the one non-SI input field: its bare numbers
are revolutions per minute, as its name says). A string is parsed by pint, so ``"5 mm"``,
``"6.75 in"``, ``"100 rpm"``, ``"30 kN"``, ``"30 klbf"`` and ``"10 ppg"`` all work.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

__all__ = ["UnitError", "to_si", "registry"]


class UnitError(ValueError):
    """A value that cannot be read as a quantity of the expected dimension."""


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint registry, with the oilfield units pint lacks (``ppg``)."""
    import pint

    ureg: Any = pint.UnitRegistry()
    ureg.define("ppg = pound / gallon")
    ureg.define("ppf = pound / foot")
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
    if isinstance(value, bool):
        raise UnitError(f"expected a quantity in {unit}, got a boolean {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a string with a unit ({unit}), got {value!r}")
    ureg = registry()
    text = value.strip()
    try:
        return float(text)
    except ValueError:
        pass
    try:
        quantity = ureg.Quantity(text)
    except Exception as exc:  # pint raises several unrelated exception types
        raise UnitError(
            f"cannot read {value!r} as a quantity ({exc}); expected a number in {unit} or a "
            f"quantity convertible to {unit}, e.g. '5 {unit}'"
        ) from None
    if not hasattr(quantity, "to"):
        return float(quantity)
    try:
        return float(quantity.to(unit).magnitude)
    except Exception:
        target = ureg.Quantity(1, unit)
        raise UnitError(
            f"{value!r} has dimension {quantity.dimensionality}, expected {target.dimensionality} "
            f"(a quantity convertible to {unit})"
        ) from None
