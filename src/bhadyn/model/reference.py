"""The published reference tables, read from the one place they live:
``bhadyn/data/targets/<name>.toml`` (the tables of Li et al., Energies 2020, 13, 925;
docs/model.md). ``bhadyn calibrate`` fits to them and the position study is set beside them
(:func:`reference_for`). Ranges are peak-to-peak in mm, positions in m from the bit.

>>> [(p.s_m, p.x_range_mm) for p in reference_table()][:2]
[(1.0, 0.7), (0.3, 0.49)]
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from bhadyn.model.config import BHAModel

__all__ = [
    "DEFAULT_REFERENCE",
    "REFERENCE_SOURCES",
    "STUDY_ROTARY_SPEED_RATIO",
    "TARGET_DIR",
    "ReferencePoint",
    "reference_for",
    "reference_table",
]

#: Folder of the built-in target tables.
TARGET_DIR = Path(__file__).parents[1] / "data" / "targets"

#: The table a model without one of its own is set beside: the study's numerical model.
DEFAULT_REFERENCE = "li2020-model"

#: What each shipped reference table is, for the tables and figures.
REFERENCE_SOURCES = {
    "li2020-model": "the study's own numerical model",
    "li2020-rig": "measured on the rig (laser displacement sensors)",
}

#: The rotary-speed ratio field / lab that the study quotes (100 r/min in the rig ≈ 25 r/min in
#: the field, docs/model.md, reference studies). Kept as quoted so that the study's field column
#: can be reproduced; ``bhadyn.studies.similarity`` sets it beside what dimensional analysis
#: gives.
STUDY_ROTARY_SPEED_RATIO = 0.25


@dataclass(frozen=True)
class ReferencePoint:
    """One row of a reference table: position from the bit (m), ranges (mm), named state."""

    s_m: float
    x_range_mm: float
    y_range_mm: float
    state: str | None


@cache
def reference_table(name: str = DEFAULT_REFERENCE) -> tuple[ReferencePoint, ...]:
    """The rows of a built-in target table, as shipped (default :data:`DEFAULT_REFERENCE`)."""
    with (TARGET_DIR / f"{name}.toml").open("rb") as fh:
        rows = tomllib.load(fh)["target"]["rows"]
    return tuple(
        ReferencePoint(
            float(r["position"]), float(r["x_range_mm"]), float(r["y_range_mm"]), r.get("state")
        )
        for r in rows
    )


def reference_for(model: BHAModel | None) -> tuple[str, tuple[ReferencePoint, ...]]:
    """The name and rows of the reference table a model's position study is set beside: the
    rig's measured table for a model named ``li2020-rig`` (any name of
    :data:`REFERENCE_SOURCES`), else (and without a model) :data:`DEFAULT_REFERENCE`, the
    study's numerical table."""
    name = model.name if model is not None else DEFAULT_REFERENCE
    if name not in REFERENCE_SOURCES:
        name = DEFAULT_REFERENCE
    return name, reference_table(name)
