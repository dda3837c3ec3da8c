"""Measured trajectories: reading a laser sensor's CSV file of time, x and y.

Values come back SI (s and m) whatever units the file's header names; the arrays feed
:func:`bhadyn.analysis.trajectory_metrics` directly.
"""

from __future__ import annotations

import csv
import re
from os import PathLike

import numpy as np
from numpy.typing import NDArray

from bhadyn.model import UnitError, to_si

__all__ = ["ORBIT_LIMIT", "orbit_problem", "read_trajectory_csv"]

#: How far out an orbit may reach, as a multiple of the clearance, before it is taken for a
#: mistake (wrong column units, wrong clearance) rather than a measurement: the wall stops the
#: centre at the clearance, give or take the sensor's offset and the wall's give.
ORBIT_LIMIT = 1.5

FloatArray = NDArray[np.float64]

_HEADER_FIELD = re.compile(r"^\s*(?P<name>[A-Za-z]+)(?P<rest>.*)$")
_TIME_NAMES = ("t", "time")


def read_trajectory_csv(path: str | PathLike[str]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Read a trajectory from a plain CSV file of time, x and y, as a laser sensor writes it.

    Parameters
    ----------
    path
        The file. Comma, semicolon, tab or whitespace separated; blank lines and lines starting
        with ``#`` are skipped. An optional header row names the columns ``t``/``time``, ``x``
        and ``y`` in any order, each with an optional unit hint: ``t_s``, ``x_mm``,
        ``x [mm]``, ``x (mm)``, ``x/mm`` or ``x mm`` (any length or time unit pint knows).
        Without a unit hint, and without a header, values are SI (s and m) and the file must
        have exactly three columns, t, x, y.

    Returns
    -------
    t, x, y
        Arrays of shape (n,): time in s, position in m.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        On an empty file, a header without t, x and y columns, an unknown unit, a row with
        the wrong number of fields, a value that is not a finite number, times that do not
        increase, or fewer than two rows.
    """
    with open(path, newline="", encoding="utf-8-sig") as handle:
        lines = [
            (number, line.strip())
            for number, line in enumerate(handle, start=1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
    if not lines:
        raise ValueError(f"{path}: no data (the file is empty or has only comments)")
    first = lines[0][1]
    delimiter = next((d for d in (",", ";", "\t") if d in first), None)

    def split(line: str) -> list[str]:
        if delimiter is None:
            return line.split()
        return [field.strip() for field in next(csv.reader([line], delimiter=delimiter))]

    header = split(first)
    columns = (0, 1, 2)
    scales = (1.0, 1.0, 1.0)
    if any(not _is_number(field) for field in header):
        columns, scales = _parse_header(header, path)
        lines = lines[1:]
        width = len(header)
    else:
        width = len(header)
        if width != 3:
            raise ValueError(
                f"{path}: expected 3 columns (t, x, y) without a header, found {width}; "
                "add a header row naming the t, x and y columns"
            )
    rows = []
    for number, line in lines:
        fields = split(line)
        if len(fields) != width:
            raise ValueError(f"{path}, line {number}: expected {width} fields, found {len(fields)}")
        try:
            rows.append([float(fields[c]) for c in columns])
        except ValueError:
            raise ValueError(f"{path}, line {number}: not a number in {line!r}") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: need at least two data rows, found {len(rows)}")
    data = np.asarray(rows, dtype=np.float64) * np.asarray(scales)
    bad = np.flatnonzero(~np.all(np.isfinite(data), axis=1))
    if bad.size:
        number, line = lines[int(bad[0])]
        raise ValueError(f"{path}, line {number}: not a finite number in {line!r}")
    back = np.flatnonzero(np.diff(data[:, 0]) <= 0)
    if back.size:
        number, line = lines[int(back[0]) + 1]
        raise ValueError(
            f"{path}, line {number}: time {line!r} does not increase; allowed: strictly "
            "increasing times"
        )
    return data[:, 0].copy(), data[:, 1].copy(), data[:, 2].copy()


def orbit_problem(x: FloatArray, y: FloatArray, clearance: float) -> str | None:
    """Why the orbit ``x``, ``y`` (m) cannot be one inside a hole of radial clearance
    ``clearance`` (m), or None: it reaches farther than :data:`ORBIT_LIMIT` times the
    clearance from the centre (99th percentile of the radius, so that a stray sample passes).

    >>> orbit_problem(np.array([1e-3, -1e-3]), np.array([0.0, 0.0]), 1.5e-3) is None
    True
    """
    r = np.hypot(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    reach = float(np.percentile(r, 99)) if r.size else 0.0
    if reach <= ORBIT_LIMIT * clearance:
        return None
    return (
        f"the orbit reaches {reach * 1e3:.4g} mm from the centre, {reach / clearance:.3g} × "
        f"the clearance --clearance {clearance:g} m ({clearance * 1e3:.4g} mm): far outside "
        "the hole. Check --clearance (m) and the columns' units (a header such as t_s, x_mm, "
        f"y_mm); allowed: an orbit within {ORBIT_LIMIT:g} × the clearance"
    )


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _parse_header(
    header: list[str], path: str | PathLike[str]
) -> tuple[tuple[int, int, int], tuple[float, float, float]]:
    """Column indices and SI scale factors (to s and m) of t, x and y from a header row."""
    found: dict[str, tuple[int, float]] = {}
    for index, field in enumerate(header):
        match = _HEADER_FIELD.match(field)
        if match is None:
            continue
        name = match["name"].lower()
        unit = match["rest"].strip().strip("_/[]() ").strip()
        key = "t" if name in _TIME_NAMES else name
        if key not in ("t", "x", "y"):
            continue  # other columns (sensor status, a z channel ...) are ignored
        if key in found:
            raise ValueError(f"{path}: header names the {key} column twice: {header}")
        target = "s" if key == "t" else "m"
        scale = 1.0
        if unit:
            try:
                scale = to_si(f"1 {unit}", target)
            except UnitError as exc:
                raise ValueError(f"{path}: unit {unit!r} of column {field!r}: {exc}") from None
        found[key] = (index, scale)
    missing = [key for key in ("t", "x", "y") if key not in found]
    if missing:
        raise ValueError(
            f"{path}: header {header} has no column for {', '.join(missing)} "
            "(expected names like t_s, x_mm, y_mm or time, x, y)"
        )
    return (
        (found["t"][0], found["x"][0], found["y"][0]),
        (found["t"][1], found["x"][1], found["y"][1]),
    )
