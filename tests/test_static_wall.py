r"""The rigid wall of the statics (bhadyn.solve.static_wall): exact touchdown at the defaults,
complementarity, cost bounds, and agreement with the penalty wall as its stiffness grows.

Closed forms (derived in tests/test_static.py): a uniform heavy beam held on the hole axis
lands on the wall at a = (24 EI c / w)^{1/4} = 0.346 m from a pinned support (reaction w a/2)
and a = (72 EI c / w)^{1/4} = 0.455 m from a clamped one (reaction 2 w a/3, moment w a²/6).
The discrete solution with nodal contact constraints lands on a node: the touchdown points are
exact to one element, and the reactions, which integrate the load, converge as the mesh is
refined. ``solve_static(model)`` refines the mesh round the touchdown points (16 times finer
there, bhadyn.solve.touchdown, tests/test_touchdown.py); a system passed in keeps its mesh.

On-wall modes: linearised about the rigid-wall state, the nodes on the wall move only along it,
so in the vertical plane the suspended span between a support and its touchdown point ends
where the string lies on the wall (zero deflection on an interval: zero slope too), i.e. it is
clamped there. Its lowest vertical-plane frequency tends to that of a pinned–clamped beam of
length a_bit (βL = 3.9266) at the pinned bit and of a clamped–clamped one (βL = 4.7300) at the
clamped top (Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979, table 8-1).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bhadyn import default_model
from bhadyn.fe import build_system
from bhadyn.model import DOF_PER_NODE, TX, TY, UX, UY, load_model
from bhadyn.solve import solve_modes, solve_static
from conftest import (
    LAB_CLEARANCE,
    LAB_EI,
    LAB_MASS_PER_LENGTH,
    LAB_WEIGHT_PER_LENGTH,
    span_mode,
)

EI, W, C = LAB_EI, LAB_WEIGHT_PER_LENGTH, LAB_CLEARANCE
A_PIN = (24 * EI * C / W) ** 0.25
A_CLAMP = (72 * EI * C / W) ** 0.25
#: Largest penetration of the wall, as a share of the clearance (the brief's 1e-9).
PENETRATION = 1e-9


def rig(**overrides):
    return load_model("lab-rig", overrides)


def _radius(res):
    return np.hypot(res.x, res.y)


def _check_complementarity(res):
    """gap ≥ 0, F_n ≥ 0, F_n × gap = 0 at every contact node."""
    act = res.system.contact.active
    c = res.clearance
    r = _radius(res)
    ring = act & (c > 0)
    assert np.all((r[ring] - c[ring]) / c[ring] <= PENETRATION)
    assert np.all(res.side_force >= 0.0)
    on = res.side_force > 0
    # Pressed nodes sit on the wall to round-off; the others carry no force.
    assert np.all(np.abs(r[on & ring] - c[on & ring]) <= PENETRATION * c[on & ring])
    assert np.all(res.side_force[~on] == 0.0)
    assert np.array_equal(on, res.in_contact)


# ----- right at the defaults -------------------------------------------------------------


@pytest.fixture(scope="module")
def default_rig():
    return solve_static(rig())


def test_the_default_wall_is_rigid(default_rig):
    assert default_rig.wall_model == "rigid"
    assert default_rig.to_dict()["wall_model"] == "rigid"


def test_touchdown_points_at_the_defaults(default_rig):
    # The touchdown lands on a node: exact to the element length there (1.24 mm refined from
    # 20 mm; observed 0.23 and 0.21 mm off, against 2.3 mm on the mesh asked for).
    assert default_rig.refinement is not None
    h = default_rig.refinement.element_length
    assert abs(default_rig.touchdown_from_bit - A_PIN) <= h
    assert abs(default_rig.touchdown_from_top - A_CLAMP) <= h
    h = float(np.max(np.diff(default_rig.s)))
    # The penalty wall at its default stiffness missed the bit's by 46 mm (issue 11).
    penalty = solve_static(rig(), wall_model="penalty")
    assert abs(penalty.touchdown_from_bit - A_PIN) > 2 * h


def test_reactions_at_the_defaults(default_rig):
    bit, top = default_rig.reactions["bit"], default_rig.reactions["top"]
    # 2e-5: observed 1.6e-6, 8.4e-7 and 1.1e-6 at the default 100 elements refined round the
    # touchdowns (4e-4 before, the touchdown node's position); the penalty wall at its
    # default stiffness was 30 % off.
    assert_allclose(bit["force_N"][1], W * A_PIN / 2, rtol=2e-5)
    assert_allclose(top["force_N"][1], 2 * W * A_CLAMP / 3, rtol=2e-5)
    assert_allclose(top["moment_Nm"][0], W * A_CLAMP**2 / 6, rtol=2e-5)
    # the wall and the supports carry the whole weight: to 1e-8 (observed 2.2e-9: the polish
    # holds the equilibrium to numerics.static_tolerance = 1e-9 at each of ~170 nodes)
    total = default_rig.side_force.sum() + bit["force_N"][1] + top["force_N"][1]
    assert_allclose(total, W * 2.0, rtol=1e-8)


def test_complementarity_at_the_defaults(default_rig):
    _check_complementarity(default_rig)
    # Away from the touchdown points the string lies on the wall with the weight per length
    # (10 elements from the touchdown, and from the 5 mm element the mesh puts at s = 1 m,
    # where the consistent load's nodal moments of unequal elements bend it between nodes).
    s = default_rig.s
    inside = (s > A_PIN + 0.2) & (s < 0.9) | (s > 1.2) & (s < 2.0 - A_CLAMP - 0.2)
    assert inside.sum() > 20
    assert_allclose(default_rig.side_force_per_length[inside], W, rtol=1e-4)


def test_mesh_convergence_of_the_reactions():
    errors, refined = [], []
    for n in (100, 400, 1600):
        model = rig(**{"numerics.elements": n})
        errors.append(abs(solve_static(build_system(model)).reactions["bit"]["force_N"][1]))
        res = solve_static(model)
        refined.append(abs(res.reactions["bit"]["force_N"][1] / (W * A_PIN / 2) - 1))
        assert res.refinement is not None
        h = res.refinement.element_length
        assert abs(res.touchdown_from_bit - A_PIN) <= h
        assert abs(res.touchdown_from_top - A_CLAMP) <= h
    errors = [abs(e / (W * A_PIN / 2) - 1) for e in errors]
    # On the mesh asked for (a system keeps its mesh): observed 4e-4, 2.5e-5, 3.4e-6, falling
    # at least fourfold per fourfold refinement (at least first order in h: the touchdown
    # lies between nodes).
    assert errors[1] < errors[0] / 4 and errors[2] < errors[1] / 4
    assert errors[2] < 1e-5
    # Refined round the touchdowns: observed 1.6e-6, 1.2e-7, 8.7e-8 (below the mesh asked for
    # at each, at 100 elements by 250 times).
    assert all(r < e for r, e in zip(refined, errors, strict=True))
    assert max(refined) < 5e-6


# ----- cost bound ------------------------------------------------------------------------


@pytest.mark.parametrize("elements", [100, 500, 1000, 2000])
def test_iterations_do_not_grow_with_the_mesh(elements):
    # Iterations of the last refinement pass, against 828 of the penalty Newton at 1,000
    # elements before. Observed (lab-rig, bowed default) at 100/500/1000/2000 elements:
    # 19/20/3/35 and 22/32/44/28, and under the round-off perturbation 19/20/4/33 and
    # 21/34/46/28: an interior point's count moves by a few with the last bits, so the bounds
    # leave room for that and still catch growth with the mesh.
    res = solve_static(rig(**{"numerics.elements": elements}))
    assert res.iterations <= 50
    _check_complementarity(res)
    bowed = solve_static(load_model(None, {"numerics.elements": elements}))
    assert bowed.iterations <= 60
    _check_complementarity(bowed)


# ----- the penalty wall tends to the rigid one ------------------------------------------


def test_penalty_wall_tends_to_the_rigid_wall():
    n = 200
    rigid = solve_static(build_system(rig(**{"numerics.elements": n})))  # the same mesh
    errors = []
    for kc in (1e6, 1e7, 1e8):
        pen = solve_static(
            rig(
                **{
                    "numerics.elements": n,
                    "numerics.static_wall": "penalty",
                    "wellbore.contact_stiffness": kc,
                }
            )
        )
        assert pen.wall_model == "penalty"
        errors.append(float(np.max(np.abs(pen.y - rigid.y))) / C)
        assert_allclose(
            pen.reactions["top"]["moment_Nm"][0], rigid.reactions["top"]["moment_Nm"][0], rtol=2e-3
        )
    # The shapes converge: penetration w/k plus the foundation's smearing of the touchdown.
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 2e-3


def test_numerics_static_wall_selects_the_penalty_wall():
    model = rig(**{"numerics.static_wall": "penalty"})
    pen = solve_static(model)
    assert pen.wall_model == "penalty"
    # Pressed into the wall by about w h / k_i (k_i = k_c h): w / k_c = 4.6 µm, where the
    # touchdown's disturbance has decayed (0.4 m = 7.7 foundation lengths: e^-7.7 = 5e-4);
    # the short element at s = 1 m adds 2e-3.
    r = _radius(pen)
    inside = (pen.s > A_PIN + 0.4) & (pen.s < 2.0 - A_CLAMP - 0.4)
    assert_allclose(r[inside] - C, W / model.wellbore.contact_stiffness, rtol=5e-3)


# ----- supports, loads, orientation -----------------------------------------------------

WOB_ABOVE_EULER = 0.69  # N: above the rig's free Euler load 0.465 N (tests/test_static.py)


@pytest.mark.parametrize("wob", [WOB_ABOVE_EULER, 3.0])
def test_wob_above_the_free_euler_load(wob):
    model = rig(**{"operation.wob": wob})
    _check_complementarity(solve_static(model))  # refined round the touchdowns
    system = build_system(model)
    res = solve_static(system)
    _check_complementarity(res)
    # Compression shortens the suspended spans: the bit reaction drops below w a/2.
    assert res.reactions["bit"]["force_N"][1] < W * A_PIN / 2
    # The same state from a start lying on the low side of the wall.
    q0 = np.zeros(system.n_dof)
    act = np.flatnonzero(system.contact.active)
    q0[DOF_PER_NODE * act + UY] = -system.contact.clearance[act]
    again = solve_static(system, q0=q0)
    assert_allclose(again.y, res.y, rtol=0, atol=1e-9 * C)
    # ... and the stiff penalty wall agrees (its foundation length is 5 mm at 1e8 N/m²).
    pen = solve_static(
        model.model_copy(
            update={
                "wellbore": model.wellbore.model_copy(update={"contact_stiffness": 1e8}),
                "numerics": model.numerics.model_copy(update={"static_wall": "penalty"}),
            }
        )
    )
    assert_allclose(pen.reactions["bit"]["force_N"][1], res.reactions["bit"]["force_N"][1], 2e-2)


def test_free_bit_is_held_by_its_full_gauge():
    """The rig's bit has zero clearance: free, it is held on the axis by the wall, which takes
    the lateral reaction of the pinned bit."""
    pinned = solve_static(rig())
    free = solve_static(rig(**{"boundary.bit": "free"}))
    _check_complementarity(free)
    assert free.x[0] == 0.0 and free.y[0] == 0.0
    assert free.touchdown_from_bit == 0.0  # the bit node itself presses on the wall
    assert_allclose(free.side_force[0], pinned.reactions["bit"]["force_N"][1], rtol=1e-9)
    assert free.contact_intervals[-1][1] == pinned.contact_intervals[-1][1]


def test_clamped_bit_lands_at_the_clamped_length():
    res = solve_static(rig(**{"boundary.bit": "clamped", "numerics.elements": 400}))
    _check_complementarity(res)
    assert abs(res.touchdown_from_bit - A_CLAMP) <= 2.0 / 400
    assert_allclose(res.reactions["bit"]["force_N"][1], 2 * W * A_CLAMP / 3, rtol=1e-3)


def test_contact_anywhere_round_the_circle():
    """Turning the lateral loads by an angle turns the solution with them (frictionless,
    round hole): the solver has no preferred side."""
    system = build_system(rig(**{"numerics.elements": 200}))
    base = solve_static(system)
    angle = 2.2  # rad: the load points up and to the left
    f = system.f_static.copy()
    for a, b in ((UX, UY), (TX, TY)):  # forces and the consistent load's moments
        fx, fy = f[a::DOF_PER_NODE].copy(), f[b::DOF_PER_NODE].copy()
        f[a::DOF_PER_NODE] = math.cos(angle) * fx - math.sin(angle) * fy
        f[b::DOF_PER_NODE] = math.sin(angle) * fx + math.cos(angle) * fy
    turned = solve_static(dataclasses.replace(system, f_static=f))
    _check_complementarity(turned)
    assert_allclose(turned.side_force, base.side_force, rtol=1e-6, atol=1e-12)
    assert_allclose(turned.x, -math.sin(angle) * base.y, rtol=0, atol=1e-9 * C)
    assert_allclose(turned.y, math.cos(angle) * base.y, rtol=0, atol=1e-9 * C)


def test_inclined_hole_rests_on_the_low_side():
    res = solve_static(rig(**{"wellbore.inclination": 0.3}))
    _check_complementarity(res)
    assert np.any(res.in_contact)
    assert np.all(res.y[res.in_contact] < 0)


@pytest.mark.parametrize("name", ["li2020-model", "field-prototype", "directional-8.5in"])
def test_built_in_models(name):
    res = solve_static(load_model(name))
    _check_complementarity(res)
    assert res.iterations <= 45  # observed 23–39


# ----- modes about the wall state -------------------------------------------------------


def _span_mode(res, s_lo, s_hi):
    """Lowest frequency (Hz) whose kinetic energy is > 90 % vertical motion in [s_lo, s_hi]."""
    return span_mode(res, s_lo, s_hi).frequency_hz


def _beam_hz(beta_l, length):
    return beta_l**2 / (2 * math.pi * length**2) * math.sqrt(EI / LAB_MASS_PER_LENGTH)


def test_on_wall_modes_tend_to_the_clamped_spans():
    errors = []
    for n in (200, 800):
        res = solve_modes(rig(**{"numerics.elements": n}), rpms=[0], count=10)
        st = res.static
        assert st is not None and st.wall_model == "rigid"
        a_bit, a_top = st.touchdown_from_bit, st.touchdown_from_top
        f_bit = _span_mode(res, 0.0, a_bit)
        f_top = _span_mode(res, 2.0 - a_top, 2.0)
        errors.append(
            (
                abs(f_bit / _beam_hz(3.9266, a_bit) - 1),
                abs(f_top / _beam_hz(4.7300, a_top) - 1),
            )
        )
    # observed 1.7 % and 1.3 % at 200 elements, 0.5 % and 0.3 % at 800 (the clamp forms over
    # the first elements on the wall)
    assert errors[1][0] < errors[0][0] and errors[1][1] < errors[0][1]
    assert max(errors[1]) < 1e-2


def test_on_wall_modes_agree_with_a_stiff_penalty_wall():
    n = 200
    rigid = solve_modes(build_system(rig(**{"numerics.elements": n})), rpms=[0], count=8)
    pen = solve_modes(
        rig(
            **{
                "numerics.elements": n,
                "numerics.static_wall": "penalty",
                "wellbore.contact_stiffness": 1e10,
            }
        ),
        rpms=[0],
        count=8,
    )
    # observed 2e-4: the penalty wall at 1e10 N/m² (foundation length 1.7 mm) is nearly rigid
    assert_allclose(
        [m.frequency_hz for m in pen.modes], [m.frequency_hz for m in rigid.modes], rtol=2e-3
    )


def test_default_model_modes_and_transient_start():
    """The modes of the default model use the rigid wall; the transient starts from the
    penalty wall's rest state (its own wall)."""
    from bhadyn.solve.transient.engine import _initial

    model = default_model()
    system = build_system(model)
    res = solve_modes(system, rpms=[0], count=4)
    assert res.static is not None and res.static.wall_model == "rigid"
    assert all(m.stable for m in res.modes)
    q, _ = _initial(system, None, None, True)
    pen = solve_static(system, wall_model="penalty")
    assert_allclose(q, pen.q[system.free], rtol=0, atol=1e-12)


# ----- above the buckling load on the wall ----------------------------------------------

#: The rig's on-wall buckling load lies between these WOBs (N): the lowest mode about the
#: wall state turns unstable between them (observed 8.0 stable, 8.3 not; Dawson–Paslay's
#: long-string estimate is 7.5 N).
WOB_BELOW_ON_WALL, WOB_ABOVE_ON_WALL = 8.0, 8.6


def test_a_state_on_the_wall_says_whether_it_is_stable(default_rig):
    from bhadyn.analysis import static_problem

    assert default_rig.stable and default_rig.to_dict()["stable"] is True
    assert static_problem(default_rig) is None
    # Above the buckling load on the wall the string flat in the vertical plane balances
    # (x ≡ 0) but is a saddle: it is returned, flagged, and reported.
    res = solve_static(rig(**{"operation.wob": 10.0}))
    _check_complementarity(res)
    assert np.any(res.in_contact) and np.all(res.x == 0.0)
    assert not res.stable and res.to_dict()["stable"] is False
    problem = static_problem(res)
    assert problem is not None and "buckling load on the wall" in problem
    assert "bhadyn buckling" in problem


def test_stability_on_the_wall_agrees_with_the_modes():
    for wob in (WOB_BELOW_ON_WALL, WOB_ABOVE_ON_WALL):
        modes = solve_modes(rig(**{"operation.wob": wob}), rpms=[0], count=2)
        assert modes.static is not None
        assert modes.static.stable == all(m.stable for m in modes.modes), wob
        assert modes.static.stable == (wob == WOB_BELOW_ON_WALL)


def test_a_large_bha_above_its_buckling_load_on_the_wall():
    res = solve_static(load_model("directional-8.5in", {"operation.wob": 7e5}))
    assert np.any(res.in_contact) and not res.stable
    assert solve_static(load_model("directional-8.5in")).stable


@pytest.mark.parametrize(
    ("name", "wob"),
    [
        ("lab-rig", 100.0),  # the rigid solve fails; off the wall Newton finds a saddle
        ("directional-8.5in", 2e6),
    ],
)
def test_no_rest_state_far_above_the_buckling_load_on_the_wall(name, wob):
    """A horizontal hole far above the buckling load on the wall: no equilibrium is found,
    and the error says why it may be so; the unstable straight string off the wall (a saddle
    under the string's weight) is not returned in its place."""
    from bhadyn.solve import SolverError

    with pytest.raises(SolverError) as info:
        solve_static(load_model(name, {"operation.wob": wob}))
    msg = str(info.value)
    assert "buckling load on the wall" in msg and "bhadyn buckling" in msg


def test_a_straight_string_above_its_buckling_load_in_a_vertical_hole_is_flagged():
    """Weight and WOB along the axis: the straight string balances off the wall and is
    returned for the caller to report (bhadyn.analysis.static_problem), marked unstable."""
    from bhadyn.analysis import static_problem

    res = solve_static(rig(**{"wellbore.inclination": 0.0, "operation.wob": 100.0}))
    assert not np.any(res.in_contact) and not res.stable
    assert "unstable" in (static_problem(res) or "")
    assert solve_static(rig(**{"wellbore.inclination": 0.0, "operation.wob": 0.1})).stable


def test_the_static_command_refuses_an_unstable_state_on_the_wall():
    from typer.testing import CliRunner

    from bhadyn.cli.app import app

    out = CliRunner().invoke(app, ["static", "lab-rig", "--set", "operation.wob=10"])
    assert out.exit_code == 1
    text = " ".join((out.stdout + (out.stderr or "")).split())
    assert "unstable" in text and "buckling load on the wall" in text
