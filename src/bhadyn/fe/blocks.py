"""System matrices as block-tridiagonal node blocks: the storage of the compiled step.

A beam element couples two neighbouring nodes, so a global matrix on the node-major DOF order
of :mod:`bhadyn.model.mesh` is block tridiagonal with 6×6 blocks: ``D[i]`` couples node i with
itself, ``U[i]`` node i with node i + 1 and ``L[i]`` node i + 1 with node i. Constrained DOFs
are removed by zeroing their rows and columns (the step puts 1 on their diagonal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from bhadyn.model import DOF_PER_NODE

FloatArray = NDArray[np.float64]

__all__ = ["BlockTridiagonal", "to_blocks"]


@dataclass(frozen=True)
class BlockTridiagonal:
    """``D`` (n_node, 6, 6), ``U`` and ``L`` (n_node − 1, 6, 6), in the matrix's units."""

    D: FloatArray
    U: FloatArray
    L: FloatArray


def to_blocks(A: sp.spmatrix, n_node: int, free: NDArray[np.bool_]) -> BlockTridiagonal:
    """The node blocks of a global matrix ``A`` (n_dof, n_dof), with the rows and columns of
    the DOFs where ``free`` (n_dof,) is False set to zero.

    Raises ValueError when ``A`` couples nodes that are not neighbours.
    """
    coo = A.tocoo()
    keep = free[coo.row] & free[coo.col]
    row, col, val = coo.row[keep], coo.col[keep], coo.data[keep]
    ni, nj = row // DOF_PER_NODE, col // DOF_PER_NODE
    li, lj = row % DOF_PER_NODE, col % DOF_PER_NODE
    if np.any(np.abs(ni - nj) > 1):
        raise ValueError("matrix couples nodes that are not neighbours")
    D = np.zeros((n_node, DOF_PER_NODE, DOF_PER_NODE))
    U = np.zeros((max(n_node - 1, 0), DOF_PER_NODE, DOF_PER_NODE))
    L = np.zeros_like(U)
    on = ni == nj
    up = nj == ni + 1
    lo = ni == nj + 1
    np.add.at(D, (ni[on], li[on], lj[on]), val[on])
    np.add.at(U, (ni[up], li[up], lj[up]), val[up])
    np.add.at(L, (nj[lo], li[lo], lj[lo]), val[lo])
    return BlockTridiagonal(D, U, L)
