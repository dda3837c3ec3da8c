r"""The bow's load turning with the string.

The work-equivalent load of a bowed collar (:func:`bhadyn.fe.loads.bow_load`) is computed once
in the sections' frame at t = 0; during a run each node's pairs [fx, fy] and [mx, my] turn
with that node's rotation angle ψ (drive angle plus twist): :math:`f_{b,j}(\psi_j) =
R(\psi_j) f_{b,j}(0)`, with :math:`\partial f_{b,j}/\partial\psi_j = R(\psi_j + \pi/2)
f_{b,j}(0)`. The bow's reaction torque on θz is not applied (docs/theory.md, "Bow").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System
from bhadyn.model import DOF_PER_NODE, TX, TY, UX, UY
from bhadyn.physics.rotation import rotate_pairs

FloatArray = NDArray[np.float64]

__all__ = ["bow_force", "bow_nodal_forces"]


def bow_nodal_forces(
    bow_load: FloatArray, psi: FloatArray, tangent: bool
) -> tuple[FloatArray, FloatArray | None]:
    """The bow's nodal load (n_node, 4) on [ux, uy, θx, θy] with the sections turned by ψ
    (n_node,) rad, N and N·m, and its derivative with respect to ψ (None unless ``tangent``)."""
    force = rotate_pairs(bow_load, psi)
    d_psi = rotate_pairs(bow_load, psi + 0.5 * math.pi) if tangent else None
    return force, d_psi


def bow_force(system: System, psi: float = 0.0) -> FloatArray:
    """Global load vector of the bow with every section turned by ψ (rad), N and N·m."""
    out = np.zeros(system.n_dof)
    if system.bow_load.size:
        f = rotate_pairs(system.bow_load, np.full(system.mesh.n_node, psi))
        base = DOF_PER_NODE * np.arange(system.mesh.n_node)
        for k, d in enumerate((UX, UY, TX, TY)):
            out[base + d] = f[:, k]
    return out
