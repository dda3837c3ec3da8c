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

__all__ = ["read_trajectory_csv"]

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
        the wrong number of fields, a value that is not a number, or fewer than two rows.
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
    return data[:, 0].copy(), data[:, 1].copy(), data[:, 2].copy()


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
