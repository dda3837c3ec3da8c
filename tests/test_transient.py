"""Verification of the transient solver (:func:`bhadyn.solve.simulate.simulate`), issue 3.

What is checked, and against what (STYLE §7):

- invariants in time: the average-acceleration Newmark rule conserves the energy of an
  undamped, contact-free linear string to round-off; HHT-α dissipates it;
- analytic/independent solutions: the free-vibration frequency of the transient equals the
  modal analysis; a damped run without rotation settles on the static solution; a slowly
  turning string on the wall climbs to the Coulomb friction angle atan(μ) on the right-hand
  side (docs/model.md, conventions); the unbalance response of a contact-free string below
  resonance equals the
  linear steady forced response, solved here independently in the frequency domain;
- convergence: the declared order 2 of Newmark against the exact solution of the linear
  system (matrix exponential); time-step and mesh convergence of the base case's x range;
- cost bounds: Newton iterations per step and rejected steps of the base case.

The models are the built-in laboratory rig (docs/model.md, the rig) with dotted overrides on coarse
meshes
(20–40 elements) so that the default suite runs in about a minute on two cores; the finer
versions are marked ``slow``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla
from numpy.testing import assert_allclose

from bhadyn.fe import build_system, interpolate_lateral
from bhadyn.model import DOF_PER_NODE, UX, UY, load_model
from bhadyn.solve import (
    GeneralizedAlpha,
    Solution,
    Status,
    StepPolicy,
    simulate,
    solve_modes,
    solve_static,
)

#: Overrides that make the rig a linear, undamped, non-rotating string.
LINEAR_UNDAMPED = [
    "damping.alpha=0",
    "damping.beta=0",
    "operation.rpm=0",
    "eccentricity.magnitude=0",
]


def _rig(*overrides: str, elements: int = 20):
    return load_model("lab-rig", [f"numerics.elements={elements}", *overrides])


def _full_states(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """All DOFs (n_out, n_dof) and velocities from a solution. At rpm 0 the drive angle is 0,
    so the total θz that Solution stores is the relative θz the system matrices act on."""
    n = sol.t.size
    return sol.u.reshape(n, -1), sol.v.reshape(n, -1)


def _energy(system, Q: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic energy ½vᵀMv and total energy ½vᵀMv + ½qᵀKq − fᵀq per output time, J."""
    kinetic = 0.5 * np.einsum("ti,ti->t", V, (system.M @ V.T).T)
    potential = 0.5 * np.einsum("ti,ti->t", Q, (system.K @ Q.T).T) - Q @ system.f_static
    return kinetic, kinetic + potential


def _zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times where y changes sign, by linear interpolation."""
    i = np.flatnonzero(np.sign(y[:-1]) * np.sign(y[1:]) < 0)
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


# ----- energy and frequency of free vibration ------------------------------------------------

#: Step and span of the free-vibration runs: 20 s is about 24 periods of the first lateral
#: mode (1.21 Hz with 20 elements, pinned bit, clamped top).
FREE_DT = 5e-3
FREE_DURATION = 20.0


@pytest.fixture(scope="module")
def free_vibration():
    """Undamped, contact-free, non-rotating rig released from straight (q = 0), which is not
    an equilibrium: gravity makes it swing about its static sag. Run with Newmark and HHT."""
    model = _rig(*LINEAR_UNDAMPED)
    system = build_system(model, wall=False)
    runs = {}
    for name, scheme in (
        ("newmark", GeneralizedAlpha.newmark()),
        ("hht", GeneralizedAlpha.hht(0.8)),
    ):
        runs[name] = simulate(
            system,
            duration=FREE_DURATION,
            scheme=scheme,
            steps=StepPolicy(dt=FREE_DT),
            output_interval=FREE_DT,
            start_static=False,
        )
    return system, runs


def test_newmark_conserves_energy_of_undamped_linear_string(free_vibration) -> None:
    system, runs = free_vibration
    sol = runs["newmark"]
    assert sol.status is Status.SUCCESS
    assert sol.stats["rejected_steps"] == 0
    kinetic, energy = _energy(system, *_full_states(sol))
    # The energy swings between kinetic and potential; measure its drift against the largest
    # kinetic energy reached (the released gravity work, ~0.03 J).
    assert kinetic.max() > 0.01
    drift = np.abs(energy - energy[0]).max() / kinetic.max()
    # Trapezoidal Newmark conserves this energy exactly for a linear undamped system; what
    # is left is the Newton tolerance and round-off (observed ~2e-9 over 4000 steps).
    assert drift < 1e-6


def test_hht_dissipates_energy(free_vibration) -> None:
    system, runs = free_vibration
    sol = runs["hht"]
    assert sol.status is Status.SUCCESS
    _, energy = _energy(system, *_full_states(sol))
    q_eq = solve_static(system).q
    # energy above the static equilibrium, ½ fᵀq_s at the release
    e_eq = -0.5 * float(system.f_static @ q_eq)
    excess = energy - e_eq
    assert excess[0] > 0
    # maxima over 2 s windows (spanning a period of the slowest mode) never grow...
    t = sol.t
    peaks = np.array([excess[(t >= a) & (t < a + 2.0)].max() for a in np.arange(0, 20, 2.0)])
    assert np.all(np.diff(peaks) < 0)
    # ... and the run loses a clear share of it. HHT (ρ∞ = 0.8, α_f = 1/9) keeps second order,
    # so its numerical damping of a well-resolved mode (ωΔt = 0.04 for the first) is weak and
    # grows with ωΔt: the released higher modes lose most. Observed loss 0.15 % over 20 s,
    # against a Newmark drift of ~1e-9; the bound 0.05 % leaves a factor 3.
    assert excess[-1] < (1 - 5e-4) * excess[0]


def test_free_vibration_frequency_matches_modal_analysis(free_vibration) -> None:
    system, runs = free_vibration
    sol = runs["newmark"]
    modes = solve_modes(system, wall=False, rpms=[0])
    f_modal = next(m.frequency_hz for m in modes.modes if m.type == "lateral")
    t, _, y = sol.trajectory(1.0)
    _, y_static = _static_position(system, 1.0)
    crossings = _zero_crossings(t, y - y_static)
    assert crossings.size > 40
    f_transient = (crossings.size - 1) / (2.0 * (crossings[-1] - crossings[0]))
    # Newmark lengthens the period by (ωΔt)²/12 ≈ 1.2e-4 here; the higher modes released with
    # the first one shift single crossings slightly (observed difference 7e-5).
    assert_allclose(f_transient, f_modal, rtol=2e-3)


def _static_position(system, s: float) -> tuple[float, float]:
    """(x, y) of the static equilibrium at ``s`` m from the bit, m."""
    q = solve_static(system).q
    u = q.reshape(1, system.mesh.n_node, DOF_PER_NODE)
    x, y = interpolate_lateral(system.mesh.s, u, s)
    return float(x[0]), float(y[0])


# ----- damped run settles on the static solution ---------------------------------------------


def test_damped_run_without_rotation_settles_on_static_solution() -> None:
    # Strong mass-proportional damping (α = 20 1/s, overdamping the first lateral modes) so
    # that 3 s suffice; friction stays on (μ = 0.2) and the start is off-equilibrium: straight
    # in y (the string drops onto the wall) and bowed 0.5 mm sideways, so the contact nodes
    # slide along the wall back to the bottom.
    # Full Newton: its last increment is below the tolerance and its error far below (quadratic
    # convergence), so the settled state is exact to the tolerances below. Modified Newton (the
    # default) converges linearly: its states carry an error of the order of the Newton
    # tolerance (1e-6 of the clearance per step), which shows as a velocity floor, checked last.
    model = _rig(
        "damping.alpha=20", "operation.rpm=0", "eccentricity.magnitude=0", "solver.newton=full"
    )
    system = build_system(model)
    static = solve_static(system, wall_model="penalty")  # the run's own wall
    q0 = np.zeros(system.n_dof)
    q0[UX::DOF_PER_NODE] = 0.5e-3 * np.sin(np.pi * system.mesh.s / system.mesh.s[-1])
    sol = simulate(system, duration=3.0, q0=q0, output_interval=0.01)
    assert sol.status is Status.SUCCESS
    assert np.any(static.in_contact)
    Q, V = _full_states(sol)
    clearance = float(system.contact.clearance.max())
    # Displacements: the slowest component (sideways creep under the regularised friction)
    # decays as e^{-t/τ}, τ ≈ 0.3 s; at 3 s it is ~6e-9 m, so 2e-5 of the clearance (3e-8 m)
    # leaves a margin of 5.
    lateral = np.r_[
        np.arange(UX, system.n_dof, DOF_PER_NODE), np.arange(UY, system.n_dof, DOF_PER_NODE)
    ]
    assert_allclose(Q[-1][lateral], static.q[lateral], rtol=0, atol=2e-5 * clearance)
    assert_allclose(Q[-1], static.q, rtol=0, atol=1e-6)  # rotations and axial, rad and m
    assert np.abs(V[-1]).max() < 1e-6
    # the wall forces are the static side forces
    assert_allclose(
        sol.contact_force[-1], static.side_force, rtol=0, atol=1e-6 * static.side_force.max()
    )
    modified = simulate(
        build_system(model.model_copy(update={"solver": model.solver.model_copy(
            update={"newton": "modified"})})),
        duration=3.0, q0=q0, output_interval=0.01,
    )
    Qm, Vm = _full_states(modified)
    assert_allclose(Qm[-1][lateral], static.q[lateral], rtol=0, atol=2e-5 * clearance)
    assert np.abs(Vm[-1]).max() < 1e-4  # the Newton tolerance's floor: 1e-6 c / dt ≈ 1e-4


# ----- friction climb angle ------------------------------------------------------------------


def _mean_wall_angle(mu: float) -> tuple[float, float, Solution]:
    """Mean angular position atan2(x, −y) at 1.0 m from the bit (deg) and mean x (m), for a
    slowly turning rig without eccentricity."""
    model = _rig(
        "operation.rpm=30",
        "operation.ramp_time=0.3",
        "eccentricity.magnitude=0",
        f"wellbore.friction={mu}",
    )
    sol = simulate(model, duration=3.0, output_interval=5e-3)
    t, x, y = sol.trajectory(1.0)
    keep = t > 1.5
    angle = np.degrees(np.arctan2(x[keep], -y[keep]))
    return float(angle.mean()), float(x[keep].mean()), sol


@pytest.mark.parametrize("mu", [0.2, 0.4])
def test_slow_rotation_climbs_to_friction_angle_on_right_wall(mu: float) -> None:
    # A section sliding on the wall at rest laterally: gravity's tangential component W sin φ
    # balances friction μ W cos φ, so φ = atan μ. At 30 r/min the slip speed R ω = 7.9 mm/s
    # is ~8 v_reg, so the regularised μ is within 1 % of Coulomb's; bending and the friction
    # moment's twist shift the angle a little (observed +0.3° at μ 0.2, +0.5° at μ 0.4).
    angle, x_mean, sol = _mean_wall_angle(mu)
    assert sol.status is Status.SUCCESS
    node = int(np.argmin(np.abs(sol.s - 1.0)))
    assert np.all(sol.contact_force[sol.t > 1.5, node] > 0), "1.0 m must ride the wall"
    # clockwise rotation climbs the right-hand wall (docs/model.md, conventions): x > 0
    assert x_mean > 0
    assert abs(angle - math.degrees(math.atan(mu))) < 1.0


def test_no_friction_gives_no_climb() -> None:
    angle, _, sol = _mean_wall_angle(0.0)
    assert sol.status is Status.SUCCESS
    assert abs(angle) < 0.5


# ----- unbalance response below resonance ----------------------------------------------------


def test_unbalance_response_matches_linear_forced_response() -> None:
    # A short, contact-free rig (0.5 m: first lateral mode 19.4 Hz) at 300 r/min (5 Hz, a
    # quarter of it), 1 mm eccentricity, α = 5 1/s so the start-up transient has died out
    # (time constant ~0.3 s) by t = 1 s.
    rpm, e, psi0 = 300.0, 1e-3, 0.7
    model = _rig(
        "bha.sections.1.length=0.49",
        f"operation.rpm={rpm}",
        "operation.ramp_time=0.3",
        f"eccentricity.magnitude={e}",
        f"eccentricity.phase={psi0}",
        "damping.alpha=5",
        "numerics.measuring_positions=[0.25]",
    )
    system = build_system(model, wall=False)
    f1 = solve_modes(system, wall=False, rpms=[0]).modes[0].frequency_hz
    assert rpm / 60.0 < 0.3 * f1
    sol = simulate(system, duration=2.0)
    assert sol.status is Status.SUCCESS

    # Independent linear steady state. After the ramp the drive angle is
    # φ(t) = −Ω(t − T/2) (clockwise), so the unbalance force at node i is
    # m_i e Ω² (cos ψ, sin ψ), ψ = ψ0 + ΩT/2 − Ωt, i.e. F = Re[F̂ e^{−iΩt}] with
    # F̂x = m_i e Ω² e^{i(ψ0 + ΩT/2)} and F̂y = −i F̂x. With q = Re[Q e^{−iΩt}] the
    # equation M q̈ + (C + Ω_z G) q̇ + K q = F (Ω_z = −Ω) gives
    # (K − Ω² M − iΩ (C + Ω_z G)) Q = F̂.
    mesh = system.mesh
    omega = model.operation.rotary_speed
    T = model.operation.ramp_time
    m_elem = mesh.mass_per_length * mesh.length
    m_node = np.zeros(mesh.n_node)
    m_node[:-1] += m_elem / 2
    m_node[1:] += m_elem / 2
    F = np.zeros(system.n_dof, dtype=complex)
    F[UX::DOF_PER_NODE] = m_node * e * omega**2 * np.exp(1j * (psi0 + omega * T / 2))
    F[UY::DOF_PER_NODE] = -1j * F[UX::DOF_PER_NODE]
    free = system.free
    Mf, Kf = system.reduce(system.M).toarray(), system.reduce(system.K).toarray()
    Cf, Gf = system.reduce(system.C).toarray(), system.reduce(system.G).toarray()
    # The internal damping βK acts in the rotating frame: in fixed axes the stiffness is
    # K − β Ω_z K J (docs/theory.md), which also turns the gravity sag by about βΩ.
    KJ = system.reduce(system.K_turned).toarray()
    K_spin = Kf - model.damping.beta * (-omega) * KJ
    A = K_spin - omega**2 * Mf - 1j * omega * (Cf - omega * Gf)
    Q = np.zeros(system.n_dof, dtype=complex)
    Q[free] = np.linalg.solve(A, F[free])

    t, x, y = sol.trajectory(0.25)
    q_s = np.zeros(system.n_dof)
    q_s[free] = np.linalg.solve(K_spin, system.f_static[free])
    x_s, y_s = (
        float(v[0])
        for v in interpolate_lateral(mesh.s, q_s.reshape(1, mesh.n_node, DOF_PER_NODE), 0.25)
    )
    node = int(np.argmin(np.abs(mesh.s - 0.25)))
    assert abs(mesh.s[node] - 0.25) < 1e-12
    keep = t > 1.0
    tk = t[keep]
    phasor = np.exp(-1j * omega * tk)
    x_lin = x_s + np.real(Q[DOF_PER_NODE * node + UX] * phasor)
    y_lin = y_s + np.real(Q[DOF_PER_NODE * node + UY] * phasor)
    amplitude = abs(Q[DOF_PER_NODE * node + UX])
    # a response worth comparing: about the one-mode estimate e r²/(1 − r²), r = Ω/ω₁
    r = rpm / 60.0 / f1
    assert amplitude > 0.5 * e * r**2 / (1 - r**2)
    # The whole orbit (amplitude and phase) within 1 % of its amplitude: HHT's period error
    # (ΩΔt)²/12 ≈ 1e-4 accumulates to a phase drift < 1e-3 rad by t = 2 s (observed 0.1 %).
    assert_allclose(x[keep], x_lin, rtol=0, atol=1e-2 * amplitude)
    assert_allclose(y[keep], y_lin, rtol=0, atol=1e-2 * amplitude)
    # forward whirl: the centre orbits clockwise like the string (x ẏ − y ẋ < 0 about the
    # static point)
    xr, yr = x[keep] - x_s, y[keep] - y_s
    assert np.mean(xr[:-1] * np.diff(yr) - yr[:-1] * np.diff(xr)) < 0


# ----- declared order of Newmark -------------------------------------------------------------


def test_newmark_is_second_order_on_linear_damped_string() -> None:
    # Contact-free rig with its default Rayleigh damping, at rest: released from its static
    # sag plus a mix of the first and third lateral modes (a smooth start, so the error is
    # that of resolved modes; released high modes would converge only once ωΔt ≪ 1).
    # Reference: the exact solution of the linear system by the matrix exponential.
    model = _rig("operation.rpm=0", "eccentricity.magnitude=0")
    system = build_system(model, wall=False)
    free = system.free
    Mf, Kf = system.reduce(system.M).toarray(), system.reduce(system.K).toarray()
    Cf = system.reduce(system.C).toarray()
    n = free.size
    _, Phi = sla.eigh(Kf, Mf, subset_by_index=[0, 3])
    q_static = np.linalg.solve(Kf, system.f_static[free])
    amp = 1e-3  # m
    dq0 = (
        amp * Phi[:, 0] / np.abs(Phi[:, 0]).max() + 0.5 * amp * Phi[:, 2] / np.abs(Phi[:, 2]).max()
    )
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(Mf, Kf)
    A[n:, n:] = -np.linalg.solve(Mf, Cf)
    t_end = 2.0
    exact = q_static + (sla.expm(A * t_end) @ np.r_[dq0, np.zeros(n)])[:n]
    q0 = np.zeros(system.n_dof)
    q0[free] = q_static + dq0

    dts = np.array([0.02, 0.01, 0.005, 0.0025])
    errors = []
    for dt in dts:
        sol = simulate(
            system,
            duration=t_end,
            scheme=GeneralizedAlpha.newmark(),
            steps=StepPolicy(dt=float(dt)),
            output_interval=float(dt),
            q0=q0,
        )
        assert sol.status is Status.SUCCESS
        assert sol.stats["rejected_steps"] == 0
        assert_allclose(sol.t[-1], t_end, rtol=1e-12)
        errors.append(np.abs(sol.u[-1].reshape(-1)[free] - exact).max())
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    # declared order 2 (observed slope 2.09: the coarsest step, ωΔt = 0.5 for mode 3, is
    # slightly pre-asymptotic)
    assert GeneralizedAlpha.newmark().order == 2
    assert 1.8 <= slope <= 2.2, (errors, slope)


# ----- base case: time-step and mesh convergence, cost --------------------------------------


def base_case_ranges(*overrides: str, revolutions: float = 3.0) -> tuple[dict, dict]:
    """x and y ranges (mm, peak-to-peak after discarding the first half of the record) at
    1.0 m and 0.3 m of the docs/model.md, reference studies base case (100 r/min, WOB 0, μ 0.2),
    and the run's stats.
    The run lasts the start-up ramp plus ``revolutions`` turns."""
    model = load_model(None, list(overrides))  # the default, calibrated rig
    duration = model.operation.ramp_time + revolutions * 60.0 / model.operation.rpm
    sol = simulate(model, duration=duration)
    assert sol.status is Status.SUCCESS, sol.message
    out = {}
    for s in (1.0, 0.3):
        t, x, y = sol.trajectory(s)
        keep = t >= duration / 2
        out[s] = (1e3 * float(np.ptp(x[keep])), 1e3 * float(np.ptp(y[keep])))
    return out, sol.stats


def test_base_case_time_step_and_mesh_convergence_coarse() -> None:
    # Coarse versions of the convergence table (docs/transient_verification.md) on the default,
    # bowed rig at fixed steps: 50 → 100 elements at dt 2e-3, and dt 2e-3 → 1e-3 at 50
    # elements. (The bows near the bit span 0.25 m: 20 elements, 0.1 m each, do not resolve
    # them.)
    fixed = "solver.error_tolerance=off"
    coarse, stats = base_case_ranges("numerics.elements=50", "solver.dt=2e-3", fixed)
    fine_h, _ = base_case_ranges("numerics.elements=100", "solver.dt=2e-3", fixed)
    fine_dt, _ = base_case_ranges("numerics.elements=50", "solver.dt=1e-3", fixed)
    x0 = coarse[1.0][0]
    # a swing of the size the published study reports (0.70 mm), not a blow-up
    assert 0.4 < x0 < 1.2
    # Stated bound: halving dt or the element length changes x_range at 1.0 m by less than
    # 0.01 mm (1.4 % of 0.70 mm; observed 2.2e-3 mm for dt, 1.1e-3 mm for the mesh).
    assert abs(fine_h[1.0][0] - x0) < 0.01
    assert abs(fine_dt[1.0][0] - x0) < 0.01
    # cost bounds (STYLE §7.5): Newton converges in about two iterations per step
    assert stats["newton_iterations"] / stats["steps"] < 3.0
    assert stats["rejected_steps"] <= 0.02 * stats["steps"]


@pytest.mark.slow
def test_base_case_time_step_and_mesh_convergence_default_mesh() -> None:
    # The default model (100 elements): at fixed steps dt 1e-3 against 5e-4; under the
    # default error control against a tighter tolerance, against 200 elements, and against
    # the fixed 1 ms step whose answers it reproduces.
    fixed, stats = base_case_ranges("solver.error_tolerance=off")
    fine_dt, _ = base_case_ranges("solver.error_tolerance=off", "solver.dt=5e-4")
    base, controlled = base_case_ranges()
    tight, _ = base_case_ranges("solver.error_tolerance=1e-5")
    fine_h, _ = base_case_ranges("numerics.elements=200")
    for s in (1.0, 0.3):
        # stated bound: 0.005 mm on the x range (0.7 % of 0.70 mm; observed on the calibrated
        # default: 1.1e-3 mm for dt, 2.5e-3 mm for the mesh)
        assert abs(fine_dt[s][0] - fixed[s][0]) < 5e-3
        assert abs(fine_h[s][0] - base[s][0]) < 5e-3
        assert abs(tight[s][0] - base[s][0]) < 5e-3
        assert abs(base[s][0] - fixed[s][0]) < 5e-3
    for st in (stats, controlled):
        assert st["newton_iterations"] / st["steps"] < 3.0
    # the bowed default lifts off the wall near the bit at start-up: a few fixed steps are
    # retried at half the step (6 of 2,324 observed on the calibrated default, 0.26 %); under
    # error control a rejection is the control at work, but stays rare
    assert stats["rejected_steps"] <= 0.005 * stats["steps"]
    assert controlled["rejected_steps"] <= 0.03 * controlled["steps"]
    assert 0 < controlled["max_error_estimate"] <= 3e-5


@pytest.fixture(scope="module")
def lab():
    """The straight laboratory rig on 40 elements (fast)."""
    return load_model("lab-rig", {"numerics.elements": 40})


def test_a_stop_request_ends_the_run_at_the_step_it_was_seen(lab) -> None:
    """``stop`` is asked after every accepted step; the step it stops at is recorded."""
    calls = {"n": 0}

    def stop() -> bool:
        calls["n"] += 1
        return calls["n"] >= 5

    sol = simulate(lab, duration=0.1, steps=StepPolicy(dt=1e-3), output_interval=0.05, stop=stop)
    assert sol.status is Status.INTERRUPTED
    assert sol.t[-1] == pytest.approx(5e-3, rel=1e-9)
    assert sol.stats["steps"] == 5


def test_failures_before_and_inside_a_step_keep_what_exists(lab, monkeypatch) -> None:
    """A failed initial static solve gives a FAILED solution with no output; an arithmetic
    error inside a step ends the run FAILED with the states before it kept."""
    import bhadyn.solve.transient.engine as engine
    from bhadyn.solve import SolverError
    from bhadyn.solve.transient.dynamics import Dynamics

    def no_static(*args, **kwargs):
        raise SolverError("no equilibrium")

    with monkeypatch.context() as m:
        m.setattr(engine, "solve_static", no_static)
        sol = simulate(lab, duration=0.01)
    assert sol.status is Status.FAILED and sol.t.size == 0
    assert "initial static solve failed: no equilibrium" in sol.message

    # the NumPy reference path: a load evaluation fails
    real = Dynamics.loads
    count = {"n": 0}

    def flaky(self, *args, **kwargs):
        count["n"] += 1
        if count["n"] > 40:
            raise FloatingPointError("overflow in the contact law")
        return real(self, *args, **kwargs)

    numpy_lab = lab.model_copy(update={"solver": lab.solver.model_copy(update={"kernel": "numpy"})})
    with monkeypatch.context() as m:
        m.setattr(Dynamics, "loads", flaky)
        sol = simulate(numpy_lab, duration=0.1, output_interval=1e-3)
    assert sol.status is Status.FAILED
    assert "overflow in the contact law" in sol.message and sol.t.size > 3
    assert np.all(np.isfinite(sol.u))

    # the compiled path: the step kernel fails
    import bhadyn.solve.transient.compiled as compiled

    real_kernel = compiled.newton_kernel
    calls = {"n": 0}

    def flaky_kernel(*args):
        calls["n"] += 1
        if calls["n"] > 12:
            raise ZeroDivisionError("pivot")
        return real_kernel(*args)

    monkeypatch.setattr(compiled, "newton_kernel", flaky_kernel)
    sol = simulate(lab, duration=0.1, output_interval=1e-3)
    assert sol.status is Status.FAILED and "pivot" in sol.message
    assert sol.t.size > 3
    assert np.all(np.isfinite(sol.u))
