r"""Work-equivalent nodal loads of distributed causes that are not gravity: the bows.

A bowed collar's elastic force on the displacement from its bowed shape is :math:`K q - f_b`,
with :math:`f_b = \sum_e \int_e EI\, N_\beta'^{\,T}\kappa_0\,ds + \sum_k EI\,\Delta\theta_k\,
N_\beta'^{\,T}(s_k)` from the reference curvature :math:`\kappa_0` and the kinks
:math:`\Delta\theta_k` (docs/theory.md, "Bow"). Computed once, in the sections' frame at t = 0,
as nodal values [fx, fy, mx, my] on [ux, uy, θx, θy]; N and N·m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe.elements import XZ, YZ, YZ_SIGN, plane_shape_functions
from bhadyn.model import Bow, Mesh, bow_curvature

FloatArray = NDArray[np.float64]

__all__ = ["bow_load"]

#: Gauss points per element for the smooth part of the reference curvature.
_N_GAUSS = 12


def _plane_load(mesh: Mesh, kappa_plane: FloatArray, xi: FloatArray, w: FloatArray) -> FloatArray:
    """∫ EI dNbᵀ κ ds per element; kappa_plane (n_elem, n_q) → (n_elem, 4)."""
    L = mesh.length
    _, _, _, dNb = plane_shape_functions(xi, L, np.zeros_like(L))
    EI = mesh.youngs_modulus * mesh.second_moment
    out: FloatArray = np.einsum("q,eqi,eq->ei", w, dNb, kappa_plane) * (EI * L)[:, None]
    return out


def bow_load(bows: tuple[Bow, ...], mesh: Mesh) -> FloatArray:
    """Equivalent nodal load of a string's bows in the sections' frame at t = 0: the
    work-equivalent load of the reference curvature (:mod:`bhadyn.model.imperfections`).

    Returns
    -------
    shape (n_node, 4): [fx, fy, mx, my] on the DOFs [ux, uy, θx, θy]; N and N·m.
    """
    out = np.zeros((mesh.n_node, 4))
    for bow in bows:
        out += _single_bow_load(bow, mesh)
    return out


def _single_bow_load(bow: Bow, mesh: Mesh) -> FloatArray:
    out = np.zeros((mesh.n_node, 4))
    if bow.shape == "none":
        return out
    L_total = float(mesh.s[-1])
    gx, gw = np.polynomial.legendre.leggauss(_N_GAUSS)
    xi, w = 0.5 * (gx + 1.0), 0.5 * gw
    s_q = mesh.s[:-1, None] + mesh.length[:, None] * xi[None, :]
    kappa, kinks = bow_curvature(bow, s_q, L_total)
    fe = np.zeros((mesh.n_elem, 12))
    fe[:, XZ] += _plane_load(mesh, kappa.real, xi, w)
    fe[:, YZ] += _plane_load(mesh, kappa.imag, xi, w) * YZ_SIGN
    EI = mesh.youngs_modulus * mesh.second_moment
    for s_k, jump in kinks:
        # a kink on a node is shared by the two elements that meet there
        hits = np.flatnonzero((mesh.s[:-1] <= s_k + 1e-12) & (mesh.s[1:] >= s_k - 1e-12))
        for e in hits:
            xk = np.array([(s_k - mesh.s[e]) / mesh.length[e]])
            Le = mesh.length[e : e + 1]
            _, _, _, dNb = plane_shape_functions(xk, Le, np.zeros(1))
            row = EI[e] * dNb[0, 0] / hits.size
            fe[e, XZ] += row * jump.real
            fe[e, YZ] += row * jump.imag * YZ_SIGN
    # element → node: [ux, uy, θx, θy] = element DOFs [0, 1, 3, 4] and [6, 7, 9, 10]
    out[:-1] += fe[:, [0, 1, 3, 4]]
    out[1:] += fe[:, [6, 7, 9, 10]]
    return out
