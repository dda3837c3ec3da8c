r"""Imperfections of real collars: initial bend (bow) and mass eccentricity.

**Bow.** A bowed collar has a stress-free centreline :math:`z_0(s) = x_0 + i y_0` (complex
offset in the section's own frame) that turns with the string. With an Euler–Bernoulli
bending energy :math:`\tfrac12\int EI\,|u'' - \kappa_0|^2\,ds`, the elastic force on the
displacement from the bowed shape, :math:`K(q - q_0)`, is :math:`K q - f_b` with the
work-equivalent load of the reference curvature :math:`\kappa_0 = z_0''`,

.. math::

    f_b = \sum_e \int_e EI\, N_\beta'^{\,T}\,\kappa_0(s)\, ds
          + \sum_k EI\,\Delta\theta_k\, N_\beta'^{\,T}(s_k),

where :math:`N_\beta'` maps element DOFs to curvature and :math:`\Delta\theta_k` are the slope
jumps (kinks) of :math:`z_0` at interior points. Only the curvature of the reference shape
loads the string: its rigid-body part does nothing, and supports that the bowed shape does
not fit (a clamped end) bend it as they would the real collar. The load is computed once,
in the frame of the sections at t = 0, as nodal values [fx, fy, mx, my]; during a run each
node's pair of vectors turns with that node's rotation angle ψ (drive angle plus twist):
:math:`f_{b,j}(\psi_j) = R(\psi_j) f_{b,j}(0)`.

**Mass eccentricity.** The mass centre of a section of mass m sits :math:`e` from its
geometric centre at the angle ψ. From the kinetic energy of the rigid section, the loads on
the centre's DOFs (moved to the right-hand side) are the centrifugal and tangential terms

.. math::

    f_{x} + i f_{y} = m e\,(\dot\psi^2 - i\ddot\psi)\,e^{i\psi},\qquad
    M_z = m e\,(\ddot u_x \sin\psi - \ddot u_y \cos\psi) - m g_\perp e \cos\psi,

with :math:`\dot\psi` the section's actual spin (drive speed plus twist rate), the gravity
torque of the offset weight (:math:`g_\perp = g \sin i` across the hole), and the added polar
inertia :math:`m e^2` on the torsional DOF (in the mass matrix).

All values SI; nodal arrays have shape (n_node, …).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe.elements import XZ, YZ, YZ_SIGN, plane_shape_functions
from bhadyn.model import Mesh

if TYPE_CHECKING:
    from bhadyn.model import BHAModel, Bow, Eccentricity

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = [
    "bow_offset",
    "bow_curvature",
    "bow_load",
    "bow_chord_offset_max",
    "eccentricity_profile",
    "node_masses",
    "rotate_pairs",
]

#: Gauss points per element for the smooth part of the reference curvature.
_N_GAUSS = 12


def _half_sine_span(bow: Bow, length: float) -> tuple[float, float]:
    end = length if bow.end is None else bow.end
    return bow.start, end


def _profile_spline(bow: Bow) -> tuple[FloatArray, object]:
    from scipy.interpolate import CubicSpline

    rows = np.asarray(bow.profile, dtype=float)
    s = rows[:, 0]
    z = rows[:, 1] * np.exp(1j * rows[:, 2])
    return s, CubicSpline(s, z, bc_type="natural")


def bow_offset(bow: Bow, s: FloatArray, length: float) -> ComplexArray:
    """Reference offset z0 = x0 + i y0 of the bowed centreline at ``s`` (m), in the
    sections' frame at t = 0; m. Its rigid-body part is arbitrary (see ``bow_chord_offset``).
    """
    s = np.asarray(s, dtype=float)
    direction = np.exp(1j * bow.phase)
    if bow.shape == "none":
        return np.zeros(s.shape, dtype=complex)
    if bow.shape == "half_sine":
        a, b = _half_sine_span(bow, length)
        inside = (s >= a) & (s <= b)
        return np.where(inside, bow.amplitude * np.sin(np.pi * (s - a) / (b - a)), 0.0) * direction
    if bow.shape == "bend":
        # the collar turns by −angle (toward −phase) above the bend, so that relative to the
        # line through its ends the bend's vertex stands out toward +phase
        return -bow.angle * np.maximum(0.0, s - bow.position) * direction
    knots, spl = _profile_spline(bow)
    lo, hi = knots[0], knots[-1]
    sc = np.clip(s, lo, hi)
    z = spl(sc)  # type: ignore[operator]
    slope_lo, slope_hi = spl(lo, 1), spl(hi, 1)  # type: ignore[operator]
    z = np.where(s < lo, z + slope_lo * (s - lo), z)
    z = np.where(s > hi, z + slope_hi * (s - hi), z)
    return np.asarray(z, dtype=complex)


def bow_curvature(
    bow: Bow, s: FloatArray, length: float
) -> tuple[ComplexArray, list[tuple[float, complex]]]:
    """Smooth reference curvature z0''(s) (1/m) at ``s`` and the kinks [(s_k, Δslope_k)] (rad).

    Kinks at the string's ends are dropped: there the supports, not the shape, set the slope.
    """
    s = np.asarray(s, dtype=float)
    direction = np.exp(1j * bow.phase)
    kinks: list[tuple[float, complex]] = []
    kappa = np.zeros(s.shape, dtype=complex)
    if bow.shape == "half_sine":
        a, b = _half_sine_span(bow, length)
        k = np.pi / (b - a)
        inside = (s > a) & (s < b)
        kappa = np.where(inside, -bow.amplitude * k * k * np.sin(k * (s - a)), 0.0) * direction
        jump = bow.amplitude * k * direction
        kinks = [(a, jump), (b, jump)]
    elif bow.shape == "bend":
        kinks = [(bow.position, -bow.angle * direction)]
    elif bow.shape == "profile":
        knots, spl = _profile_spline(bow)
        inside = (s >= knots[0]) & (s <= knots[-1])
        kappa = np.where(inside, spl(np.clip(s, knots[0], knots[-1]), 2), 0.0)  # type: ignore[operator]
    tol = 1e-9 * length
    kinks = [(sk, d) for sk, d in kinks if tol < sk < length - tol and d != 0]
    return np.asarray(kappa, dtype=complex), kinks


def bow_chord_offset_max(bows: tuple[Bow, ...], s: FloatArray, length: float) -> FloatArray:
    """|offset| of the bowed centreline (all bows added) from the straight line through its
    two ends at ``s``, m."""
    s = np.asarray(s, dtype=float)
    z = np.zeros(s.shape, dtype=complex)
    ends = np.zeros(2, dtype=complex)
    for bow in bows:
        z += bow_offset(bow, s, length)
        ends += bow_offset(bow, np.array([0.0, length]), length)
    chord = ends[0] + (ends[1] - ends[0]) * s / length
    return np.abs(z - chord)


def _plane_load(mesh: Mesh, kappa_plane: FloatArray, xi: FloatArray, w: FloatArray) -> FloatArray:
    """∫ EI dNbᵀ κ ds per element; kappa_plane (n_elem, n_q) → (n_elem, 4)."""
    L = mesh.length
    _, _, _, dNb = plane_shape_functions(xi, L, np.zeros_like(L))
    EI = mesh.youngs_modulus * mesh.second_moment
    return np.einsum("q,eqi,eq->ei", w, dNb, kappa_plane) * (EI * L)[:, None]


def bow_load(model: BHAModel, mesh: Mesh) -> FloatArray:
    """Equivalent nodal load of the model's bows in the sections' frame at t = 0.

    Returns
    -------
    shape (n_node, 4): [fx, fy, mx, my] on the DOFs [ux, uy, θx, θy]; N and N·m.
    """
    out = np.zeros((mesh.n_node, 4))
    for bow in model.bows:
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


def node_masses(mesh: Mesh) -> FloatArray:
    """Tributary mass of each node, kg, shape (n_node,)."""
    m_elem = mesh.mass_per_length * mesh.length
    m_node = np.zeros(mesh.n_node)
    m_node[:-1] += m_elem / 2
    m_node[1:] += m_elem / 2
    return m_node


def eccentricity_profile(ecc: Eccentricity, s: FloatArray, length: float) -> FloatArray:
    """e(s), m: the magnitude times the shape (uniform or half-sine)."""
    s = np.asarray(s, dtype=float)
    if ecc.shape == "uniform":
        return np.full(s.shape, ecc.magnitude)
    return ecc.magnitude * np.sin(np.pi * s / length)


def rotate_pairs(vec: FloatArray, psi: FloatArray) -> FloatArray:
    """Turn the pairs (x, y) of ``vec`` (n, 2k) by ψ (n,) rad counterclockwise about +z."""
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    x, y = vec[:, 0::2], vec[:, 1::2]
    out = np.empty_like(vec)
    out[:, 0::2] = c * x - s * y
    out[:, 1::2] = s * x + c * y
    return out


def chord_fit_problems(model: BHAModel) -> list[str]:
    """Why the model's bow or eccentricity is physically impossible (empty when fine)."""
    problems: list[str] = []
    L = model.length
    edges = np.concatenate([[0.0], np.cumsum([sec.length for sec in model.bha.sections])])
    ecc = model.eccentricity
    for i, sec in enumerate(model.bha.sections):
        s = np.linspace(edges[i], edges[i + 1], 201)
        radius = sec.outer_diameter / 2
        e_max = float(np.max(eccentricity_profile(ecc, s, L)))
        if e_max >= radius:
            problems.append(
                f"eccentricity.magnitude: {ecc.magnitude} m puts the mass centre of "
                f"bha.sections.{i} {e_max:.4g} m off its axis, outside the section; allowed: "
                f"less than its outer radius {radius:.4g} m"
            )
        if sec.kind == "bit" or not model.bows:
            continue
        clearance = (model.wellbore.diameter - sec.wall_contact_diameter) / 2
        offset = float(np.max(bow_chord_offset_max(model.bows, s, L)))
        if offset > clearance * (1 + 1e-9) + 1e-12:
            problems.append(
                f"bows: the bowed centreline stands {offset:.4g} m off the line through the "
                f"string's ends in bha.sections.{i}, more than its radial clearance "
                f"{clearance:.4g} m: it does not fit in the hole; allowed: at most the "
                "clearance"
            )
    for k, bow in enumerate(model.bows):
        placed = (("start", bow.start), ("end", bow.end), ("position", bow.position))
        for name, value in placed:
            if value is not None and value > L * (1 + 1e-12):
                problems.append(
                    f"bows.{k}.{name}: {value} m is outside the string; allowed: 0 to {L} m"
                )
        if bow.shape == "profile" and (
            bow.profile[0][0] < 0 or bow.profile[-1][0] > L * (1 + 1e-12)
        ):
            problems.append(f"bows.{k}.profile: s must lie within the string, 0 to {L} m")
    return problems


def magnitude_note(model: BHAModel) -> dict[str, float]:
    """Derived numbers of the imperfections (SI) for ``bhadyn check``."""
    L = model.length
    s = np.linspace(0.0, L, 2001)
    omega = model.operation.rotary_speed
    from bhadyn.model import GRAVITY

    g_perp = GRAVITY * math.sin(model.wellbore.inclination)
    e = eccentricity_profile(model.eccentricity, s, L)
    return {
        "bow_max_offset_m": float(np.max(bow_chord_offset_max(model.bows, s, L))),
        "eccentricity_max_m": float(np.max(e)),
        "centrifugal_to_gravity": float(np.max(e) * omega**2 / g_perp) if g_perp > 0 else math.inf,
    }
