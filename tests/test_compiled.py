"""The compiled step against the NumPy reference path.

The reference (``solver.kernel = "numpy"``: :class:`~bhadyn.solve.transient.newton.NewtonStepper`
over the sparse system and the NumPy load functions) and the compiled step
(:class:`~bhadyn.solve.transient.compiled.CompiledStepper`) implement the same algorithm; with
full Newton they must agree to 1e-10 of the clearance over a run with every load switched on,
take the same steps and the same Newton iterations. Modified Newton (the default) changes the
answers only within the Newton tolerance. The pieces are checked on their own: node blocks,
block LU against a dense solve, and the node-load kernel against the NumPy laws with their
tangents.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from bhadyn.fe import build_system, to_blocks
from bhadyn.model import load_model
from bhadyn.physics.node_kernels import node_loads
from bhadyn.solve import simulate
from bhadyn.solve.transient.block_lu import block_factor, block_matvec_add, block_solve
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics

#: Every load on: bow (default model) or eccentricity with fluid drag and added mass (rig).
CASES = {
    "bowed default": (None, []),
    "eccentric rig in mud": (
        "lab-rig",
        [
            "eccentricity.magnitude=0.002",
            "eccentricity.twist=3.0",
            "fluid.density=1000",
            "fluid.drag_coefficient=1.0",
            "fluid.added_mass_coefficient=1.0",
            "operation.rpm=300",
        ],
    ),
    "free bit, pinned top, Timoshenko": (
        "lab-rig",
        ["boundary.bit=free", "boundary.top=pinned", "numerics.timoshenko=true"],
    ),
    "field prototype": ("field-prototype", ["numerics.elements=30"]),
}


def _run(source, overrides, kernel, newton, duration=None):
    model = load_model(source, [*overrides, f"solver.kernel={kernel}", f"solver.newton={newton}"])
    if duration is None:  # a few hundred steps: the field string turns ten times slower
        duration = 2.0 if source == "field-prototype" else 0.3
    return simulate(model, duration=duration)


@pytest.mark.parametrize("case", sorted(CASES))
def test_compiled_full_newton_matches_the_reference_to_1e_10(case):
    # Fixed steps: under error control a step-size decision whose estimate sits within
    # round-off of its threshold could go either way on another processor (the closest one
    # here has a margin of 3.6e-3 against estimates that differ by 7e-7 between the two
    # kernels); the control itself is compared in test_compiled_error_estimate_is_the_schemes.
    source, overrides = CASES[case]
    overrides = [*overrides, "solver.error_tolerance=off"]
    ref = _run(source, overrides, "numpy", "full")
    fast = _run(source, overrides, "compiled", "full")
    assert ref.success and fast.success
    assert fast.stats["steps"] == ref.stats["steps"]
    assert fast.stats["newton_iterations"] == ref.stats["newton_iterations"]
    assert fast.t.shape == ref.t.shape
    c = float(np.max(ref.clearance))
    lateral = np.abs(fast.u[:, :, :2] - ref.u[:, :, :2])
    assert np.max(lateral) < 1e-10 * c
    assert np.max(np.abs(fast.u - ref.u)) < 1e-10 * max(1.0, float(np.max(np.abs(ref.u))))
    scale = max(float(np.max(ref.contact_force)), 1e-12)
    assert np.max(np.abs(fast.contact_force - ref.contact_force)) < 1e-8 * scale


@pytest.mark.parametrize("case", sorted(CASES))
def test_modified_newton_stays_within_the_newton_tolerance(case):
    source, overrides = CASES[case]
    full = _run(source, overrides, "compiled", "full")
    modified = _run(source, overrides, "compiled", "modified")
    assert modified.success
    assert modified.stats["factorisations"] < 0.6 * full.stats["factorisations"]
    c = float(np.max(full.clearance))
    # Newton stops at 1e-6 of the clearance per step; over a short run that stays below 1e-4
    assert np.max(np.abs(modified.u[:, :, :2] - full.u[:, :, :2])) < 1e-4 * c


def test_node_blocks_hold_the_matrix_and_refuse_a_wider_one():
    system = build_system(load_model("lab-rig", {"numerics.elements": 12}))
    free = np.zeros(system.n_dof, dtype=bool)
    free[system.free] = True
    b = to_blocks(system.K, system.mesh.n_node, free)
    x = np.random.default_rng(1).normal(size=system.n_dof) * free
    y = np.zeros(system.n_dof)
    block_matvec_add(b.D, b.U, b.L, x, 1.0, y)
    expect = (system.K @ x) * free
    assert np.allclose(y, expect, rtol=1e-13, atol=1e-12 * np.max(np.abs(expect)))
    wide = sp.csr_matrix(([1.0], ([0], [12])), shape=(system.n_dof, system.n_dof))
    with pytest.raises(ValueError, match="neighbours"):
        to_blocks(wide, system.mesh.n_node, np.ones(system.n_dof, dtype=bool))


def test_block_lu_solves_a_nonsymmetric_block_tridiagonal_system():
    rng = np.random.default_rng(7)
    n = 9
    D = rng.normal(size=(n, 6, 6)) + 8 * np.eye(6)
    U = rng.normal(size=(n - 1, 6, 6))
    L = rng.normal(size=(n - 1, 6, 6))
    A = np.zeros((6 * n, 6 * n))
    for i in range(n):
        A[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = D[i]
        if i < n - 1:
            A[6 * i : 6 * i + 6, 6 * i + 6 : 6 * i + 12] = U[i]
            A[6 * i + 6 : 6 * i + 12, 6 * i : 6 * i + 6] = L[i]
    r = rng.normal(size=6 * n)
    Dinv, W, x = np.zeros_like(D), np.zeros_like(U), np.zeros(6 * n)
    assert block_factor(D, U, L, Dinv, W)
    block_solve(Dinv, W, U, r, x)
    assert np.allclose(x, np.linalg.solve(A, r), rtol=1e-11, atol=1e-12)
    D[0] = 0.0  # a singular pivot block is reported, not divided by
    assert not block_factor(D, U, L, Dinv, W)


def test_node_load_kernel_matches_the_numpy_laws_and_their_tangents():
    """Random states, some nodes pressed into the wall, every load on."""
    model = load_model("lab-rig", CASES["eccentric rig in mud"][1])
    model = model.model_copy(update={"bows": load_model(None).bows})
    system = build_system(model)
    dyn = Dynamics(system)
    rng = np.random.default_rng(3)
    c = float(system.contact.clearance[1])
    n_free = dyn.n_free
    q = rng.normal(scale=0.7 * c, size=n_free)
    v = rng.normal(scale=0.05, size=n_free)
    a = rng.normal(scale=5.0, size=n_free)
    drive = Drive(speed=31.4, ramp=0.5)
    t = 0.2
    f_ref, dq_ref, dv_ref, da_ref, res = dyn.forces(q, v, a, t, drive, tangent=True)
    assert res is not None and res.in_contact.any() and not res.in_contact.all()

    n = system.mesh.n_node
    full = [np.zeros(system.n_dof) for _ in range(3)]
    for f, part in zip(full, (q, v, a), strict=True):
        f[system.free] = part
    force = np.zeros((n, 6))
    dq, dv, da = (np.zeros((n, 6, 6)) for _ in range(3))
    normal, gap = np.zeros(n), np.zeros(n)
    flags = np.zeros(n, dtype=bool)
    node_loads(
        full[0], full[1], full[2], drive.rate(t), drive.angle(t), drive.accel(t),
        system.contact.active, system.contact.clearance, system.contact.radius,
        system.contact.stiffness, system.contact.damping, dyn.mu, dyn.v_reg,
        system.bow_load, system.mass_eccentricity, system.eccentricity_phase, dyn.g_perp,
        dyn.drag, True, force, dq, dv, da, normal, gap, flags,
    )
    # the NumPy path adds the static load and the drive's inertia on the free DOFs
    f_kernel = np.zeros(dyn.n_free + 1)
    np.add.at(f_kernel, dyn.node_local.ravel(), force.ravel())
    f_kernel = f_kernel[:-1] + dyn.f_static - dyn.m_rot * drive.accel(t)
    assert np.allclose(f_kernel, f_ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(f_ref)))
    valid = dyn.block_valid
    for mine, ref in ((dq, dq_ref), (dv, dv_ref), (da, da_ref)):
        assert ref is not None
        big = max(float(np.max(np.abs(ref))), 1e-30)
        assert np.allclose(mine[valid], ref[valid], rtol=1e-10, atol=1e-12 * big)
    act = dyn.active
    assert np.array_equal(flags[act], res.in_contact)
    assert np.allclose(normal[act], res.normal, rtol=1e-12, atol=1e-15)


def test_error_control_holds_the_local_error_and_takes_fewer_steps():
    """With ``solver.error_tolerance`` the step doubles while the estimated local error
    (β − 1/6) h² |Δa| stays small and halves when it does not: every accepted step is within
    the tolerance, and a smooth stretch (no contact changes) takes fewer steps."""
    over = ["numerics.elements=30", "operation.rpm=60", "solver.dt=2.5e-4"]
    fixed = simulate(load_model("lab-rig", [*over, "solver.error_tolerance=off"]), duration=0.4)
    tol = 1e-4
    ctl = simulate(load_model("lab-rig", [*over, f"solver.error_tolerance={tol}"]), duration=0.4)
    assert fixed.success and ctl.success
    assert 0 < ctl.stats["max_error_estimate"] <= tol
    assert ctl.stats["error_tolerance"] == tol
    assert ctl.stats["steps"] < 0.7 * fixed.stats["steps"]
    c = float(np.max(fixed.clearance))
    x_f = fixed.trajectory(1.0)[1]
    x_c = ctl.trajectory(1.0)[1]
    assert np.max(np.abs(x_f - x_c)) < 0.02 * c


def test_compiled_error_estimate_is_the_schemes():
    """Under error control the kernel's own estimate of the local error steers the steps as
    ``GeneralizedAlpha.error_norm`` does on the reference path: the same accepted and rejected
    steps, the same largest estimate, the same answers."""
    over = ["solver.error_tolerance=2e-5", "operation.rpm=300"]
    ref = _run(None, over, "numpy", "full")
    fast = _run(None, over, "compiled", "full")
    assert ref.success and fast.success
    assert ref.stats["rejected_steps"] > 0  # the control acted
    assert fast.stats["max_error_estimate"] == pytest.approx(
        ref.stats["max_error_estimate"], rel=1e-6
    )
    c = float(np.max(ref.clearance))
    same_path = all(fast.stats[k] == ref.stats[k] for k in ("steps", "rejected_steps"))
    if same_path:  # as here: the same steps, the same answers
        assert fast.stats["newton_iterations"] == ref.stats["newton_iterations"]
        assert np.max(np.abs(fast.u[:, :, :2] - ref.u[:, :, :2])) < 1e-10 * c
    else:
        # A step decision within round-off of its threshold may go the other way on another
        # processor (the kernels' estimates differ by ~1e-6): then the paths part, by a step
        # or two, and the answers agree within what the control allows (2e-5 of the
        # clearance per step, over a few hundred steps)
        assert abs(fast.stats["steps"] - ref.stats["steps"]) <= 0.01 * ref.stats["steps"] + 2
        assert np.max(np.abs(fast.u[:, :, :2] - ref.u[:, :, :2])) < 1e-3 * c
