"""The rank test that finds a mechanism before Newton runs (bhadyn.solve.mechanism).

A string pinned at the top with a free bit in a horizontal hole has two rigid pendulum motions
that nothing holds without the wall; in a vertical hole its tension holds them (geometric
stiffness), and in compression it buckles. The verdict is a stated tolerance on a quantity
round-off moves only in its last digits, so it is the same with the assembly's round-off
perturbation (elements in reverse order, nudged by 4 ulp), on any processor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bhadyn.fe import build_system
from bhadyn.fe.assembly import ROUNDOFF_PERTURBATION_ENV
from bhadyn.model import load_model
from bhadyn.solve import SolverError, solve_static
from bhadyn.solve.mechanism import (
    MECHANISM_RTOL,
    free_rigid_modes,
    is_mechanism,
    mechanism_stiffness,
    rigid_body_modes,
)
from conftest import LAB_EI, LAB_WEIGHT_PER_LENGTH

PINNED_FREE = {"boundary.top": "pinned", "boundary.bit": "free"}


def test_rigid_body_modes_are_the_null_space_of_the_elastic_stiffness() -> None:
    system = build_system(load_model("lab-rig"), wall=False)
    R = rigid_body_modes(system.mesh.s)
    K = system.K_elastic
    # exact zero in exact arithmetic: round-off of the 1e5 N/m diagonal leaves ~1e-17 of it
    assert np.max(np.abs(K @ R)) < 1e-12 * np.max(np.abs(K.diagonal()))
    # and the six are independent: a wrong sign in a rotation column would still be caught
    # above (θy must go with +s in ux, θx with −s in uy)
    assert np.linalg.matrix_rank(R) == 6
    bent = R.copy()
    bent[1::6, 3] *= -1.0  # θx with +s in uy: not rigid
    assert np.max(np.abs(K @ bent)) > 1e-3 * np.max(np.abs(K.diagonal()))


@pytest.mark.parametrize(
    ("top", "bit", "count"),
    [("pinned", "free", 2), ("clamped", "free", 0), ("pinned", "pinned", 0)],
)
def test_supports_leave_the_expected_rigid_motions(top: str, bit: str, count: int) -> None:
    model = load_model("lab-rig", {"boundary.top": top, "boundary.bit": bit})
    assert free_rigid_modes(build_system(model, wall=False)).shape[1] == count


@pytest.mark.parametrize("axial", ["free", "fixed"])
@pytest.mark.parametrize("perturbed", [False, True])
def test_horizontal_pinned_free_is_a_mechanism_on_any_processor(
    axial: str, perturbed: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    if perturbed:
        monkeypatch.setenv(ROUNDOFF_PERTURBATION_ENV, "1")
    else:
        monkeypatch.delenv(ROUNDOFF_PERTURBATION_ENV, raising=False)
    model = load_model("lab-rig", {**PINNED_FREE, "boundary.bit_axial": axial})
    system = build_system(model, wall=False)
    rel = mechanism_stiffness(system)
    # nothing holds the pendulum in a horizontal hole: the axial force is cos 90° = 6e-17 of
    # the weight, far below the tolerance
    assert rel.size == 2 and np.all(np.abs(rel) < 1e-3 * MECHANISM_RTOL)
    with pytest.raises(SolverError, match=r"boundary\.top = 'pinned', boundary\.bit = 'free'"):
        solve_static(model, wall=False)


@pytest.mark.parametrize("elements", [100, 400, 1000])
def test_hanging_string_is_held_by_its_tension_on_any_mesh(elements: int) -> None:
    """Vertical hole, pinned top, free bit: the pendulum is held by the tension of its weight.

    For the rotation about the top (a constant slope), the mean axial force it feels,
    ∫ N θ'² ds / ∫ θ'² ds, is the mean of the hanging tension N(s) = w s: w L / 2, a measure
    that does not depend on the mesh (the first form of this test, against the elastic
    diagonal, fell below its tolerance from about 370 elements)."""
    model = load_model(
        "lab-rig", {**PINNED_FREE, "wellbore.inclination": 0.0, "numerics.elements": elements}
    )
    system = build_system(model, wall=False)
    assert not is_mechanism(system)
    L = float(system.mesh.s[-1])
    w = float(np.mean(system.mesh.buoyed_weight))
    assert_allclose(w, LAB_WEIGHT_PER_LENGTH, rtol=1e-3)
    euler = math.pi**2 * LAB_EI / L**2
    # the two rotations (about x and y) alike; rel. 1e-9: the assembly's sums
    assert_allclose(mechanism_stiffness(system), [w * L / 2 / euler] * 2, rtol=1e-9)
    # the elastic stiffness adds nothing on these motions but round-off of its own size
    # (which grows as 12 EI / le³: 3.6e-6 of the geometric part at 1000 elements, the reason
    # the measure is taken on K_g itself): Q^T K Q is the geometric part
    Q = free_rigid_modes(system)
    K = system.reduce(system.K)
    Kg = system.reduce(system.K_geometric)
    elastic_scale = float(np.max(np.abs(system.K_elastic.diagonal())))
    assert_allclose(Q.T @ (K @ Q), Q.T @ (Kg @ Q), rtol=0, atol=1e-13 * elastic_scale)
    if elements == 100:
        res = solve_static(model, wall=False)  # stands straight down: nothing pushes it aside
        assert np.max(np.abs(res.x)) < 1e-12 and np.max(np.abs(res.y)) < 1e-12


def test_compressed_pendulum_is_reported_as_buckled_not_as_a_mechanism() -> None:
    wob = 2.0 * LAB_WEIGHT_PER_LENGTH * 2.0  # twice the string's weight: in compression
    model = load_model(
        "lab-rig", {**PINNED_FREE, "wellbore.inclination": 0.0, "operation.wob": wob}
    )
    system = build_system(model, wall=False)
    rel = mechanism_stiffness(system)
    assert np.all(rel < -MECHANISM_RTOL)  # negative beyond the tolerance: unstable, not free
    assert not is_mechanism(system)
    # with no lateral load it stands straight, an equilibrium that is not a minimum
    res = solve_static(model, wall=False)
    assert not res.stable
    assert np.max(np.abs(res.x)) < 1e-12 and np.max(np.abs(res.y)) < 1e-12


def test_perturbation_moves_the_stiffness_in_its_last_digits_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv(ROUNDOFF_PERTURBATION_ENV, raising=False)  # CI's second pass sets it
    K0 = build_system(load_model("lab-rig"), wall=False).K.toarray()
    monkeypatch.setenv(ROUNDOFF_PERTURBATION_ENV, "1")
    K1 = build_system(load_model("lab-rig"), wall=False).K.toarray()
    changed = K0 != K1
    assert np.mean(changed[K0 != 0]) > 0.5  # most entries move ...
    # ... by a few units in the last place (4 ulp nudge, plus the summation order)
    assert np.max(np.abs(K1 - K0)) <= 1e-14 * np.max(np.abs(K0))
    assert math.isfinite(float(np.sum(K1)))


@pytest.mark.parametrize("lu", ["as-is", "perturbed", "notices-the-zero-pivot"])
def test_penalty_newton_from_off_the_wall_passes_a_singular_start(
    lu: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Pinned top, free bit, horizontal hole, penalty wall, Newton started from the straight
    string: there the tangent is the singular free-string stiffness (the wall does not touch
    yet). Whether the LU notices the zero pivot depends on the processor (this one's SuperLU
    does not: pivots of 1e-16; the third case raises as another's would); either way the
    regularised step goes on to the wall, and the bit rests on the low side."""
    import scipy.sparse.linalg as spla

    from bhadyn.solve import statics

    if lu == "perturbed":
        monkeypatch.setenv(ROUNDOFF_PERTURBATION_ENV, "1")
    else:
        monkeypatch.delenv(ROUNDOFF_PERTURBATION_ENV, raising=False)
    if lu == "notices-the-zero-pivot":
        calls = []
        real_splu = spla.splu

        def strict_splu(A, *args, **kwargs):  # type: ignore[no-untyped-def]
            calls.append(1)
            if len(calls) == 1:  # the free string's stiffness, at the straight start
                raise RuntimeError("Factor is exactly singular")
            return real_splu(A, *args, **kwargs)

        monkeypatch.setattr(statics.spla, "splu", strict_splu)
    model = load_model("lab-rig", {**PINNED_FREE, "wellbore.contact_stiffness": 1e7})
    system = build_system(model)
    start = np.zeros(system.n_dof)
    res = solve_static(system, wall_model="penalty", q0=start)
    ref = solve_static(system, wall_model="penalty")
    assert res.in_contact[0]
    # the same equilibrium from either start (the potential is convex): 1e-6 of the clearance
    assert_allclose(res.y, ref.y, rtol=0, atol=1e-6 * 1.5e-3)


@pytest.mark.parametrize(("smallest", "definite"), [(1e-6, True), (1e-12, False), (-1e-12, False)])
def test_definiteness_is_decided_with_a_stated_margin(smallest: float, definite: bool) -> None:
    """A stability verdict (``is_definite``) needs the smallest eigenvalue, relative to the
    diagonal, above DEFINITE_RTOL = 1e-10: one within round-off of zero is not definite on any
    processor, whether or not an unshifted Cholesky would get through it."""
    import scipy.sparse as sp

    from bhadyn.solve.wall_algebra import DEFINITE_RTOL, is_definite

    assert 1e-12 < DEFINITE_RTOL < 1e-6
    n = 40
    rng = np.random.default_rng(3)
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    lam = np.linspace(1.0, 2.0, n)
    lam[0] = smallest
    A = (V * lam) @ V.T
    d = np.sqrt(np.abs(np.diag(A)))
    H = sp.csr_matrix(A / np.outer(d, d) * 3.0)  # unit-ish diagonal, scaled by 3
    assert is_definite(H) is definite
