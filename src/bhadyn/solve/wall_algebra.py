"""Linear algebra of the wall shared by statics, on-wall modes and buckling: symmetric sparse
matrices in upper banded storage, whether one is positive definite, and the map that keeps
only the tangential motion of the nodes held on the wall."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import LinAlgError, cholesky_banded

__all__ = ["DEFINITE_RTOL", "banded_cholesky", "is_definite", "tangent_map"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _upper_banded(H: sp.spmatrix, min_width: int = 0) -> tuple[FloatArray, int]:
    """Upper banded storage of the symmetric sparse ``H`` and its half-bandwidth (at least
    ``min_width``)."""
    a = sp.triu(H).tocoo()
    width = max(int(np.max(a.col - a.row)) if a.nnz else 0, min_width)
    ab = np.zeros((width + 1, H.shape[0]))
    np.add.at(ab, (width + a.row - a.col, a.col), a.data)
    return ab, width


def banded_cholesky(ab: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """The banded Cholesky factor of ``ab`` (upper storage), or None where ``ab`` is not
    finite or not positive definite."""
    if not np.all(np.isfinite(ab)):
        return None
    try:
        return np.asarray(cholesky_banded(ab, lower=False, check_finite=False))
    except LinAlgError:
        return None


#: ``H`` counts as positive definite when ``H − τ diag(|H|)`` is, τ this: a stated margin, so
#: that a matrix whose smallest eigenvalue (scaled by its diagonal) sits within round-off of
#: zero is not called definite on one processor and indefinite on another. Stability verdicts
#: seen so far hold by 5e-8 or more either way (+3e-7 and −2e-7 on ``lab-rig`` either side of
#: its buckling WOB on the wall).
DEFINITE_RTOL = 1e-10


def is_definite(H: sp.spmatrix, rtol: float = DEFINITE_RTOL) -> bool:
    """Whether the symmetric sparse ``H`` is positive definite by the margin ``rtol``: whether
    the Cholesky factorisation of ``H − rtol · diag(|H|)`` succeeds."""
    if H.shape[0] == 0:
        return True
    shifted = H - sp.diags(rtol * np.abs(H.diagonal())) if rtol > 0 else H
    return banded_cholesky(_upper_banded(shifted)[0]) is not None


def tangent_map(
    n: int,
    ix: IntArray,
    iy: IntArray,
    nx: FloatArray,
    ny: FloatArray,
    held: IntArray | None = None,
) -> sp.csr_matrix:
    """The map T, shape (n, n_reduced), from reduced coordinates to ``n`` DOFs with the nodes
    whose (ux, uy) are the DOFs ``ix``, ``iy`` held on the wall of unit normal (nx, ny): each
    such pair becomes one coordinate along the tangent (−ny, nx), at its ux place; the DOFs
    ``held`` are dropped (held fixed); every other DOF maps to itself."""
    keep = np.ones(n, dtype=bool)
    keep[iy] = False
    if held is not None:
        keep[held] = False
    col = np.cumsum(keep) - 1
    others = np.flatnonzero(keep & ~np.isin(np.arange(n), ix))
    T: sp.csr_matrix = sp.coo_matrix(
        (
            np.r_[np.ones(others.size), -ny, nx],
            (np.r_[others, ix, iy], np.r_[col[others], col[ix], col[ix]]),
        ),
        shape=(n, int(keep.sum())),
    ).tocsr()
    return T
