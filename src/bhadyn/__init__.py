"""bhadyn — dynamics of a drill string's bottom hole assembly in horizontal and deviated wells.

All values are SI inside the package (m, kg, s, N, Pa, rad); see :mod:`bhadyn.model.config` for the
input conventions and :mod:`bhadyn.model.mesh` for the axes and DOF order.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from bhadyn.model.config import BHAModel, ModelError, default_model, load_model


class BhadynWarning(UserWarning):
    """Warnings issued by bhadyn (turned into errors in the test suite)."""


try:
    __version__ = version("bhadyn")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

from bhadyn.io.results import load_result  # noqa: E402
from bhadyn.solve.modal import solve_modes  # noqa: E402
from bhadyn.solve.simulate import Solution, Status, simulate  # noqa: E402
from bhadyn.solve.statics import SolverError, solve_static  # noqa: E402

__all__ = [
    "BHAModel",
    "BhadynWarning",
    "ModelError",
    "Solution",
    "SolverError",
    "Status",
    "__version__",
    "default_model",
    "load_model",
    "load_result",
    "simulate",
    "solve_modes",
    "solve_static",
]
