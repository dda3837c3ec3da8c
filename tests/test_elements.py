"""Beam kernels and assembly (bhadyn.fe.elements, bhadyn.fe.assembly): STYLE §7.1 invariants.

Element DOFs: [ux1 uy1 uz1 θx1 θy1 θz1  ux2 uy2 uz2 θx2 θy2 θz2] (bhadyn.model.mesh). Every
expected number is derived here from the section and material data, never from the kernel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bhadyn.fe import (
    axial_force,
    build_system,
    distributed_load_vectors,
    element_matrices,
    scatter,
    shear_coefficient,
)
from bhadyn.model import build_mesh
from conftest import GRAVITY, uniform_model

# A stubby steel tube, so that rotary inertia, shear and the gyroscopic terms are not negligible.
L_E = 0.7  # m
OD, ID = 0.2, 0.08  # m
E, NU, RHO = 210e9, 0.3, 7850.0
G_MOD = E / (2 * (1 + NU))
AREA = math.pi / 4 * (OD**2 - ID**2)
I2 = math.pi / 64 * (OD**4 - ID**4)
KAPPA = float(shear_coefficient(np.array([NU]), np.array([ID / OD]))[0])


def _matrices(length=L_E, kappa=None, z0=None):
    one = np.ones(1)
    return element_matrices(
        length * one,
        AREA * one,
        I2 * one,
        RHO * one,
        E * one,
        G_MOD * one,
        shear_coefficients=None if kappa is None else kappa * one,
    )


def rigid_body_modes(z1: float, z2: float) -> np.ndarray:
    """Six rigid-body motions of a two-node element on the z axis, shape (6, 12).

    Small rotation θ about the origin: u = θ × r with r = (0, 0, z) at each node.
    About x: e_x × e_z = −e_y, so uy = −z, θx = 1. About y: e_y × e_z = +e_x, so ux = +z,
    θy = 1. About z: a point on the axis does not move; θz = 1.
    """
    modes = np.zeros((6, 12))
    for k, z in enumerate((z1, z2)):
        o = 6 * k
        modes[0, o + 0] = 1.0  # translation x
        modes[1, o + 1] = 1.0  # translation y
        modes[2, o + 2] = 1.0  # translation z
        modes[3, o + 1], modes[3, o + 3] = -z, 1.0  # rotation about x
        modes[4, o + 0], modes[4, o + 4] = z, 1.0  # rotation about y
        modes[5, o + 5] = 1.0  # rotation about z
    return modes


@pytest.mark.parametrize("kappa", [None, KAPPA], ids=["euler", "timoshenko"])
def test_element_matrices_are_symmetric(kappa):
    em = _matrices(kappa=kappa)
    for name in ("mass", "stiffness", "geometric"):
        A = getattr(em, name)[0]
        # Built from ∫ Nᵀ N products: symmetric to rounding (1e-13 of the largest entry).
        assert_allclose(A, A.T, rtol=0, atol=1e-13 * np.abs(A).max(), err_msg=name)
    # Mass and elastic stiffness are positive (semi-)definite.
    assert np.linalg.eigvalsh(em.mass[0]).min() > 0


@pytest.mark.parametrize("kappa", [None, KAPPA], ids=["euler", "timoshenko"])
@pytest.mark.parametrize("z1", [0.0, 3.1], ids=["at-origin", "shifted"])
def test_stiffness_null_space_is_the_six_rigid_body_modes(kappa, z1):
    K = _matrices(kappa=kappa).stiffness[0]
    R = rigid_body_modes(z1, z1 + L_E)
    scale = np.abs(K).max() * max(1.0, abs(z1) + L_E)
    # K r = 0 for every rigid motion, to rounding relative to the largest stiffness entry.
    assert_allclose(K @ R.T, 0.0, atol=1e-11 * scale)
    # ... and nothing else: exactly six zero eigenvalues, six clearly positive ones (a
    # missing axial, torsion or bending term would add a zero-energy mode).
    eig = np.sort(np.linalg.eigvalsh(K))
    assert np.all(np.abs(eig[:6]) < 1e-10 * eig[-1])
    assert eig[6] > 1e-8 * eig[-1]


def test_mass_sums_to_rho_a_l_in_each_translation_and_rho_ip_l_in_spin():
    em = _matrices()
    M = em.mass[0]
    R = rigid_body_modes(0.0, L_E)
    # Rigid translations carry the whole mass ρAL, exactly (quadrature is exact).
    for k in range(3):
        assert_allclose(R[k] @ M @ R[k], RHO * AREA * L_E, rtol=1e-12)
    # Rigid spin about the axis carries the polar inertia ρ I_p L with I_p = 2 I.
    assert_allclose(R[5] @ M @ R[5], RHO * 2 * I2 * L_E, rtol=1e-12)
    # Rigid rotation about x: ∫ ρA z² dz + ρ I L (translation of the mass plus rotary inertia).
    expected = RHO * AREA * L_E**3 / 3 + RHO * I2 * L_E
    assert_allclose(R[3] @ M @ R[3], expected, rtol=1e-12)
    assert_allclose(R[4] @ M @ R[4], expected, rtol=1e-12)


def test_assembled_mass_is_the_string_mass():
    model = uniform_model(length=2.0, od=0.005, elements=17)
    system = build_system(model, wall=False)
    n = system.mesh.n_node
    for d in range(3):
        t = np.zeros(system.n_dof)
        t[d::6] = 1.0
        # The sum of all element masses, ρAL, with assembly not double counting anything.
        assert_allclose(t @ (system.M @ t), 1200.0 * math.pi / 4 * 0.005**2 * 2.0, rtol=1e-12)
    assert n == 18


def test_gyroscopic_matrix_is_skew_and_couples_the_two_planes():
    em = _matrices()
    Gm = em.gyroscopic[0]
    assert_allclose(Gm + Gm.T, 0.0, atol=1e-14 * np.abs(Gm).max())
    assert np.abs(Gm).max() > 0
    # Rigid rotation of the spinning section about x couples to rotation about y with the
    # polar inertia ρ I_p L (the gyroscopic moment of a spinning disc): r_yᵀ G r_x = ±ρ I_p L.
    R = rigid_body_modes(0.0, L_E)
    assert_allclose(abs(R[4] @ Gm @ R[3]), RHO * 2 * I2 * L_E, rtol=1e-12)
    # Pure translations carry no gyroscopic coupling at all.
    assert_allclose(R[0] @ Gm @ R[1], 0.0, atol=1e-14 * np.abs(Gm).max())


def test_timoshenko_tends_to_euler_bernoulli_as_shear_stiffness_grows():
    eb = _matrices()
    errors = []
    for factor in (1e2, 1e4, 1e6):
        ti = _matrices(kappa=KAPPA * factor)
        errors.append(np.abs(ti.stiffness[0] - eb.stiffness[0]).max() / np.abs(eb.stiffness).max())
        # The mass also depends on Φ through the shape functions and must converge too.
        assert_allclose(ti.mass[0], eb.mass[0], rtol=0, atol=10 * np.abs(eb.mass).max() / factor)
    # Φ = 12EI/(κGAL²) ∝ 1/factor: the difference falls linearly with the shear stiffness.
    assert errors[-1] < 1e-5
    assert_allclose(errors[0] / errors[1], 100.0, rtol=0.05)  # first order in Φ
    # With the real κ the stubby tube is visibly softer (Φ ≈ 0.2 here): not a no-op.
    ti = _matrices(kappa=KAPPA)
    assert np.abs(ti.stiffness[0] - eb.stiffness[0]).max() > 0.01 * np.abs(eb.stiffness).max()


def _cantilever_tip_deflection(kappa):
    """One element clamped at node 1, unit tip force in x at node 2; returns ux2."""
    K = _matrices(kappa=kappa).stiffness[0]
    free = np.arange(6, 12)
    f = np.zeros(6)
    f[0] = 1.0
    return np.linalg.solve(K[np.ix_(free, free)], f)[0]


def test_cantilever_tip_deflection_euler_and_timoshenko():
    # Euler–Bernoulli: δ = P L³ / (3 E I). Cubic Hermite is exact for this load: 1e-12.
    assert_allclose(_cantilever_tip_deflection(None), L_E**3 / (3 * E * I2), rtol=1e-10)
    # Timoshenko adds the shear deflection P L / (κ G A); the Friedman–Kosmatka element is
    # exact for it too. Without the shear term the error would be Φ/4 ≈ 5 %.
    expected = L_E**3 / (3 * E * I2) + L_E / (KAPPA * G_MOD * AREA)
    assert_allclose(_cantilever_tip_deflection(KAPPA), expected, rtol=1e-10)


def test_axial_and_torsion_stiffness():
    K = _matrices().stiffness[0]
    # Bar: EA/L between uz1 and uz2; shaft: G I_p/L between θz1 and θz2.
    assert_allclose(K[2, 2], E * AREA / L_E, rtol=1e-12)
    assert_allclose(K[2, 8], -E * AREA / L_E, rtol=1e-12)
    assert_allclose(K[5, 5], G_MOD * 2 * I2 / L_E, rtol=1e-12)
    assert_allclose(K[5, 11], -G_MOD * 2 * I2 / L_E, rtol=1e-12)


def test_geometric_stiffness_of_a_rigid_rotation():
    """Per newton of tension, a rigid tilt by θ stores the energy ½ θ² L (∫ N v'² dz / 2)."""
    Kg = _matrices().geometric[0]
    R = rigid_body_modes(0.0, L_E)
    assert_allclose(R[3] @ Kg @ R[3], L_E, rtol=1e-12)
    assert_allclose(R[4] @ Kg @ R[4], L_E, rtol=1e-12)
    for k in (0, 1, 2, 5):  # translations and spin stretch nothing
        assert_allclose(Kg @ R[k], 0.0, atol=1e-12 * np.abs(Kg).max())


def test_consistent_load_vector_sums_to_the_line_load():
    L = np.array([0.3, 1.1])
    q = np.array([2.0, -3.0])
    f = distributed_load_vectors(L, q, 2 * q, -q)
    # Forces sum to q L per direction; the end moments form the fixed-end pair ±q L²/12.
    assert_allclose(f[:, 0] + f[:, 6], q * L, rtol=1e-14)
    assert_allclose(f[:, 1] + f[:, 7], 2 * q * L, rtol=1e-14)
    assert_allclose(f[:, 2] + f[:, 8], -q * L, rtol=1e-14)
    assert_allclose(f[:, 4], q * L**2 / 12, rtol=1e-14)
    assert_allclose(f[:, 10], -q * L**2 / 12, rtol=1e-14)
    # y–z plane: θx = −∂uy/∂z flips the moment sign.
    assert_allclose(f[:, 3], -2 * q * L**2 / 12, rtol=1e-14)


def test_clamped_clamped_frequencies_by_direct_assembly():
    """Clamped–clamped from the elements alone: assemble and constrain both ends here (the
    model's boundary.top = boundary.bit = "clamped" is checked in test_boundaries.py).

    cos βL cosh βL = 1 gives βL = 4.73004, 7.85320; f = (βL)² √(EI/ρA) / (2π L²).
    """
    import scipy.linalg as sla
    from scipy.optimize import brentq

    model = uniform_model(length=2.0, od=0.005, elements=60)
    mesh = build_mesh(model)
    em = element_matrices(
        mesh.length,
        mesh.area,
        mesh.second_moment,
        mesh.density,
        mesh.youngs_modulus,
        mesh.shear_modulus,
    )
    M = scatter(em.mass, mesh.n_dof).toarray()
    K = scatter(em.stiffness, mesh.n_dof).toarray()
    ends = np.r_[np.arange(6), mesh.n_dof - 6 + np.arange(6)]
    free = np.setdiff1d(np.arange(mesh.n_dof), ends)
    w2 = sla.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    f = np.sqrt(w2[:4]) / (2 * math.pi)
    EI = 3e9 * math.pi / 64 * 0.005**4
    m = 1200 * math.pi / 4 * 0.005**2
    roots = [brentq(lambda b: math.cos(b) * math.cosh(b) - 1, a, b) for a, b in ((4, 5), (7, 8.5))]
    expected = [r**2 / (2 * math.pi * 2.0**2) * math.sqrt(EI / m) for r in roots]
    # Both planes give the same pair. 60 elements: discretisation error ~1e-7 and rotary
    # inertia ~1e-5 (d/L = 1/400); 1e-4 still catches a wrong root or boundary condition.
    assert_allclose(f, np.repeat(expected, 2), rtol=1e-4)


def test_axial_force_from_wob_and_weight():
    """N(s) = −WOB + w_b cos(i) s (tension positive, s from the bit), at element midpoints."""
    wob = 3.0
    model = uniform_model(
        length=2.0,
        od=0.005,
        elements=10,
        inclination=math.radians(30),
        overrides={"operation.wob": wob, "fluid.density": 1000.0},
    )
    mesh = build_mesh(model)
    w_b = GRAVITY * (1200.0 - 1000.0) * math.pi / 4 * 0.005**2  # buoyed: ρ − ρ_f
    mid = 0.5 * (mesh.s[:-1] + mesh.s[1:])
    assert_allclose(
        axial_force(model, mesh), -wob + w_b * math.cos(math.radians(30)) * mid, rtol=1e-12
    )


def test_static_load_vector_is_the_buoyed_weight_and_wob():
    inc = math.radians(60)
    model = uniform_model(
        length=2.0, od=0.005, elements=8, inclination=inc, overrides={"operation.wob": 0.7}
    )
    f = build_system(model, wall=False).f_static
    W = GRAVITY * 1200.0 * math.pi / 4 * 0.005**2 * 2.0
    assert_allclose(f[0::6].sum(), 0.0, atol=1e-15)
    # Lateral part of gravity is −y (the low side); along the hole it pulls toward the bit (−z),
    # while the WOB pushes the bit up the hole (+z).
    assert_allclose(f[1::6].sum(), -W * math.sin(inc), rtol=1e-12)
    assert_allclose(f[2::6].sum(), -W * math.cos(inc) + 0.7, rtol=1e-12)
    # The WOB sits on the bit node, with half of the first element's axial weight.
    assert_allclose(f[2], 0.7 - W / 8 / 2 * math.cos(inc), rtol=1e-12)


# ----- the geometric stiffness, directly: a 3 % change of it must fail each of these --------


def test_geometric_stiffness_is_the_closed_form_per_newton():
    """Per newton of tension, the Hermite element's geometric stiffness in each bending plane is
    (1/30 L) [[36, 3L, −36, 3L], [3L, 4L², −3L, −L²], [−36, −3L, 36, −3L], [3L, −L², −3L, 4L²]]
    on (u1, θ1, u2, θ2) (Przemieniecki); the y–z plane carries θx = −∂uy/∂z, hence the signs.
    Exact entries: rtol 1e-12, where a 3 % scale of the matrix misses by 3e-2."""
    Kg = _matrices().geometric[0]
    Le = L_E
    plane = np.array(
        [
            [36, 3 * Le, -36, 3 * Le],
            [3 * Le, 4 * Le**2, -3 * Le, -(Le**2)],
            [-36, -3 * Le, 36, -3 * Le],
            [3 * Le, -(Le**2), -3 * Le, 4 * Le**2],
        ]
    ) / (30 * Le)
    xz, yz, sign = [0, 4, 6, 10], [1, 3, 7, 9], np.array([1.0, -1.0, 1.0, -1.0])
    assert_allclose(Kg[np.ix_(xz, xz)], plane, rtol=1e-12, atol=1e-14)
    assert_allclose(Kg[np.ix_(yz, yz)], plane * np.outer(sign, sign), rtol=1e-12, atol=1e-14)
    rest = np.ones((12, 12), dtype=bool)
    rest[np.ix_(xz, xz)] = rest[np.ix_(yz, yz)] = False
    assert np.all(Kg[rest] == 0.0)  # no axial or torsional part, no coupling of the planes


def test_system_geometric_stiffness_is_each_elements_axial_force_times_the_unit_one():
    from bhadyn.fe import unit_geometric_stiffness

    model = uniform_model(
        elements=12, inclination=math.radians(40), overrides={"operation.wob": 0.3}
    )
    system = build_system(model, wall=False)
    mesh = build_mesh(model)
    N = axial_force(model, mesh)
    assert np.ptp(N) > 0.1 * np.max(np.abs(N))  # weight and WOB: a force that varies
    unit = _matrices(length=float(mesh.length[0])).geometric[0]
    expected = scatter(N[:, None, None] * unit[None], mesh.n_dof).toarray()
    assert_allclose(system.K_geometric.toarray(), expected, rtol=1e-12, atol=1e-15)
    assert_allclose(unit_geometric_stiffness(model, mesh).toarray(),
                    scatter(np.broadcast_to(unit, (12, 12, 12)), mesh.n_dof).toarray(),
                    rtol=1e-12, atol=1e-15)
    # and K is elastic plus geometric
    assert_allclose((system.K - system.K_elastic - system.K_geometric).toarray(), 0.0, atol=1e-9)


@pytest.mark.parametrize("ratio", [0.3, 0.6])
def test_beam_column_sag_under_compression(ratio):
    """A pinned–pinned rod in a horizontal hole under its weight q and an axial compression P
    (the WOB; no axial weight component at 90°): the mid-span sag of the beam-column is
    δ = (5 q L⁴ / 384 EI) · 12 (2 sec u − 2 − u²) / (5 u⁴), u = (L/2) √(P/EI) (Timoshenko &
    Gere, Theory of Elastic Stability, §1.11). At P = 0.6 P_E a geometric stiffness 3 % off
    moves the sag by 4.5 %: rtol 2e-3 (40 Hermite elements: ~1e-5)."""
    from bhadyn.solve import solve_static
    from conftest import LAB_EI, LAB_WEIGHT_PER_LENGTH

    L = 2.0
    p_euler = math.pi**2 * LAB_EI / L**2
    P = ratio * p_euler
    model = uniform_model(elements=40, overrides={"operation.wob": P})
    res = solve_static(model, wall=False)
    mid = int(np.argmin(np.abs(res.s - L / 2)))
    u = 0.5 * L * math.sqrt(P / LAB_EI)
    q = LAB_WEIGHT_PER_LENGTH
    sag = 5 * q * L**4 / (384 * LAB_EI) * 12 * (2 / math.cos(u) - 2 - u**2) / (5 * u**4)
    assert_allclose(-res.y[mid], sag, rtol=2e-3)
    # without the geometric stiffness it would be the plain beam's, 1/(1 − ratio) smaller
    assert sag > 1.4 * 5 * q * L**4 / (384 * LAB_EI)
