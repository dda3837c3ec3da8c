r"""On-wall answers right at the default mesh (issue 19): the mesh refined round the touchdown
points of the static state (bhadyn.solve.touchdown), the force-based decision "in contact",
and the critical speeds and figures of ``bhadyn modes``.

Closed forms (tests/test_static_wall.py): the uniform heavy ``lab-rig`` rod lands on the wall
a = (24 EI c / w)^{1/4} = 0.346 m from its pinned bit and (72 EI c / w)^{1/4} = 0.455 m from
its clamped top. Linearised about that state, the suspended spans are clamped where the rod
lies on the wall: their lowest vertical-plane frequencies are those of a pinned–clamped beam
over 0.346 m (βL = 3.9266) and a clamped–clamped one over 0.455 m (βL = 4.7300) (Blevins,
*Formulas for Natural Frequency and Mode Shape*, 1979, table 8-1). On the mesh the model
asks for (100 elements of 20 mm) they came out 6.6 % and 5.1 % low before the refinement.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

from bhadyn.cli.app import app
from bhadyn.fe import build_system
from bhadyn.model import DOF_PER_NODE, UY, build_mesh, load_model
from bhadyn.solve import buckling_analysis, solve_modes, solve_static
from bhadyn.solve.static_wall import FORCE_RTOL
from bhadyn.solve.touchdown import REFINE_LEVELS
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
#: The brief's bound on the span modes against their closed forms, at the default mesh and
#: on one twice as fine (observed at most 0.13 % at 100–400 elements).
SPAN_RTOL = 0.02


def rig(**overrides):
    return load_model("lab-rig", overrides)


def _beam_hz(beta_l: float, length: float) -> float:
    return beta_l**2 / (2 * math.pi * length**2) * math.sqrt(EI / LAB_MASS_PER_LENGTH)


_span_mode = span_mode


@pytest.fixture(scope="module", params=[None, 200], ids=["default-mesh", "twice-as-fine"])
def rig_modes(request):
    sets = {} if request.param is None else {"numerics.elements": request.param}
    return solve_modes(rig(**sets), rpms=[0], count=10)


def test_span_modes_match_the_closed_forms(rig_modes):
    bit = _span_mode(rig_modes, 0.0, A_PIN)
    top = _span_mode(rig_modes, 2.0 - A_CLAMP, 2.0)
    # against the closed forms over the analytic span lengths: observed −0.10 % and −0.08 %
    # at 100 elements, +0.12 % and +0.10 % at 200 (before: −6.6 % and −5.1 % at 100)
    assert_allclose(bit.frequency_hz, _beam_hz(3.9266, A_PIN), rtol=SPAN_RTOL)
    assert_allclose(top.frequency_hz, _beam_hz(4.7300, A_CLAMP), rtol=SPAN_RTOL)
    # the error left is stated, mode by mode and for the result (observed 0.08–0.25 %)
    for mode in (bit, top):
        assert mode.error is not None and 0.0 <= mode.error < SPAN_RTOL
    assert rig_modes.discretisation_error == max(m.error for m in rig_modes.modes)
    assert rig_modes.to_dict()["refinement"]["levels"] >= REFINE_LEVELS


def test_the_refinement_is_local(rig_modes):
    system = rig_modes.system
    ref = rig_modes.refinement
    # four passes, a fifth at 200 elements where a touchdown point left the finest elements
    assert ref is not None and REFINE_LEVELS <= ref.levels <= REFINE_LEVELS + 2
    base = build_mesh(system.model)
    # 2**4 = 16 times shorter at the touchdown points (observed 16 at 100, 32 at 200)
    assert ref.element_length * 2**REFINE_LEVELS <= ref.base_element_length * (1 + 1e-9)
    # A few tens of nodes round the four touchdown points, not a finer mesh everywhere:
    # observed 66 at 100 elements (105 nodes), 75 at 200.
    assert ref.nodes_added == system.mesh.n_node - base.n_node < 0.7 * base.n_node
    # away from the touchdown points the mesh is the one asked for
    far = np.ones(base.n_node, dtype=bool)
    for a in (A_PIN, 2.0 - A_CLAMP):
        far &= np.abs(base.s - a) > 0.1
    assert np.all(np.isin(base.s[far], system.mesh.s))
    fine = system.mesh.s
    far_fine = np.ones(fine.size, dtype=bool)
    for a in (A_PIN, 2.0 - A_CLAMP):
        far_fine &= np.abs(fine - a) > 0.1
    assert np.all(np.isin(fine[far_fine], base.s))


def test_touchdown_points_to_the_refined_element():
    for n in (100, 200):
        res = solve_static(rig(**{"numerics.elements": n}))
        ref = res.refinement
        assert ref is not None
        # exact to the element there (1.25 mm): observed 0.23 mm and 0.42 mm off at 100,
        # against 2.3 mm before
        assert abs(res.touchdown_from_bit - A_PIN) <= ref.element_length
        assert abs(res.touchdown_from_top - A_CLAMP) <= ref.element_length
        out = res.to_dict()["refinement"]
        assert out["touchdown_element_m"] == ref.element_length
        assert out["levels"] == ref.levels >= REFINE_LEVELS


def test_a_system_keeps_its_mesh():
    system = build_system(rig())
    res = solve_static(system)
    assert res.refinement is None and res.coarser is None and res.system is system
    modes = solve_modes(system, rpms=[0], count=2)
    assert modes.refinement is None and all(m.error is None for m in modes.modes)


def test_buckling_on_the_refined_mesh():
    loads = []
    for n in (100, 200):
        res = buckling_analysis(rig(**{"numerics.elements": n}))
        assert res.static is not None and res.static.refinement is not None
        assert res.discretisation_error is not None and res.discretisation_error < 0.01
        assert res.to_dict()["discretisation_error"] == res.discretisation_error
        loads.append(res.critical_wob)
    # 1e-4: observed 6.4725 N at both, estimates 2e-6 to 4e-6 (on the mesh asked for:
    # 6.4695 N and 6.4724 N, 4.5e-4 apart)
    assert_allclose(loads[0], loads[1], rtol=1e-4)


# ----- in contact: the side force, with a tolerance --------------------------------------


def _pressed_less(system, base, node: int, left: float):
    """The system with node ``node`` pushed up off the wall by its side force in ``base``
    less ``left`` N: the shape is the same, the wall now carries ``left`` there."""
    f = system.f_static.copy()
    f[DOF_PER_NODE * node + UY] += base.side_force[node] - left
    return dataclasses.replace(system, f_static=f)


def test_a_node_in_contact_carries_force_above_its_tolerance():
    system = build_system(rig())
    base = solve_static(system)
    j = int(np.flatnonzero(base.in_contact)[len(np.flatnonzero(base.in_contact)) // 2])
    scale = float(np.median(base.side_force[base.in_contact]))  # about w h on the wall
    # pressed with a thousandth of its share: still held, with that force (to 1e-6 of it)
    held = solve_static(_pressed_less(system, base, j, 1e-3 * scale))
    assert held.in_contact[j]
    assert_allclose(held.side_force[j], 1e-3 * scale, rtol=1e-6)
    # pressed with 1e-10 of it, below FORCE_RTOL: on the wall to round-off, but free, its
    # force zero (a bare "side force > 0" called it in contact)
    barely = solve_static(_pressed_less(system, base, j, 1e-10 * scale))
    r = np.hypot(barely.x[j], barely.y[j])
    assert abs(r - C) <= 1e-6 * C
    assert 1e-10 * scale < FORCE_RTOL * scale
    assert not barely.in_contact[j] and barely.side_force[j] == 0.0
    # the rest of the state is the same, and in contact means a side force, exactly
    assert np.array_equal(np.delete(barely.in_contact, j), np.delete(base.in_contact, j))
    for res in (base, held, barely):
        assert np.array_equal(res.in_contact, res.side_force > 0.0)
    # the modes about it let that node move off the wall: one coordinate more
    from bhadyn.solve.modal import _wall_constraint

    held_t, _ = _wall_constraint(system, base)
    free_t, _ = _wall_constraint(barely.system, barely)
    assert free_t.shape[1] == held_t.shape[1] + 1


# ----- bhadyn modes: critical speeds over the given speeds, and where the figures went -----


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def _crit(runner, *args):
    out = runner.invoke(app, ["modes", "--no-wall", "--json", *args])
    assert out.exit_code == 0, out.output
    return json.loads(out.stdout)["critical_speeds_rpm"]


def test_critical_speeds_from_the_campbell_diagram(runner):
    one = _crit(runner, "--rpm", "0")  # speed-independent: 60 f, observed 72.75, 235.8 …
    three = _crit(runner, "--rpm", "0", "--rpm", "300", "--rpm", "600")
    # before: none, since the branches were matched by whirl sense, which no mode has at rest
    assert three, "no critical speed found over 0–600 r/min"
    assert all(0.0 < c < 600.0 for c in three)
    expected = [c for c in one if c < 600.0]
    assert len(expected) >= 2
    # the whirl of the slender rod hardly moves with speed: the crossings interpolated
    # between 0, 300 and 600 r/min lie within 1 % of 60 f (observed 0.1 %)
    for c in expected:
        assert min(abs(c - x) for x in three) <= 0.01 * c, (c, three)
    # and a finer Campbell diagram gives the same crossings (interpolation error < 0.5 %)
    fine = _crit(runner, *[a for r in range(0, 601, 50) for a in ("--rpm", str(r))])
    for c in fine:
        assert min(abs(c - x) for x in three) <= 0.005 * c, (c, three)


def test_modes_plot_says_where_each_figure_went(runner, tmp_path):
    target = tmp_path / "shapes.png"
    out = runner.invoke(
        app, ["modes", "--no-wall", "--rpm", "0", "--rpm", "300", "--plot", str(target)]
    )
    assert out.exit_code == 0, out.output
    campbell = tmp_path / "shapes_campbell.png"
    assert target.is_file() and campbell.is_file()
    text = "".join(out.stdout.split())
    assert "".join(str(target).split()) in text and "".join(str(campbell).split()) in text
    # with --json the paths go to stderr and stdout stays JSON
    out = runner.invoke(
        app, ["modes", "--no-wall", "--json", "--rpm", "0", "--rpm", "300", "--plot", str(target)]
    )
    assert out.exit_code == 0
    json.loads(out.stdout)
    assert "".join(str(campbell).split()) in "".join(out.stderr.split())
    helptext = " ".join(runner.invoke(app, ["modes", "--help"]).stdout.split())
    assert "_campbell" in helptext


def test_the_commands_state_the_refinement(runner):
    out = runner.invoke(app, ["static", "lab-rig"])
    assert out.exit_code == 0, out.output
    text = " ".join(out.stdout.split())
    assert "refined round the touchdown points" in text and "exact to ±1.24 mm" in text
    # per length, inside the contact intervals: about w (0.23 N/m; observed 0.29 at the
    # grading of the refined elements), not the touchdown reaction over 1.24 mm (25 N/m)
    per_length = float(text.split("inside the contact intervals up to ")[1].split()[0])
    assert 0.5 * W < per_length < 2.0 * W
    out = runner.invoke(app, ["modes", "lab-rig", "--rpm", "0", "--count", "4"])
    assert out.exit_code == 0, out.output
    text = " ".join(out.stdout.split())
    assert "± est. %" in text and "discretisation error" in text
    out = runner.invoke(app, ["buckling", "lab-rig", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["refinement"]["levels"] >= REFINE_LEVELS and data["discretisation_error"] < 0.01


def test_critical_speeds_start_the_whirl_branches_at_rest():
    """At rest no mode has a whirl sense: a pair of equal frequencies starts a forward and a
    backward branch, whose crossings of the 1× line are interpolated between the speeds."""
    from bhadyn.solve.campbell import critical_speeds
    from bhadyn.solve.modal import Mode

    shape = np.zeros(1, dtype=complex)

    def mode(rpm, f, whirl):
        return Mode(rpm, f, "lateral", whirl, True, shape)

    modes = [mode(0.0, 2.0, None), mode(0.0, 2.0, None), mode(0.0, 7.0, None)]
    modes += [mode(300.0, 2.1, "forward"), mode(300.0, 1.9, "backward")]
    modes += [mode(600.0, 2.2, "forward"), mode(600.0, 1.8, "backward")]
    crit = critical_speeds(modes, [0.0, 300.0, 600.0], (1,))
    # g = f − rpm/60 is linear between 0 and 300 r/min on each branch: 2 − r/60 + r/3000 = 0
    # forward, 2 − r/60 − r/3000 = 0 backward (exact to round-off)
    assert_allclose(crit, [6000 / 51, 6000 / 49], rtol=1e-12)
    # the plane mode at 7 Hz has no partner at speed: it starts no branch
    assert len(crit) == 2


def test_the_refinement_does_not_depend_on_round_off(monkeypatch, rig_modes):
    """The assembly perturbed by round-off (elements in reverse order, nudged by 4 ulp: what
    another processor's BLAS does) gives the same contact set, the same refined mesh and the
    same frequencies: no decision sits on round-off."""
    from bhadyn.fe.assembly import ROUNDOFF_PERTURBATION_ENV

    monkeypatch.setenv(ROUNDOFF_PERTURBATION_ENV, "1")
    model = rig_modes.system.model
    perturbed = solve_modes(model, rpms=[0], count=10)
    assert perturbed.static is not None and rig_modes.static is not None
    assert np.array_equal(perturbed.system.mesh.s, rig_modes.system.mesh.s)
    assert np.array_equal(perturbed.static.in_contact, rig_modes.static.in_contact)
    assert perturbed.refinement is not None and rig_modes.refinement is not None
    assert perturbed.refinement.levels == rig_modes.refinement.levels
    # 1e-7: observed 2.3e-9 at 100 elements (the static tolerance 1e-9 carried through)
    assert_allclose(
        [m.frequency_hz for m in perturbed.modes],
        [m.frequency_hz for m in rig_modes.modes],
        rtol=1e-7,
    )
