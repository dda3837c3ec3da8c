"""Wall contact and friction kernel (:func:`bhadyn.physics.contact.wall_contact`), docs/model.md,
conventions–4.

Kernel invariants: consistent tangents against central finite differences, the Coulomb limit
of the regularised friction, the sign conventions of docs/model.md, conventions (clockwise spin at
the bottom of
the hole climbs the right-hand wall; the friction moment brakes the spin), no force out of
contact, and a normal force that never pulls.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bhadyn.physics import wall_contact

CLEARANCE = 1.5e-3  # m, the lab rig's radial clearance (docs/model.md, the rig)
RADIUS = 2.5e-3  # m, the rod's contact radius
K = 5e4 * 0.02  # N/m: 5e4 N/m² over a 20 mm tributary length
CD = 5.0 * 0.02  # N·s/m
MU = 0.3
V_REG = 1e-3  # m/s


def _call(q: np.ndarray, v: np.ndarray, *, mu: float = MU, v_reg: float = V_REG, cd=CD):
    """wall_contact on local states q = (n, 4) [ux, uy, uz, θz], v = (n, 4) velocities."""
    n = q.shape[0]
    return wall_contact(
        q[:, 0],
        q[:, 1],
        v[:, 0],
        v[:, 1],
        v[:, 2],
        v[:, 3],
        clearance=np.full(n, CLEARANCE),
        radius=np.full(n, RADIUS),
        stiffness=np.full(n, K),
        damping=np.full(n, cd),
        friction=mu,
        v_reg=v_reg,
        tangent=True,
    )


def _random_contact_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """States pressed into the wall (gap 1–50 µm), with slip speeds of order v_reg so that the
    regularisation's curvature is exercised, and an outward radial velocity small enough that
    the contact damping never makes F_n change sign (F_n is only C⁰ there)."""
    rng = np.random.default_rng(seed)
    ang = rng.uniform(-np.pi, np.pi, n)
    r = CLEARANCE + rng.uniform(1e-6, 5e-5, n)
    q = np.zeros((n, 4))
    q[:, 0] = r * np.cos(ang)
    q[:, 1] = r * np.sin(ang)
    q[:, 2] = rng.normal(0, 1e-3, n)
    q[:, 3] = rng.normal(0, 1.0, n)
    v = np.zeros((n, 4))
    v[:, 0:2] = rng.normal(0, 2e-3, (n, 2))
    v[:, 2] = rng.normal(0, 2e-3, n)
    v[:, 3] = rng.normal(0, 1.0, n)
    # keep k δ + c_d ṙ > 0 comfortably: cap the radial velocity at -½ k δ / c_d
    nrm = q[:, 0:2] / r[:, None]
    rdot = np.sum(nrm * v[:, 0:2], axis=1)
    floor = -0.5 * K * (r - CLEARANCE) / CD
    v[:, 0:2] += np.maximum(floor - rdot, 0.0)[:, None] * nrm
    return q, v


def _central_difference(q, v, which: str, h: np.ndarray) -> np.ndarray:
    """∂force/∂(q or v) by central differences, shape (n, 4, 4)."""
    n = q.shape[0]
    out = np.zeros((n, 4, 4))
    for j in range(4):
        dq = np.zeros_like(q)
        dq[:, j] = h[j]
        if which == "q":
            fp, fm = _call(q + dq, v).force, _call(q - dq, v).force
        else:
            fp, fm = _call(q, v + dq).force, _call(q, v - dq).force
        out[:, :, j] = (fp - fm) / (2 * h[j])
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tangents_match_central_differences(seed: int) -> None:
    q, v = _random_contact_states(40, seed)
    res = _call(q, v)
    assert np.all(res.in_contact)
    # Steps: 1e-9 m against gaps ≥ 1 µm and a radius of 1.5 mm; 1e-8 m/s against slip speeds
    # ~1e-3 m/s; 1e-6 rad/s against spins ~1 rad/s (R ω ~ 2.5e-3 m/s). Central differences
    # then carry a truncation error ~ (h/scale)² ≈ 1e-6 relative and a round-off error
    # ~ 1e-16 |F| / h, both far below the 1e-5 tolerance.
    fd_q = _central_difference(q, v, "q", np.array([1e-9, 1e-9, 1e-9, 1e-6]))
    fd_v = _central_difference(q, v, "v", np.array([1e-8, 1e-8, 1e-8, 1e-6]))
    scale_q = np.max(np.abs(fd_q))
    scale_v = np.max(np.abs(fd_v))
    # rtol 1e-5 elementwise, atol 1e-6 of the largest entry for entries that vanish
    assert_allclose(res.d_dq, fd_q, rtol=1e-5, atol=1e-6 * scale_q)
    assert_allclose(res.d_dv, fd_v, rtol=1e-5, atol=1e-6 * scale_v)


def test_tangent_columns_of_position_are_zero_for_uz_and_theta() -> None:
    # The wall force depends on the lateral position only (no axial or angular position).
    q, v = _random_contact_states(10, 3)
    res = _call(q, v)
    assert_allclose(res.d_dq[:, :, 2:], 0.0, atol=0.0)


def test_friction_opposes_slip_with_coulomb_magnitude() -> None:
    q, v = _random_contact_states(200, 4)
    # slip speeds of 1 m/s against v_reg = 1e-7 m/s: |F_friction| = μ F_n (1 − O(1e-14))
    v[:, 0:2] *= 500.0
    v[:, 2] *= 500.0
    v[:, 3] *= 500.0
    # re-impose the no-pulling radial velocity bound of _random_contact_states
    r = np.hypot(q[:, 0], q[:, 1])
    nrm = q[:, 0:2] / r[:, None]
    rdot = np.sum(nrm * v[:, 0:2], axis=1)
    v[:, 0:2] -= rdot[:, None] * nrm  # purely tangential centre velocity
    res = _call(q, v, v_reg=1e-7)
    fn = res.normal
    assert np.all(fn > 0)
    t = np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
    vt = np.sum(v[:, 0:2] * t, axis=1) + RADIUS * v[:, 3]
    va = v[:, 2]
    ft = np.sum(res.force[:, 0:2] * t, axis=1)
    fa = res.force[:, 2]
    f_normal = np.sum(res.force[:, 0:2] * nrm, axis=1)
    # the wall pushes inward with F_n exactly (no damping work on a tangential velocity)
    assert_allclose(f_normal, -fn, rtol=1e-12)
    # magnitude μ F_n: regularisation error (v_reg/|v|)² ~ 1e-12
    assert_allclose(np.hypot(ft, fa), MU * fn, rtol=1e-9)
    # direction: against the slip of the contact point (tangential and axial)
    slip = np.stack([vt, va], axis=1)
    fric = np.stack([ft, fa], axis=1)
    cosang = np.sum(slip * fric, axis=1) / (np.linalg.norm(slip, axis=1) * np.hypot(ft, fa))
    assert_allclose(cosang, -1.0, atol=1e-12)
    # the friction moment is the tangential force times the contact radius
    assert_allclose(res.force[:, 3], RADIUS * ft, rtol=1e-12)


def test_regularised_friction_is_linear_through_zero_slip() -> None:
    # |v| ≪ v_reg: the friction force is a viscous μ F_n v / v_reg (no jump at zero slip)
    q = np.array([[0.0, -(CLEARANCE + 1e-5), 0.0, 0.0]])
    v = np.array([[1e-9, 0.0, 0.0, 0.0]])
    res = _call(q, v, cd=0.0)
    fn = K * 1e-5
    assert_allclose(res.normal, fn, rtol=1e-12)
    # tangent at the bottom is +x; F_t = −μ F_n v_t / √(v_t² + v_reg²) ≈ −μ F_n v_t / v_reg
    assert_allclose(res.force[0, 0], -MU * fn * 1e-9 / V_REG, rtol=1e-9)


def test_clockwise_spin_at_bottom_climbs_the_right_wall() -> None:
    # docs/model.md, conventions: seen from the surface, x right, y up; clockwise spin is ω_z < 0.
    # Resting at
    # the bottom of the hole, the rolling contact point is dragged to the left by the wall, so
    # the wall's friction on the string points +x: the string climbs the right-hand wall.
    q = np.array([[0.0, -(CLEARANCE + 2e-5), 0.0, 0.0]])
    v = np.array([[0.0, 0.0, 0.0, -10.0]])  # −10 rad/s: ~95 r/min clockwise
    res = _call(q, v)
    fn = K * 2e-5
    assert_allclose(res.normal, fn, rtol=1e-12)
    assert res.force[0, 0] > 0.0
    # |R ω| = 25 mm/s ≫ v_reg = 1 mm/s: the Coulomb limit within (v_reg/v)²/2 = 8e-4
    assert_allclose(res.force[0, 0], MU * fn, rtol=1e-3)
    # the wall pushes the string up (+y), back toward the centre
    assert_allclose(res.force[0, 1], fn, rtol=1e-12)
    # the friction moment about +z is positive: it brakes the clockwise (negative) spin
    assert res.force[0, 3] > 0.0
    assert_allclose(res.force[0, 3], RADIUS * res.force[0, 0], rtol=1e-12)


@pytest.mark.parametrize("wz", [-7.0, 3.0])
def test_friction_moment_opposes_the_spin_anywhere_on_the_wall(wz: float) -> None:
    ang = np.linspace(-np.pi, np.pi, 13)
    r = CLEARANCE + 1e-5
    q = np.zeros((ang.size, 4))
    q[:, 0], q[:, 1] = r * np.cos(ang), r * np.sin(ang)
    v = np.zeros((ang.size, 4))
    v[:, 3] = wz
    res = _call(q, v)
    assert np.all(res.force[:, 3] * wz < 0.0)


def test_no_force_out_of_contact() -> None:
    rng = np.random.default_rng(5)
    n = 50
    ang = rng.uniform(-np.pi, np.pi, n)
    r = CLEARANCE * rng.uniform(0.0, 0.999, n)
    q = np.zeros((n, 4))
    q[:, 0], q[:, 1] = r * np.cos(ang), r * np.sin(ang)
    v = rng.normal(0, 1.0, (n, 4))
    res = _call(q, v)
    assert not np.any(res.in_contact)
    assert np.all(res.gap < 0)
    assert_allclose(res.force, 0.0, atol=0.0)
    assert_allclose(res.normal, 0.0, atol=0.0)
    assert_allclose(res.d_dq, 0.0, atol=0.0)
    assert_allclose(res.d_dv, 0.0, atol=0.0)


def test_contact_damping_never_pulls() -> None:
    # Leaving the wall fast: k δ + c_d ṙ < 0, and the wall must let go (F_n = 0), not pull.
    n = 20
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = CLEARANCE + 1e-6
    q = np.zeros((n, 4))
    q[:, 0], q[:, 1] = r * np.cos(ang), r * np.sin(ang)
    v = np.zeros((n, 4))
    rdot = np.linspace(-1.0, 1.0, n)  # m/s, inward to outward
    v[:, 0], v[:, 1] = rdot * np.cos(ang), rdot * np.sin(ang)
    v[:, 3] = -5.0
    res = _call(q, v)
    assert np.all(res.normal >= 0.0)
    expected = np.maximum(K * 1e-6 + CD * rdot, 0.0)
    assert_allclose(res.normal, expected, rtol=1e-12, atol=0.0)
    released = expected == 0.0
    assert np.any(released)
    assert_allclose(res.force[released], 0.0, atol=0.0)
    assert not np.any(res.in_contact[released])
    # and the force on the string never points outward
    nrm = q[:, 0:2] / r
    assert np.all(np.sum(res.force[:, 0:2] * nrm, axis=1) <= 0.0)
