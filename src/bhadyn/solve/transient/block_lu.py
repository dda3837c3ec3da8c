"""Block-tridiagonal linear algebra over 6×6 node blocks, compiled: products, the block LU
(block Thomas algorithm, with partial pivoting inside each diagonal block) and its solve.

Storage as :class:`bhadyn.fe.blocks.BlockTridiagonal`: ``D`` (n, 6, 6), ``U`` and ``L``
(n − 1, 6, 6). The iteration matrix of a time step is dominated by its mass and stiffness
terms, so the block elimination needs no pivoting across blocks.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bhadyn.jit import jit

FloatArray = NDArray[np.float64]

__all__ = ["block_factor", "block_matvec_add", "block_solve"]

B = 6


@jit
def _invert(work: FloatArray, out: FloatArray) -> bool:
    """out = A⁻¹ for a 6×6 block ``work`` (overwritten) by Gauss–Jordan with partial pivoting;
    False if singular."""
    for i in range(B):
        for j in range(B):
            out[i, j] = 1.0 if i == j else 0.0
    for col in range(B):
        piv = col
        big = abs(work[col, col])
        for r in range(col + 1, B):
            if abs(work[r, col]) > big:
                big = abs(work[r, col])
                piv = r
        if not big > 0.0:
            return False
        if piv != col:
            for j in range(B):
                work[col, j], work[piv, j] = work[piv, j], work[col, j]
                out[col, j], out[piv, j] = out[piv, j], out[col, j]
        inv = 1.0 / work[col, col]
        for j in range(B):
            work[col, j] *= inv
            out[col, j] *= inv
        for r in range(B):
            if r != col:
                f = work[r, col]
                if f != 0.0:
                    for j in range(B):
                        work[r, j] -= f * work[col, j]
                        out[r, j] -= f * out[col, j]
    return True


@jit
def block_factor(
    D: FloatArray, U: FloatArray, L: FloatArray, Dinv: FloatArray, W: FloatArray
) -> bool:
    """Factor the block-tridiagonal matrix (D, U, L): ``Dinv[i]`` the inverse of the i-th
    pivot block, ``W[i] = L[i] Dinv[i]``; False if a pivot block is singular."""
    n = D.shape[0]
    piv = np.empty((B, B))
    piv[:, :] = D[0]
    if not _invert(piv, Dinv[0]):
        return False
    for i in range(1, n):
        for a in range(B):
            for b in range(B):
                acc = 0.0
                for c in range(B):
                    acc += L[i - 1, a, c] * Dinv[i - 1, c, b]
                W[i - 1, a, b] = acc
        for a in range(B):
            for b in range(B):
                acc = D[i, a, b]
                for c in range(B):
                    acc -= W[i - 1, a, c] * U[i - 1, c, b]
                piv[a, b] = acc
        if not _invert(piv, Dinv[i]):
            return False
    return True


@jit
def block_solve(
    Dinv: FloatArray, W: FloatArray, U: FloatArray, r: FloatArray, x: FloatArray
) -> None:
    """x = A⁻¹ r with the factors of :func:`block_factor`; r and x of shape (6 n,)."""
    n = Dinv.shape[0]
    y = r.copy()
    for i in range(1, n):
        for a in range(B):
            acc = 0.0
            for b in range(B):
                acc += W[i - 1, a, b] * y[B * (i - 1) + b]
            y[B * i + a] -= acc
    rhs = np.empty(B)
    for i in range(n - 1, -1, -1):
        for a in range(B):
            rhs[a] = y[B * i + a]
        if i < n - 1:
            for a in range(B):
                acc = 0.0
                for b in range(B):
                    acc += U[i, a, b] * x[B * (i + 1) + b]
                rhs[a] -= acc
        for a in range(B):
            acc = 0.0
            for b in range(B):
                acc += Dinv[i, a, b] * rhs[b]
            x[B * i + a] = acc


@jit
def block_matvec_add(
    D: FloatArray, U: FloatArray, L: FloatArray, x: FloatArray, alpha: float, out: FloatArray
) -> None:
    """out += alpha (D, U, L) x, x and out of shape (6 n,)."""
    n = D.shape[0]
    for i in range(n):
        for a in range(B):
            acc = 0.0
            for b in range(B):
                acc += D[i, a, b] * x[B * i + b]
            if i < n - 1:
                for b in range(B):
                    acc += U[i, a, b] * x[B * (i + 1) + b]
            if i > 0:
                for b in range(B):
                    acc += L[i - 1, a, b] * x[B * (i - 1) + b]
            out[B * i + a] += alpha * acc
