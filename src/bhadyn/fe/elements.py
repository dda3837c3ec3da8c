r"""Two-node 3-D beam element, 12 DOF: kernels vectorised over elements.

Element DOFs are those of its two nodes in the order of :mod:`bhadyn.model.mesh`::

    [ux1 uy1 uz1 θx1 θy1 θz1  ux2 uy2 uz2 θx2 θy2 θz2]

Bending in the x–z plane uses (ux, θy) with θy = +∂ux/∂z; bending in the y–z plane uses
(uy, θx) with θx = −∂uy/∂z. Both planes share one set of plane shape functions on
``[v1, β1, v2, β2]`` with β the slope ∂v/∂z; the y–z plane enters with the sign vector
``[1, −1, 1, −1]``.

The plane shape functions are those of Friedman & Kosmatka (1993) for a Timoshenko beam with
shear parameter :math:`\Phi = 12 EI / (\kappa G A L^2)`; :math:`\Phi = 0` gives the cubic
Hermite (Euler–Bernoulli) element. All matrices are integrated by 4-point Gauss quadrature,
exact for these polynomials:

.. math::

    M &= \int \rho A\, N_v^T N_v + \rho I\, N_\beta^T N_\beta \,dz,\qquad
    K = \int EI\, N_\beta'^T N_\beta' + \kappa G A (N_v' - N_\beta)^T(N_v' - N_\beta)\,dz,\\
    K_g &= \int N_v'^T N_v' \,dz \ \text{(per newton of tension)},\qquad
    G = \int \rho I_p (N_{\theta x}^T N_{\theta y} - N_{\theta y}^T N_{\theta x})\,dz
    \ \text{(per rad/s of spin about +z)}.

The gyroscopic matrix follows from the spin angular momentum :math:`I_p\Omega\,\hat e_3` with
the section axis :math:`\hat e_3 \approx (\theta_y, -\theta_x, 1)`; it enters the equations
as :math:`+\Omega_z G \dot q` with :math:`\Omega_z` the spin about +z.

Axial (uz) and torsional (θz) DOFs use linear shape functions. Shapes: element arrays are
``(n_elem, 12, 12)``; all values SI.

References
----------
1. Friedman, Z., Kosmatka, J.B. (1993) An improved two-node Timoshenko beam finite element.
   Computers & Structures 47(3), 473–481.
2. Przemieniecki, J.S. (1968) Theory of Matrix Structural Analysis. McGraw-Hill.
3. Nelson, H.D., McVaugh, J.M. (1976) The dynamics of rotor-bearing systems using finite
   elements. J. Eng. Ind. 98(2), 593–600.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "ElementMatrices",
    "element_matrices",
    "distributed_load_vectors",
    "shear_coefficient",
    "plane_shape_functions",
    "XZ",
    "YZ",
    "YZ_SIGN",
]

#: Element DOF indices of the x–z bending plane [ux1, θy1, ux2, θy2].
XZ = np.array([0, 4, 6, 10])
#: Element DOF indices of the y–z bending plane [uy1, θx1, uy2, θx2].
YZ = np.array([1, 3, 7, 9])
#: Plane slope β = −θx in the y–z plane.
YZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])
AXIAL = np.array([2, 8])
TORSION = np.array([5, 11])

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
#: Quadrature points and weights on ξ ∈ [0, 1].
XI = 0.5 * (_GAUSS_X + 1.0)
WEIGHTS = 0.5 * _GAUSS_W


def shear_coefficient(poisson_ratio: FloatArray, diameter_ratio: FloatArray) -> FloatArray:
    """Cowper's shear coefficient κ of a hollow circular section.

    Parameters
    ----------
    poisson_ratio : ν, shape (n,)
    diameter_ratio : inner/outer diameter m, shape (n,)
    """
    nu = np.asarray(poisson_ratio, dtype=float)
    m2 = np.asarray(diameter_ratio, dtype=float) ** 2
    a = (1.0 + m2) ** 2
    kappa: FloatArray = 6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
    return kappa


def plane_shape_functions(
    xi: FloatArray, length: FloatArray, phi: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Plane shape functions at ξ for each element.

    Parameters
    ----------
    xi : points in [0, 1], shape (n_q,)
    length : element lengths, shape (n_elem,), m
    phi : shear parameters Φ, shape (n_elem,)

    Returns
    -------
    Nv, Nb, dNv, dNb : each shape (n_elem, n_q, 4); displacement and slope functions and
        their z-derivatives (1/m) on [v1, β1, v2, β2].
    """
    x = np.asarray(xi)[None, :]
    L = np.asarray(length)[:, None]
    p = np.asarray(phi)[:, None]
    c = 1.0 / (1.0 + p)
    x2, x3 = x * x, x * x * x
    Nv = np.stack(
        [
            c * (2 * x3 - 3 * x2 - p * x + 1 + p),
            c * L * (x3 - (2 + p / 2) * x2 + (1 + p / 2) * x),
            c * (-2 * x3 + 3 * x2 + p * x),
            c * L * (x3 - (1 - p / 2) * x2 - (p / 2) * x),
        ],
        axis=-1,
    )
    dNv = np.stack(
        [
            c * (6 * x2 - 6 * x - p) / L,
            c * (3 * x2 - (4 + p) * x + (1 + p / 2)),
            c * (-6 * x2 + 6 * x + p) / L,
            c * (3 * x2 - (2 - p) * x - p / 2),
        ],
        axis=-1,
    )
    Nb = np.stack(
        [
            c * 6 * (x2 - x) / L,
            c * (3 * x2 - (4 + p) * x + 1 + p),
            -c * 6 * (x2 - x) / L,
            c * (3 * x2 - (2 - p) * x),
        ],
        axis=-1,
    )
    dNb = np.stack(
        [
            c * 6 * (2 * x - 1) / L**2,
            c * (6 * x - (4 + p)) / L,
            -c * 6 * (2 * x - 1) / L**2,
            c * (6 * x - (2 - p)) / L,
        ],
        axis=-1,
    )
    shape = (L.shape[0], x.shape[1], 4)
    return (
        np.broadcast_to(Nv, shape),
        np.broadcast_to(Nb, shape),
        np.broadcast_to(dNv, shape),
        np.broadcast_to(dNb, shape),
    )


def _integrate(a: FloatArray, b: FloatArray, length: FloatArray) -> FloatArray:
    """∫ aᵀ b dz over each element; a, b shape (n_elem, n_q, k) → (n_elem, k, k)."""
    out: FloatArray = np.einsum("q,eqi,eqj->eij", WEIGHTS, a, b) * length[:, None, None]
    return out


def _both_planes(plane: FloatArray) -> FloatArray:
    """Place a (n_elem, 4, 4) plane matrix into both bending planes of (n_elem, 12, 12)."""
    out = np.zeros((plane.shape[0], 12, 12))
    out[:, XZ[:, None], XZ[None, :]] = plane
    out[:, YZ[:, None], YZ[None, :]] = plane * np.outer(YZ_SIGN, YZ_SIGN)
    return out


def _bar(values: FloatArray, idx: NDArray[np.intp], mass: bool) -> FloatArray:
    """Linear two-node bar: k [[1,-1],[-1,1]] or m/6 [[2,1],[1,2]] into (n_elem, 12, 12)."""
    base = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0 if mass else np.array([[1, -1], [-1, 1.0]])
    out = np.zeros((values.shape[0], 12, 12))
    out[:, idx[:, None], idx[None, :]] = values[:, None, None] * base
    return out


@dataclass(frozen=True)
class ElementMatrices:
    """Element matrices, each shape (n_elem, 12, 12), SI.

    ``geometric`` is per newton of axial tension; ``gyroscopic`` per rad/s of spin about +z.
    """

    mass: FloatArray
    stiffness: FloatArray
    geometric: FloatArray
    gyroscopic: FloatArray


def element_matrices(
    length: FloatArray,
    area: FloatArray,
    second_moment: FloatArray,
    density: FloatArray,
    youngs_modulus: FloatArray,
    shear_modulus: FloatArray,
    *,
    shear_coefficients: FloatArray | None = None,
    lateral_added_mass: FloatArray | None = None,
) -> ElementMatrices:
    """Mass, stiffness, unit geometric stiffness and unit gyroscopic matrices.

    Parameters
    ----------
    length, area, second_moment : m, m², m⁴, shape (n_elem,)
    density, youngs_modulus, shear_modulus : kg/m³, Pa, Pa, shape (n_elem,)
    shear_coefficients : κ per element for Timoshenko beams; None for Euler–Bernoulli
    lateral_added_mass : extra lateral mass per length (fluid), kg/m, shape (n_elem,)
    """
    L = np.asarray(length, dtype=float)
    A = np.asarray(area, dtype=float)
    Iy = np.asarray(second_moment, dtype=float)
    Ip = 2.0 * Iy
    rho = np.asarray(density, dtype=float)
    E = np.asarray(youngs_modulus, dtype=float)
    G = np.asarray(shear_modulus, dtype=float)
    if shear_coefficients is None:
        phi = np.zeros_like(L)
    else:
        phi = 12.0 * E * Iy / (np.asarray(shear_coefficients) * G * A * L**2)
    Nv, Nb, dNv, dNb = plane_shape_functions(XI, L, phi)

    lateral_mass = rho * A if lateral_added_mass is None else rho * A + lateral_added_mass
    m_plane = lateral_mass[:, None, None] * _integrate(Nv, Nv, L) + (rho * Iy)[
        :, None, None
    ] * _integrate(Nb, Nb, L)
    k_plane = (E * Iy)[:, None, None] * _integrate(dNb, dNb, L)
    if shear_coefficients is not None:
        gamma = dNv - Nb
        kga = np.asarray(shear_coefficients) * G * A
        k_plane = k_plane + kga[:, None, None] * _integrate(gamma, gamma, L)
    kg_plane = _integrate(dNv, dNv, L)

    mass = (
        _both_planes(m_plane) + _bar(rho * A * L, AXIAL, True) + _bar(rho * Ip * L, TORSION, True)
    )
    stiffness = (
        _both_planes(k_plane) + _bar(E * A / L, AXIAL, False) + _bar(G * Ip / L, TORSION, False)
    )
    geometric = _both_planes(kg_plane)

    # Slope functions mapped to the 12 element DOFs: θy = Nb·q[XZ], θx = −Nb·(s ⊙ q[YZ]).
    n_elem, n_q = L.shape[0], XI.shape[0]
    nty = np.zeros((n_elem, n_q, 12))
    ntx = np.zeros((n_elem, n_q, 12))
    nty[:, :, XZ] = Nb
    ntx[:, :, YZ] = -Nb * YZ_SIGN
    gyro = (rho * Ip)[:, None, None] * (_integrate(ntx, nty, L) - _integrate(nty, ntx, L))
    return ElementMatrices(mass=mass, stiffness=stiffness, geometric=geometric, gyroscopic=gyro)


def distributed_load_vectors(
    length: FloatArray, qx: FloatArray, qy: FloatArray, qz: FloatArray
) -> FloatArray:
    """Consistent nodal loads of uniform line loads on each element.

    Parameters
    ----------
    length : element lengths, shape (n_elem,), m
    qx, qy, qz : line loads, shape (n_elem,), N/m

    Returns
    -------
    f : shape (n_elem, 12), N and N·m
    """
    L = np.asarray(length, dtype=float)
    f = np.zeros((L.shape[0], 12))
    plane = np.stack([L / 2, L**2 / 12, L / 2, -(L**2) / 12], axis=-1)
    f[:, XZ] = np.asarray(qx)[:, None] * plane
    f[:, YZ] = np.asarray(qy)[:, None] * plane * YZ_SIGN
    f[:, [2, 8]] = (np.asarray(qz) * L / 2)[:, None]
    return f
