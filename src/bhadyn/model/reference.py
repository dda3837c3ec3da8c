"""The published reference tables, read from the one place they live:
``bhadyn/data/targets/<name>.toml`` (the tables of Li et al., Energies 2020, 13, 925;
docs/model.md). ``bhadyn calibrate`` fits to them and the position study is set beside them.
Ranges are peak-to-peak in mm, positions in m from the bit.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path

__all__ = ["TARGET_DIR", "ReferencePoint", "reference_table"]

#: Folder of the built-in target tables.
TARGET_DIR = Path(__file__).parents[1] / "data" / "targets"


@dataclass(frozen=True)
class ReferencePoint:
    """One row of a reference table: position from the bit (m), ranges (mm), named state."""

    s_m: float
    x_range_mm: float
    y_range_mm: float
    state: str | None


@cache
def reference_table(name: str = "li2020-model") -> tuple[ReferencePoint, ...]:
    """The rows of a built-in target table, as shipped."""
    with (TARGET_DIR / f"{name}.toml").open("rb") as fh:
        rows = tomllib.load(fh)["target"]["rows"]
    return tuple(
        ReferencePoint(
            float(r["position"]), float(r["x_range_mm"]), float(r["y_range_mm"]), r.get("state")
        )
        for r in rows
    )
