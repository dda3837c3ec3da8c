r"""Verification of the imperfections (bhadyn.model.imperfections) and of internal damping.

What is checked, and against what (STYLE §7). All models are the uniform 5 mm PMMA rod of
``conftest.uniform_model`` (2 m, pinned–pinned unless stated, 8 mm hole, no WOB), built by
hand-written overrides; reference numbers are computed here from the section data.

- **Bow, statics.** A free-standing bowed rod (no wall; linear, so the straight rod's gravity
  sag is subtracted) takes the shape the bow gives it: exactly the bow a·sin(πs/L) for a
  pinned–pinned rod, in the bow's phase direction (x and y, so that a sign error in the
  y–z plane shows); the bow bent by a clamped top, a(sin(πs/L) + (π/2)(s³/L³ − s/L)); a
  partial half-sine with kinks inside elements; a bend θ at s_b, the triangle
  θ s(L − s_b)/L, θ s_b (L − s)/L. Hermite elements loaded work-equivalently are exact at
  the nodes, so these hold to round-off (to the Gauss rule's 2e-5 where a kink of the
  half-sine falls inside an element). In the tube, the bowed rod's static contact
  solution equals that of the straight rod under the equivalent line load
  EI a (π/L)⁴ sin(πs/L), integrated here with our own Hermite shape functions.
- **Bow, dynamics.** The synchronous whirl of a bowed pinned–pinned rotor with external
  damping C = αM has the closed form A/a = 1/(1 − r² + 2iζ r_z) (derived in the docstring of
  :func:`test_bowed_rotor_synchronous_response` and in docs/theory.md, "Bow"); it does not
  depend on internal damping, while βK acting in fixed axes (``damping.internal = false``)
  damps it as external damping α + βω². The whirl's drag on the bow twists the string.
- **Internal damping.** :func:`bhadyn.solve.modal.whirl_stability` puts the onset of the whirl
  instability of a pinned–pinned rotor at Jeffcott's Ω = ω₁ (1 + α/(βω₁²)); without
  ``damping.internal`` there is none; a transient run above the onset grows at the
  eigenvalue's rate, forward (clockwise, with the string), and decays below it. The gravity
  sag of a spinning rotor with rotating damping is turned by atan(βΩ) against the rotation.
- **Mass eccentricity.** e ≥ the outer radius is rejected; the added polar inertia m e²
  lowers the fixed–free torsion frequency to (π/2L) √(G I_p / (ρ I_p + ρ A e²)); the
  unbalance loads at a given state equal the hand-computed m e (ψ̇² cos ψ + ψ̈ sin ψ, …),
  with ψ̇ the section's actual spin, and the gravity torque −m g e cos ψ; the Newton tangents
  of the bow and eccentricity loads equal finite differences.
- **Fit.** A bow that does not fit in the clearance is rejected, naming ``bows``.

Tolerances are set from the error budget of each check (stated at each assertion) and far
below a factor of two, a sign or a missing term.


"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from bhadyn.fe import build_system
from bhadyn.model import DOF_PER_NODE, TX, TY, TZ, UX, UY, ModelError
from bhadyn.physics import bow_force
from bhadyn.solve import Drive, simulate, solve_modes, solve_static, whirl_stability
from bhadyn.solve.transient.dynamics import Dynamics
from conftest import (
    GRAVITY,
    LAB_AREA,
    LAB_E,
    LAB_EI,
    LAB_I,
    LAB_MASS_PER_LENGTH,
    LAB_NU,
    LAB_OD,
    LAB_RHO,
    uniform_model,
)

L = 2.0
#: First bending frequency of the pinned–pinned rod (Euler–Bernoulli), rad/s (4.877).
OMEGA_1 = (math.pi / L) ** 2 * math.sqrt(LAB_EI / LAB_MASS_PER_LENGTH)
G_MOD = LAB_E / (2 * (1 + LAB_NU))
I_POLAR = 2 * LAB_I
#: A nearly weightless rod: a fluid 1e-4 lighter than PMMA (no added mass: the solid rod has
#: no bore and C_a = 0) leaves a sag of 52 µm. Not exactly weightless: the time loop's
#: residual test scales with the largest static load, and with none (floor 1e-12 N) Newton
#: fails at t = 0 (seen with β = 0.05).
WEIGHTLESS = {"fluid.density": LAB_RHO * (1 - 1e-4)}


def _bow(shape: str = "half_sine", **fields) -> dict:
    return {"bows.0.shape": shape, **{f"bows.0.{k}": v for k, v in fields.items()}}


def _lateral(q: np.ndarray) -> np.ndarray:
    """Complex lateral displacement x + i y per node of a global DOF vector."""
    u = q.reshape(-1, DOF_PER_NODE)
    return u[:, UX] + 1j * u[:, UY]


def _bow_response(model_bowed, model_straight) -> np.ndarray:
    """Static x + i y of a free-standing bowed rod minus that of the straight rod, per node."""
    q1 = solve_static(build_system(model_bowed, wall=False)).q
    q0 = solve_static(build_system(model_straight, wall=False)).q
    return _lateral(q1 - q0)


# ----- bow: statics ----------------------------------------------------------------------


@pytest.mark.parametrize("phase", [0.0, math.pi / 2, 2.5])
def test_free_pinned_rod_takes_the_half_sine_bow(phase: float) -> None:
    """Pinned–pinned, the bowed shape fits the supports: the rod relaxes to it exactly."""
    a = 1e-3
    bowed = uniform_model(elements=40, overrides=_bow(amplitude=a, phase=phase))
    z = _bow_response(bowed, uniform_model(elements=40))
    s = build_system(bowed, wall=False).mesh.s
    expected = a * np.sin(np.pi * s / L) * np.exp(1j * phase)
    # Nodally exact (work-equivalent load on Hermite elements); what is left is the static
    # solver's tolerance on the 0.52 m gravity sag that is subtracted (observed 4e-9 of a).
    assert_allclose(z, expected, rtol=0, atol=1e-7 * a)


def test_bow_bent_by_a_clamped_top() -> None:
    """Top clamped, bit pinned: the clamp holds the bowed end's slope −aπ/L at zero.

    The correction w to the bow solves EI w'''' = 0, w(0) = w''(0) = 0 (the pinned bit, where
    the bow's curvature is zero), w(L) = 0 and w'(L) = aπ/L: w = (aπ/2)(s³/L³ − s/L).
    """
    a = 1e-3
    bowed = uniform_model(elements=40, top="clamped", overrides=_bow(amplitude=a))
    z = _bow_response(bowed, uniform_model(elements=40, top="clamped"))
    s = build_system(bowed, wall=False).mesh.s
    x = s / L
    expected = a * (np.sin(np.pi * x) + 0.5 * np.pi * (x**3 - x))
    assert np.abs(0.5 * np.pi * (x**3 - x)).max() > 0.5  # the clamp's part is not small
    assert_allclose(z.real, expected, rtol=0, atol=1e-7 * a)
    assert_allclose(z.imag, 0.0, rtol=0, atol=1e-7 * a)


@pytest.mark.parametrize(("elements", "tol"), [(40, 1e-7), (41, 1e-4)])
def test_partial_half_sine_with_kinks(elements: int, tol: float) -> None:
    """A half-sine on [0.5, 1.5] m only, straight and on the axis outside: it fits the
    pinned ends, so the rod takes it (at the nodes), kinks included. With 40 elements the
    kinks are on nodes: exact. With 41 they fall inside elements, where the 12-point Gauss
    rule integrates a curvature whose slope jumps: observed 1.7e-5 of a, hence 1e-4 (a
    missing kink load would be off by ~1e-1)."""
    a, start, end, phase = 8e-4, 0.5, 1.5, -1.0
    bowed = uniform_model(
        elements=elements, overrides=_bow(amplitude=a, start=start, end=end, phase=phase)
    )
    z = _bow_response(bowed, uniform_model(elements=elements))
    s = build_system(bowed, wall=False).mesh.s
    inside = (s >= start) & (s <= end)
    expected = np.where(inside, a * np.sin(np.pi * (s - start) / (end - start)), 0.0)
    on_node = np.any(np.isclose(s, start)) and np.any(np.isclose(s, end))
    assert on_node == (elements == 40)
    assert_allclose(z, expected * np.exp(1j * phase), rtol=0, atol=tol * a)


def _bend_shape(theta: float, s_b: float, elements: int, phase: float):
    bowed = uniform_model(
        elements=elements, overrides=_bow("bend", angle=theta, position=s_b, phase=phase)
    )
    z = _bow_response(bowed, uniform_model(elements=elements))
    s = build_system(bowed, wall=False).mesh.s
    triangle = np.where(s < s_b, theta * s * (L - s_b) / L, theta * s_b * (L - s) / L)
    return z * np.exp(-1j * phase), triangle


@pytest.mark.parametrize("phase", [0.0, math.pi / 2])
@pytest.mark.parametrize("elements", [40, 41])
def test_bend_gives_the_triangle_shape(phase: float, elements: int) -> None:
    """A bend θ at s_b, straight on both sides, between two pins: a triangle of height
    θ s_b (L − s_b)/L at the bend, exact at the nodes (the bend is on a node with 40 elements,
    inside one with 41). Its direction is checked in the next test."""
    theta, s_b = 2e-3, 0.7
    w, triangle = _bend_shape(theta, s_b, elements, phase)
    # no component across the bend's plane, and the triangle's size and shape
    assert_allclose(w.imag, 0.0, rtol=0, atol=1e-7 * triangle.max())
    assert_allclose(np.abs(w.real), triangle, rtol=0, atol=1e-7 * triangle.max())


@pytest.mark.parametrize("phase", [0.0, math.pi / 2])
def test_bend_points_in_its_phase_direction(phase: float) -> None:
    """The bend's offset from the line through the ends is in the direction ``phase``, as
    the half-sine's is (Bow: "offsets are in the direction phase")."""
    theta, s_b = 2e-3, 0.7
    w, triangle = _bend_shape(theta, s_b, 40, phase)
    assert_allclose(w.real, triangle, rtol=0, atol=1e-7 * triangle.max())


def _hermite(xi: np.ndarray, h: float) -> np.ndarray:
    """Cubic Hermite shape functions [w1, w1', w2, w2'] (slopes dw/ds), shape (n, 4)."""
    return np.stack(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            h * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            h * (xi**3 - xi**2),
        ],
        axis=-1,
    )


def _line_load(s_nodes: np.ndarray, p) -> np.ndarray:
    """Consistent global load vector of the complex line load p(s) = px + i py (N/m).

    Written from the mesh conventions, not from bhadyn.fe.elements: θy = +dux/dz carries the
    moment of px, θx = −duy/dz the negative moment of py.
    """
    f = np.zeros(DOF_PER_NODE * s_nodes.size)
    g, wg = np.polynomial.legendre.leggauss(8)
    xi, wg = 0.5 * (g + 1), 0.5 * wg
    for e in range(s_nodes.size - 1):
        h = s_nodes[e + 1] - s_nodes[e]
        N = _hermite(xi, h)
        pq = p(s_nodes[e] + h * xi)
        fx, fy = (wg * pq.real) @ N * h, (wg * pq.imag) @ N * h
        for k, node in ((0, e), (1, e + 1)):
            b = DOF_PER_NODE * node
            f[b + UX] += fx[2 * k]
            f[b + TY] += fx[2 * k + 1]
            f[b + UY] += fy[2 * k]
            f[b + TX] -= fy[2 * k + 1]
    return f


@pytest.mark.parametrize("phase", [-0.5, 2.5])
def test_bow_in_the_tube_equals_its_equivalent_line_load(phase: float) -> None:
    """In the tube (wall contact, gravity), the bowed rod's static solution equals the
    straight rod's under EI z0'''' = EI a (π/L)⁴ sin(πs/L) e^{i phase}, applied separately.

    A 0.5 m rod, so that the bow's load (0.14 N/m) is comparable with the weight (0.23 N/m):
    the rod (free sag 2 mm) lies on the wall over a stretch that the bow lengthens
    (phase −0.5: down and to the right) or shortens (phase 2.5: up and to the left).
    """
    length, a = 0.5, 1e-3
    bowed = uniform_model(length=length, elements=40, overrides=_bow(amplitude=a, phase=phase))
    system = build_system(bowed)
    k = math.pi / length
    f_eq = _line_load(
        system.mesh.s, lambda s: LAB_EI * a * k**4 * np.sin(k * s) * np.exp(1j * phase)
    )
    loaded = dataclasses.replace(
        system, f_static=system.f_static + f_eq, bow_load=np.zeros_like(system.bow_load)
    )
    with_bow, with_load = solve_static(system), solve_static(loaded)
    straight = solve_static(build_system(uniform_model(length=length, elements=40)))
    assert np.any(with_bow.in_contact)
    # the bow matters: it moves the rod by a good part of the 1.5 mm clearance
    assert np.abs(_lateral(with_bow.q - straight.q)).max() > 0.3e-3
    np.testing.assert_array_equal(with_bow.in_contact, with_load.in_contact)
    # The two loads differ only on the pinned ends' fixed translations (the reactions of
    # the end terms of the integration by parts), so the solutions agree to the solver's
    # tolerance.
    assert_allclose(with_bow.q, with_load.q, rtol=0, atol=1e-9 * a)
    assert_allclose(
        with_bow.side_force, with_load.side_force, rtol=0, atol=1e-6 * straight.side_force.max()
    )


def test_bow_that_does_not_fit_is_rejected() -> None:
    """A 2 mm half-sine in the rod's 1.5 mm clearance cannot be in the hole."""
    with pytest.raises(ModelError, match="bows") as err:
        uniform_model(overrides=_bow(amplitude=2e-3))
    assert "clearance" in str(err.value)
    uniform_model(overrides=_bow(amplitude=1.4e-3))  # fits


# ----- bow: synchronous whirl -----------------------------------------------------------


def _whirl_run(
    r: float,
    alpha: float,
    beta: float,
    internal: bool = True,
    *,
    a: float = 1e-3,
    phase: float = 0.4,
    weightless: bool = False,
):
    """Free-standing bowed pinned–pinned rotor at r = Ω/ω₁; returns (c0, c1, residual, sol)
    of the least-squares fit z(t) = c0 + c1 a e^{i(φ(t) + phase)} at mid-span over the last
    two revolutions, with φ the drive angle: c0 is the fixed-frame static position, c1 the
    synchronous response relative to the bow. The run lasts until the slowest free mode
    (the rate from :func:`whirl_stability`) has decayed to 1e-4 of the start-up."""
    omega = r * OMEGA_1
    overrides = {
        **_bow(amplitude=a, phase=phase),
        "operation.rpm": omega * 60 / (2 * math.pi),
        "operation.ramp_time": 0.5,
        "damping.alpha": alpha,
        "damping.beta": beta,
        "damping.internal": internal,
        "solver.integrator": "newmark",
        # 100 steps per revolution, and at least 50 per period of the first mode
        "solver.dt": min(2 * math.pi / omega / 100, 2 * math.pi / OMEGA_1 / 50),
        "solver.output_interval": 0.01,
        **(WEIGHTLESS if weightless else {}),
    }
    model = uniform_model(elements=20, overrides=overrides)
    system = build_system(model, wall=False)
    decay = -whirl_stability(system, [model.operation.rpm]).growth_rate[0]
    assert decay > 0.5
    revolution = 2 * math.pi / omega
    duration = 0.5 + math.log(1e4) / decay + 2 * revolution
    sol = simulate(system, duration=duration)
    assert sol.success
    t, x, y = sol.trajectory(L / 2)
    drive = Drive(model.operation.rotary_speed, model.operation.ramp_time)
    sel = t > duration - 2 * revolution - 1e-9
    phi = np.array([drive.angle(tt) for tt in t[sel]])
    basis = np.stack([np.ones(phi.size), a * np.exp(1j * (phi + phase))], axis=1)
    z = (x + 1j * y)[sel]
    c, *_ = np.linalg.lstsq(basis, z, rcond=None)
    residual = float(np.abs(basis @ c - z).max())
    return complex(c[0]), complex(c[1]), residual, sol


def _synchronous(r: float, two_zeta_omega: float) -> complex:
    """A/a of the bowed rotor turning clockwise (Ω_z = −r ω₁) with modal damping 2ζω₁."""
    r_z = -r
    zeta = two_zeta_omega / (2 * OMEGA_1)
    return 1.0 / (1.0 - r_z**2 + 2j * zeta * r_z)


def _sag_mid() -> complex:
    """Static x + i y at mid-span of the straight free-standing rod (the 0.52 m sag)."""
    static = solve_static(build_system(uniform_model(elements=20), wall=False))
    mid = int(np.argmin(np.abs(static.s - L / 2)))
    return complex(static.x[mid] + 1j * static.y[mid])


#: Mass-proportional damping of the whirl runs: ζ = α/(2ω₁) = 0.31, so that the start-up
#: transient dies out within a few seconds.
ALPHA_SYNC = 3.0


@pytest.fixture(scope="module")
def sag_mid() -> complex:
    return _sag_mid()


@pytest.mark.parametrize("r", [0.5, 2.0, 3.0])
def test_bowed_rotor_synchronous_response(r: float, sag_mid: complex) -> None:
    r"""Bowed pinned–pinned rotor, external damping only (β = 0), closed form.

    With z = x + i y, the bow z0 = a sin(ks) e^{iφ(t)} (k = π/L, φ = Ω_z t, Ω_z = −Ω for the
    clockwise drive) loads the rod with EI z0'''' = EI k⁴ z0 (the elastic force acts on
    z − z0):  m z̈ + α m ż + EI z'''' = EI k⁴ a sin(ks) e^{iΩ_z t}. The steady response is
    z = A sin(ks) e^{iΩ_z t} with (EI k⁴ − m Ω_z² + iα m Ω_z) A = EI k⁴ a, i.e.

        A/a = 1/(1 − r² + 2iζ r_z),   r_z = Ω_z/ω₁ = −r,   ω₁ = k² √(EI/m),   2ζω₁ = α:

    |A|/a = 1/√((1 − r²)² + (2ζr)²); the response trails the bow by atan2(2ζr, 1 − r²)
    against the rotation (arg(A/a) > 0: counterclockwise of the clockwise-turning bow). The
    system is linear without the wall: the gravity sag adds unchanged (c0 = the sag).
    """
    c0, c1, residual, _ = _whirl_run(r, ALPHA_SYNC, 0.0)
    expected = _synchronous(r, ALPHA_SYNC)
    # Error budget: Newmark at 100 steps per revolution, (Ωh)²/12 ≈ 3e-4; the FE ω₁ (20
    # elements, rotary inertia) 1e-5; the transient left after 18.4/α, 1e-4 of the start-up
    # (observed |c1/A − 1| ≤ 6e-4). 3e-3 on the amplitude, 3e-3 rad on the phase.
    assert_allclose(abs(c1), abs(expected), rtol=3e-3)
    assert abs(np.angle(c1 / expected)) < 3e-3
    assert residual < 1e-2 * abs(expected) * 1e-3  # 1 % of |A| (a = 1 mm)
    # The sag superposes: the system is linear in the lateral DOFs. 1e-5 m (2e-5 of the
    # 0.52 m sag): once the bow's torque on θz is in, the sag and bow twist the rod by
    # ±5 mrad at 1× and the mean position moves by ~2 µm (second order in ψ).
    assert abs(c0 - sag_mid) < 1e-5


@pytest.mark.parametrize("r", [0.5, 2.0])
def test_internal_damping_in_fixed_axes_damps_the_whirl(r: float, sag_mid: complex) -> None:
    """With ``damping.internal = false``, βK acts on the fixed-axes velocity like external
    damping: the modal damping is 2ζω₁ = α + βω₁² (here β ω₁² = α, so twice α alone)."""
    beta = ALPHA_SYNC / OMEGA_1**2
    c0, c1, _, _ = _whirl_run(r, ALPHA_SYNC, beta, internal=False)
    expected = _synchronous(r, ALPHA_SYNC + beta * OMEGA_1**2)
    assert abs(expected - _synchronous(r, ALPHA_SYNC)) > 0.05 * abs(expected)
    # the higher modes' larger βω² only speeds the transient up; budget as above
    assert_allclose(abs(c1), abs(expected), rtol=1e-2)
    assert abs(np.angle(c1 / expected)) < 1e-2
    assert abs(c0 - sag_mid) < 1e-5  # as above


@pytest.mark.parametrize("r", [0.5, 2.0])
def test_synchronous_whirl_is_unaffected_by_internal_damping(r: float) -> None:
    """Internal (rotating) damping acts on the rate of deformation seen in the rotating
    frame, which is zero in synchronous whirl: the response is the closed form with α alone,
    however large β (here β ω₁² = α/4; the onset Ω = 5 ω₁ is above both speeds). With the
    sign of the circulatory term reversed, the whirl would see 2βω₁² of extra damping, an
    8 % smaller response at r = 2. Nearly weightless, so that the turn of the sag (next
    test) does not start a large transient."""
    beta = 0.25 * ALPHA_SYNC / OMEGA_1**2
    _, c1, residual, _ = _whirl_run(r, ALPHA_SYNC, beta, internal=True, weightless=True)
    expected = _synchronous(r, ALPHA_SYNC)
    assert abs(_synchronous(r, ALPHA_SYNC + 2 * beta * OMEGA_1**2) / expected - 1) > 0.04
    assert_allclose(abs(c1), abs(expected), rtol=3e-3)
    assert abs(np.angle(c1 / expected)) < 3e-3
    assert residual < 1e-2 * abs(expected) * 1e-3


def test_internal_damping_turns_the_gravity_sag() -> None:
    r"""A spinning rotor with rotating damping sags sideways: the fixed-axes static solution
    of (K − βΩ_z K J) q = f is q = K⁻¹f/(1 − iβΩ_z) in complex form (K J = J K): the sag of
    the clockwise rotor turns by atan(β|Ω|) to −x, against the rotation (the fibres
    approaching the bottom are being stretched: their viscous stress bends the rod as if it
    sagged to the right, so the elastic part sags to the left).

    Checked twice: the FE solution of that equation (solved here from the system matrices)
    has the closed form at mid-span, and a run started on it at full speed stays there.
    """
    beta, r = 0.01, 2.0
    omega_z = -r * OMEGA_1
    model = uniform_model(
        elements=20,
        overrides={
            "damping.alpha": ALPHA_SYNC,
            "damping.beta": beta,
            "operation.rpm": _rpm(r * OMEGA_1),
            "operation.ramp_time": 0.0,
            "solver.integrator": "newmark",
            "solver.dt": 0.01,
            "solver.output_interval": 0.01,
        },
    )
    system = build_system(model, wall=False)
    free = system.free
    A = system.reduce(system.K) - beta * omega_z * system.reduce(system.K_turned)
    q_eq = np.zeros(system.n_dof)
    q_eq[free] = spla.spsolve(A.tocsc(), system.f_static[free])
    mid = system.mesh.n_node // 2
    sag = _sag_mid()
    turned = _lateral(q_eq)[mid]
    assert_allclose(turned, sag / (1 - 1j * beta * omega_z), rtol=1e-9)
    assert turned.real < -0.04  # 5 cm to the left of the 0.52 m sag
    sol = simulate(system, duration=1.0, q0=q_eq)
    drift = np.abs(sol.u[:, :, UX] + 1j * sol.u[:, :, UY] - _lateral(q_eq)[None, :]).max()
    # Newton's tolerance on the 1.5 mm length scale: 1e-6 of it; a wrong sign would move
    # the rod by 2 × 5 cm.
    assert drift < 1e-6


@pytest.mark.xfail(
    strict=True,
    reason="known limitation: the bow's reaction torque on θz is not applied (a node-wise "
    "torque f_b'(ψ)·q is not mesh-consistent: it grew the default run's 1.0 m swing from "
    "0.73 to 1.77 mm between 100 and 200 elements); docs/theory.md, 'Bow'",
)
def test_bow_whirl_drag_twists_the_string() -> None:
    r"""The damped whirl of the bow takes power from the drive: the elastic energy
    ½∫EI|z'' − z0''(ψ)|² depends on the section angle ψ, and its torque per unit length
    t = −∂e/∂ψ = EI k⁴ a Im(A) sin²(ks) (A the complex response, z = A sin(ks) e^{iψ}) is
    the drag −m α Ω_z |A|² sin²(ks) (counterclockwise against the clockwise drive; its
    power balances the damping, m α Ω² |A|² L/2). Fixed at the top and free at the bit in
    torsion, the bit then lags the drive by θ(0) = ∫₀ᴸ t(s)(L − s) ds / (G I_p) = t₀ L²/(4 G I_p).
    """
    r, a = 2.0, 1e-3
    _, c1, _, sol = _whirl_run(r, ALPHA_SYNC, 0.0, a=a, weightless=True)
    amp = c1 * a
    omega_z = -r * OMEGA_1
    t0 = -LAB_MASS_PER_LENGTH * ALPHA_SYNC * omega_z * abs(amp) ** 2
    assert_allclose(t0, LAB_EI * (math.pi / L) ** 4 * a * amp.imag, rtol=1e-2)  # same thing
    expected = t0 * L**2 / (4 * G_MOD * I_POLAR)  # 4.9e-7 rad
    t = sol.t
    sel = t > t[-1] - 2 * (2 * math.pi / (r * OMEGA_1))
    twist_bit = float(np.mean(sol.u[sel, 0, TZ] - sol.u[sel, -1, TZ]))
    # linear torsion, Newmark at 100 steps per revolution: observed 3e-4 with the torque in
    assert_allclose(twist_bit, expected, rtol=1e-2)


# ----- internal damping: Jeffcott threshold --------------------------------------------


def _jeffcott_model(alpha: float, beta: float, internal: bool = True, **overrides):
    return uniform_model(
        elements=20,
        overrides={
            "damping.alpha": alpha,
            "damping.beta": beta,
            "damping.internal": internal,
            **WEIGHTLESS,
            **overrides,
        },
    )


def _rpm(omega: float) -> float:
    return omega * 60 / (2 * math.pi)


@pytest.mark.parametrize("ratio", [0.5, 2.0])
def test_jeffcott_onset_speed(ratio: float) -> None:
    r"""Onset of the internal-damping whirl of the first mode, Ω = ω₁ (1 + c_ext/c_int).

    In the complex modal form z̈ + (α + βω²) ż + ω²(1 − iβΩ_z) z = 0, the root reaches the
    imaginary axis, z = e^{iω_w t}, when ω_w = ω and (α + βω²) ω_w = βΩ_z ω²: the forward
    whirl (ω_w with the sign of Ω_z) at |Ω| = ω (1 + α/(βω²)). ``ratio`` = α/(βω₁²) gives
    onsets 1.5 ω₁ and 3 ω₁; the second mode's onset, 4ω₁(1 + ratio/16), lies above both.
    """
    beta = 0.02
    alpha = ratio * beta * OMEGA_1**2
    model = _jeffcott_model(alpha, beta)
    system = build_system(model, wall=False)
    expected = OMEGA_1 * (1 + alpha / (beta * OMEGA_1**2))

    def growth(omega: float) -> float:
        return whirl_stability(system, [_rpm(omega)]).growth_rate[0]

    onset = brentq(growth, 0.5 * expected, 2 * expected, xtol=1e-6 * expected)
    # FE ω₁ and rotary inertia ~1e-5, the rod's gyroscopic split (I_p k²/A ~ 1e-5): 1e-3.
    assert_allclose(onset, expected, rtol=1e-3)
    res = whirl_stability(system, [_rpm(0.9 * expected), _rpm(1.1 * expected)])
    assert res.stable == [True, False]
    assert res.whirl[1] == "forward"  # the growing whirl turns with the string
    d = res.to_dict()
    assert d["stable"] == [True, False] and len(d["eigenvalues"]) == 2


def test_no_onset_without_internal_damping() -> None:
    """βK in fixed axes is plain damping: every mode decays at every speed."""
    beta = 0.02
    model = _jeffcott_model(0.5 * beta * OMEGA_1**2, beta, internal=False)
    rpms = [_rpm(w) for w in OMEGA_1 * np.geomspace(0.1, 30.0, 12)]
    res = whirl_stability(model, rpms)
    assert all(res.stable)
    assert max(res.growth_rate) < 0
    # ... while with it the same rod is unstable above 1.5 ω₁
    assert not all(whirl_stability(_jeffcott_model(0.5 * beta * OMEGA_1**2, beta), rpms).stable)


def test_whirl_stability_without_damping_matches_solve_modes() -> None:
    """Undamped, the eigenvalues are ±iω of the gyroscopic modes of :func:`solve_modes`."""
    model = _jeffcott_model(0.0, 0.0)
    rpm = 300.0
    res = whirl_stability(model, [rpm], basis=None)
    lam = res.eigenvalues[0]
    assert np.abs(lam.real).max() < 1e-6 * np.abs(lam).max()
    modes = solve_modes(model, wall=False, rpms=[rpm], count=8)
    f = np.sort([m.frequency_hz for m in modes.modes])
    assert_allclose(np.sort(lam.imag)[:8] / (2 * math.pi), f, rtol=1e-8)


#: Jeffcott transient runs: α/(βω₁²) = 1/2, onset 1.5 ω₁; runs at ω₁ and 2 ω₁.
BETA_T = 0.05
ALPHA_T = 0.5 * BETA_T * OMEGA_1**2


@pytest.fixture(scope="module")
def jeffcott_runs():
    """Weightless free-standing rotor released from a planar half-sine of 1 mm at constant
    speed (no ramp), at 2/3 and 4/3 of the onset speed."""
    out = {}
    for r in (1.0, 2.0):
        omega = r * OMEGA_1
        model = _jeffcott_model(
            ALPHA_T,
            BETA_T,
            **{
                "operation.rpm": _rpm(omega),
                "operation.ramp_time": 0.0,
                "solver.integrator": "newmark",
                "solver.dt": 2 * math.pi / (2 * OMEGA_1) / 100,
                "solver.output_interval": 0.01,
            },
        )
        system = build_system(model, wall=False)
        q0 = np.zeros(system.n_dof)
        q0[UX::DOF_PER_NODE] = 1e-3 * np.sin(np.pi * system.mesh.s / L)
        q0[TY::DOF_PER_NODE] = 1e-3 * np.pi / L * np.cos(np.pi * system.mesh.s / L)
        sol = simulate(system, duration=10.0, q0=q0)
        assert sol.success
        rate = whirl_stability(system, [_rpm(omega)]).growth_rate[0]
        out[r] = (sol, rate)
    return out


def _envelope_rate(sol) -> tuple[float, np.ndarray, np.ndarray]:
    """Growth rate (1/s) of the lateral speed |ż| at mid-span over the last 6 s, and t, ż.
    The speed, not the position, so that the (52 µm) sag and its turn by the internal
    damping drop out."""
    mid = int(np.argmin(np.abs(sol.s - L / 2)))
    assert abs(sol.s[mid] - L / 2) < 1e-12
    t = sol.t
    zdot = sol.v[:, mid, UX] + 1j * sol.v[:, mid, UY]
    sel = t > 4.0
    slope = np.polyfit(t[sel], np.log(np.abs(zdot[sel])), 1)[0]
    return float(slope), t, zdot


def test_transient_grows_above_onset_and_decays_below(jeffcott_runs) -> None:
    """Above the onset the whirl grows, below it decays, at the eigenvalue's rate."""
    for r, (sol, rate) in jeffcott_runs.items():
        slope, _, z = _envelope_rate(sol)
        # closed-form rate of the first mode: (βΩω₁ − α − βω₁²)/2 to first order in the
        # damping, ±0.30 1/s here
        assert (rate > 0.2) if r == 2.0 else (rate < -0.2)
        # The backward whirl's faster decay leaves a ripple of the fit; observed 1e-4.
        assert_allclose(slope, rate, rtol=1e-2)
        # released at 1 mm (0.5 mm forward whirl): |ż| ≈ ω₁ × amplitude after 10 s
        assert (abs(z[-1]) > OMEGA_1 * 5e-3) if r == 2.0 else (abs(z[-1]) < OMEGA_1 * 1e-4)


def test_transient_unstable_whirl_is_forward(jeffcott_runs) -> None:
    """The internal-damping instability is a forward whirl: the orbit turns clockwise,
    with the string (x ẏ − y ẋ < 0 in the view of docs/model.md, conventions; on a
    circular orbit the velocity turns with the position)."""
    sol, _ = jeffcott_runs[2.0]
    _, t, zdot = _envelope_rate(sol)
    sel = t > 5.0
    turn = np.unwrap(np.angle(zdot[sel]))
    lam = whirl_stability(sol.model, [sol.model.operation.rpm]).eigenvalues[0]
    whirl_rate = abs(lam[np.argmax(lam.real)].imag)  # 4.94 rad/s, near ω₁
    # 3.9 clockwise turns in the last 5 s, at the growing mode's frequency (observed 1e-4)
    assert_allclose((turn[-1] - turn[0]) / (t[sel][-1] - t[sel][0]), -whirl_rate, rtol=1e-2)


# ----- mass eccentricity --------------------------------------------------------------


def test_eccentricity_outside_the_section_is_rejected() -> None:
    radius = LAB_OD / 2
    for e in (radius, 1.2 * radius):
        with pytest.raises(ModelError, match=r"eccentricity\.magnitude"):
            uniform_model(overrides={"eccentricity.magnitude": e})
    with pytest.raises(ModelError, match=r"eccentricity\.magnitude"):
        uniform_model(
            overrides={"eccentricity.magnitude": radius, "eccentricity.shape": "half_sine"}
        )
    uniform_model(overrides={"eccentricity.magnitude": 0.9 * radius})  # inside: fine


def test_added_polar_inertia_lowers_the_torsion_frequency() -> None:
    """Fixed (driven top) – free (bit) torsion: ω_n = (2n − 1)π/(2L) √(G I_p / j), with the
    rotary inertia per length j = ρ I_p without eccentricity and ρ I_p + ρ A e² with it."""
    e = 0.8 * LAB_OD / 2  # ρAe² = 1.28 ρ I_p: the frequency drops by a third

    def torsion_hz(model) -> np.ndarray:
        res = solve_modes(model, wall=False, rpms=[0], count=60)
        return np.array(sorted(m.frequency_hz for m in res.modes if m.type == "torsional"))

    plain = torsion_hz(uniform_model(elements=40))
    ecc = torsion_hz(uniform_model(elements=40, overrides={"eccentricity.magnitude": e}))
    n = np.arange(1, 3)
    base = (2 * n - 1) * math.pi / (2 * L) / (2 * math.pi)
    # linear shaft elements, (kh)² error ≤ 3e-4 for n ≤ 2 at 40 elements: 2e-3
    assert_allclose(plain[:2], base * math.sqrt(G_MOD / LAB_RHO), rtol=2e-3)
    j = LAB_RHO * I_POLAR + LAB_RHO * LAB_AREA * e**2
    assert_allclose(ecc[:2], base * math.sqrt(G_MOD * I_POLAR / j), rtol=2e-3)


def _state(system, rng):
    n = system.free.size
    q = 1e-4 * rng.standard_normal(n)
    v = 1e-3 * rng.standard_normal(n)
    a = 1e-2 * rng.standard_normal(n)
    local = system.free % DOF_PER_NODE
    q[local == TZ] = 0.5 * rng.standard_normal(np.sum(local == TZ))  # twist, rad
    v[local == TZ] = 3.0 * rng.standard_normal(np.sum(local == TZ))  # twist rate, rad/s
    a[local == TZ] = 20.0 * rng.standard_normal(np.sum(local == TZ))
    return q, v, a


def _eccentric_system(inclination: float = math.radians(60.0)):
    model = uniform_model(
        elements=10,
        inclination=inclination,
        overrides={
            "eccentricity.magnitude": 1e-3,
            "eccentricity.phase": 0.3,
            "eccentricity.twist": 0.7,
            "operation.rpm": 100.0,
            **_bow(amplitude=1e-3, phase=0.9),
        },
    )
    return build_system(model, wall=False)


def test_unbalance_loads_use_the_section_spin() -> None:
    """Loads of the offset mass centre at a given state, by hand from the rigid section:
    r_c = u + e(cos ψ, sin ψ), ψ = ψ0 + φ + q_θz ⇒ f = m e (ψ̇² cos ψ + ψ̈ sin ψ,
    ψ̇² sin ψ − ψ̈ cos ψ), M_z = m e (ü_x sin ψ − ü_y cos ψ) − m g sin(i) e cos ψ, with the
    section's own spin ψ̇ = φ̇ + q̇_θz (the twist rate is 3 rad/s against the drive's 10.5)."""
    system = _eccentric_system()
    system = dataclasses.replace(system, bow_load=np.zeros_like(system.bow_load))
    mesh, free = system.mesh, system.free
    rng = np.random.default_rng(1)
    q, v, a = _state(system, rng)
    drive = Drive(100.0 * 2 * math.pi / 60, 0.0)
    t = 0.37
    f, *_ = Dynamics(system).forces(q, v, a, t, drive, tangent=False)
    f = f - system.f_static[free]  # constant speed: no drive inertia

    def full(x):
        out = np.zeros(system.n_dof)
        out[free] = x
        return out.reshape(-1, DOF_PER_NODE)

    Q, V, A = full(q), full(v), full(a)
    h = np.diff(mesh.s)
    m_node = LAB_MASS_PER_LENGTH * (np.r_[h, 0] + np.r_[0, h]) / 2
    me = m_node * 1e-3
    psi = 0.3 + 0.7 * mesh.s + drive.angle(t) + Q[:, TZ]
    w = drive.rate(t) + V[:, TZ]
    wdot = A[:, TZ]
    g_perp = GRAVITY * math.sin(math.radians(60.0))
    expected = np.zeros_like(Q)
    expected[:, UX] = me * (w**2 * np.cos(psi) + wdot * np.sin(psi))
    expected[:, UY] = me * (w**2 * np.sin(psi) - wdot * np.cos(psi))
    expected[:, TZ] = me * (A[:, UX] * np.sin(psi) - A[:, UY] * np.cos(psi))
    expected[:, TZ] -= me * g_perp * np.cos(psi)  # the offset weight's torque
    is_free = np.zeros(system.n_dof, dtype=bool)
    is_free[free] = True
    is_free = is_free.reshape(-1, DOF_PER_NODE)
    got = full(f)
    for d in (UX, UY, TZ):
        sel = is_free[:, d]
        assert sel.sum() >= mesh.n_node - 2
        scale = np.abs(expected[:, d]).max()
        assert_allclose(got[sel, d], expected[sel, d], rtol=0, atol=1e-12 * scale)
    # nothing on the other DOFs (no bow here)
    assert np.abs(got[:, [2, TX, TY]]).max() == 0.0
    # the drive's speed alone, or a missing gravity torque, would be off by far more
    w_drive_only = me * (drive.rate(t) ** 2 * np.cos(psi) + wdot * np.sin(psi))
    assert np.abs(w_drive_only - expected[:, UX]).max() > 0.2 * np.abs(expected[:, UX]).max()
    gravity_torque = me * g_perp * np.cos(psi)
    assert np.abs(gravity_torque).max() > 0.2 * np.abs(expected[:, TZ]).max()


def test_load_tangents_match_finite_differences() -> None:
    """The Newton tangents ∂f/∂q, ∂f/∂q̇, ∂f/∂q̈ of the bow and eccentricity loads (node
    blocks on ux, uy, uz, θx, θy, θz) against central differences. The loads are node-local,
    so one perturbation of a local DOF at every node at once gives a whole column."""
    system = _eccentric_system()
    dyn = Dynamics(system)
    rng = np.random.default_rng(2)
    q, v, a = _state(system, rng)
    drive = Drive(100.0 * 2 * math.pi / 60, 0.4)
    t = 0.13  # inside the ramp: φ̈ ≠ 0
    _, dq, dv, da, _ = dyn.forces(q, v, a, t, drive, tangent=True)
    nl = dyn.node_local
    valid = nl < dyn.n_free

    def local(f):
        fe = np.append(f, 0.0)
        return fe[nl]

    for name, block, which in (("q", dq, 0), ("v", dv, 1), ("a", da, 2)):
        for k in range(DOF_PER_NODE):
            step = 1e-5
            cols = nl[:, k][valid[:, k]]
            args_p = [q.copy(), v.copy(), a.copy()]
            args_m = [q.copy(), v.copy(), a.copy()]
            args_p[which][cols] += step
            args_m[which][cols] -= step
            fp = local(dyn.forces(*args_p, t, drive, tangent=False)[0])
            fm = local(dyn.forces(*args_m, t, drive, tangent=False)[0])
            fd = (fp - fm) / (2 * step)
            rows = valid & valid[:, k][:, None]
            scale = max(np.abs(block).max(), 1e-30)
            assert_allclose(
                np.where(rows, fd, 0.0),
                np.where(rows, block[:, :, k], 0.0),
                rtol=0,
                atol=1e-6 * scale,
                err_msg=f"d f / d {name}[{k}]",
            )


@pytest.mark.parametrize("psi", [0.0, 0.7, -2.4])
def test_transient_bow_load_is_the_static_one_turned_by_the_section(psi: float) -> None:
    """The bow's load in the time loop (the NumPy reference; the compiled kernel is held to it
    in tests/test_compiled.py) is exactly the static bow load turned by the sections' angle
    ψ: a bow load 3 % off in the transient path fails here (rtol 1e-12), whatever the
    golden master says."""
    model = uniform_model(
        elements=20, overrides={**_bow(amplitude=1e-3, phase=0.4), **WEIGHTLESS}
    )
    system = build_system(model, wall=False)
    dyn = Dynamics(system)
    omega = 5.0  # rad/s, no ramp: the drive angle at t is −omega t (clockwise)
    drive = Drive(omega, 0.0)
    t = (4 * math.pi - psi) / omega  # two turns on: the angle is ψ − 4π
    assert_allclose(drive.angle(t), psi - 4 * math.pi, atol=1e-14)
    n_free = system.free.size
    zero = np.zeros(n_free)
    f, *_ = dyn.forces(zero, zero, None, t, drive, tangent=False)
    bow = f - dyn.f_static + dyn.m_rot * drive.accel(t)
    expected = bow_force(system, psi)[system.free]
    assert np.max(np.abs(expected)) > 0
    assert_allclose(bow, expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))
