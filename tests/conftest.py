"""Shared fixtures: small uniform models and the raw numbers of the laboratory rig (docs/model.md,
the rig).

The rig's numbers are written out here by hand from docs/model.md, the rig rather than read back
from
:mod:`bhadyn.model.config`, so that a wrong default cannot agree with itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import pytest

from bhadyn.model import BHAModel, load_model

#: Standard gravity, m/s² (the value every check assumes).
GRAVITY = 9.80665

# docs/model.md, the rig, by hand: the rod, its material and the tube.
LAB_LENGTH = 2.0  # m
LAB_OD = 0.005  # m
LAB_HOLE = 0.008  # m
LAB_E = 3e9  # Pa
LAB_RHO = 1200.0  # kg/m³
LAB_NU = 0.47
LAB_AREA = math.pi / 4 * LAB_OD**2  # m²
LAB_I = math.pi / 64 * LAB_OD**4  # m⁴
LAB_EI = LAB_E * LAB_I  # 0.0920 N·m²
LAB_MASS_PER_LENGTH = LAB_RHO * LAB_AREA  # 0.02356 kg/m
LAB_WEIGHT_PER_LENGTH = LAB_MASS_PER_LENGTH * GRAVITY  # 0.2311 N/m
LAB_CLEARANCE = (LAB_HOLE - LAB_OD) / 2  # 1.5 mm

#: Material properties of the built-in library, by hand (density kg/m³, E Pa, ν).
MATERIAL_VALUES = {
    "pmma": (1200.0, 3e9, 0.47),
    "steel": (7850.0, 210e9, 0.30),
}


def uniform_dict(
    length: float = LAB_LENGTH,
    od: float = LAB_OD,
    material: str = "pmma",
    elements: int = 40,
    top: str = "pinned",
    bit: str = "pinned",
    *,
    hole: float | None = None,
    inclination: float = math.pi / 2,
    measuring_positions: tuple[float, ...] = (),
    timoshenko: bool = False,
) -> dict[str, Any]:
    """Raw mapping of a uniform solid rod: one collar section, no measuring positions."""
    return {
        "name": "uniform",
        "bha": {
            "sections": [
                {"kind": "collar", "length": length, "outer_diameter": od, "material": material}
            ]
        },
        "wellbore": {
            "diameter": 1.6 * od if hole is None else hole,
            "inclination": inclination,
        },
        "operation": {"rpm": 0.0, "wob": 0.0},
        "boundary": {"top": top, "bit": bit},
        "numerics": {
            "elements": elements,
            "measuring_positions": list(measuring_positions),
            "timoshenko": timoshenko,
        },
    }


def uniform_model(
    length: float = LAB_LENGTH,
    od: float = LAB_OD,
    material: str = "pmma",
    elements: int = 40,
    top: str = "pinned",
    bit: str = "pinned",
    overrides: Mapping[str, Any] | None = None,
    **kw: Any,
) -> BHAModel:
    """A uniform solid rod built through :func:`bhadyn.load_model` (see :func:`uniform_dict`).

    ``overrides`` are dotted paths, as ``--set`` takes them.
    """
    raw = uniform_dict(length, od, material, elements, top, bit, **kw)
    return load_model(raw, dict(overrides or {}))


@pytest.fixture
def make_uniform() -> Callable[..., BHAModel]:
    """The :func:`uniform_model` builder, as a fixture."""
    return uniform_model


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--perturb-roundoff",
        action="store_true",
        help="assemble the elements in reverse order and nudge them by 4 ulp "
        "(BHADYN_PERTURB_ROUNDOFF=1, inherited by the commands the tests start): every result "
        "moves in its last digits, and no outcome may change (CI's second pass)",
    )


def pytest_configure(config: pytest.Config) -> None:
    if config.getoption("--perturb-roundoff"):
        import os

        from bhadyn.fe.assembly import ROUNDOFF_PERTURBATION_ENV

        os.environ[ROUNDOFF_PERTURBATION_ENV] = "1"


def pytest_report_header(config: pytest.Config) -> str | None:
    import os

    from bhadyn.fe.assembly import roundoff_perturbed

    if roundoff_perturbed():
        threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
        return f"bhadyn: round-off perturbation on (OPENBLAS_NUM_THREADS={threads})"
    return None
