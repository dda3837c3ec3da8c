r"""Local refinement of the mesh round the touchdown points of the static state on the wall.

On the exact rigid wall the contact is nodal: a touchdown point, where the string leaves the
wall for a free span, falls between two nodes, and the node on the wall next to it carries
the span's end reaction as if the span ended there. The touchdown point is then exact only to
that element, and the modes about the state, whose suspended spans are clamped where the
string lies on the wall, see the clamp form over the first elements on the wall: at the
default 100 elements of ``lab-rig`` (20 mm) the vertical span modes came out 5–7 % low.

:func:`refine_at_touchdowns` halves the elements round each touchdown point and solves again,
pass by pass: at each pass, every element within ``REFINE_SPAN`` elements of an element
joining a node in contact to a free one is split at its midpoint, unless it is already
``2**REFINE_LEVELS`` times shorter than the touchdown elements of the mesh asked for (or at
the floor ``MIN_ELEMENT_FRACTION`` of the string's length). It stops when every touchdown
element is that short (``REFINE_LEVELS`` passes, up to ``EXTRA_PASSES`` more where a
touchdown point moved out of the finest elements). The elements there end graded 2:1 to the
rest of the mesh, which is untouched. Each pass starts from the state of the one before. The
decision "in contact" is the state's (the side force above its tolerance,
:data:`bhadyn.solve.static_wall.FORCE_RTOL`), not a distance to the wall.

What remains is stated in :class:`TouchdownRefinement`: the length of the elements at the
touchdown points (each touchdown point is exact to one of them) and the mesh one pass
coarser, on which the modes and the buckling loads are solved again for an estimate of their
discretisation error (the change from the last pass; docs/static_wall.md compares it with
the closed forms).

All values SI (m).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System, build_system
from bhadyn.model import DOF_PER_NODE, UX, UY, build_mesh
from bhadyn.solve.static_wall import RigidWallState

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "MIN_ELEMENT_FRACTION",
    "REFINE_LEVELS",
    "REFINE_SPAN",
    "TouchdownRefinement",
    "refine_at_touchdowns",
]

#: Halvings of the elements at each touchdown point (16× shorter there: the span modes of
#: ``lab-rig`` within 0.15 % of the closed forms at 100–400 elements, docs/static_wall.md).
REFINE_LEVELS = 4
#: Elements on each side of a touchdown's element halved with it at each level.
REFINE_SPAN = 2
#: Passes beyond REFINE_LEVELS where a touchdown point moved out of the finest elements at
#: the last one (it moves by up to a few elements per pass).
EXTRA_PASSES = 2
#: No element is halved below this share of the string's length: the finest mesh the
#: interior point of the rigid wall is held to (2,000 elements, docs/static_wall.md). Below
#: it, the node just short of a touchdown point lies within ~1e-9 of the clearance of the
#: wall, beyond what the interior point's handover separates.
MIN_ELEMENT_FRACTION = 1.0 / 8000


@dataclass(frozen=True)
class TouchdownRefinement:
    """How the mesh was refined round the touchdown points, and the error left (SI).

    levels : passes of halving applied round the touchdown points
    nodes_added : nodes added to the mesh the model asks for
    element_length : the longest element at a touchdown point after refinement, m: each
        touchdown point (and each end of a contact interval) is exact to it
    base_element_length : the same on the mesh the model asks for, m
    touchdowns : s of the node on the wall at each touchdown point, from the bit, m
    shift : the largest move of a touchdown point at the last pass, m (None: the number of
        touchdown points changed)
    previous, previous_state : the system one halving coarser at the touchdown points (after
        ``REFINE_LEVELS - 1`` passes, or the pass before the last) and its equilibrium, for
        the error estimates of the modes and buckling loads
    note : why the refinement stopped short of ``REFINE_LEVELS``, if it did
    """

    levels: int
    nodes_added: int
    element_length: float
    base_element_length: float
    touchdowns: tuple[float, ...]
    shift: float | None
    previous: System = field(repr=False)
    previous_state: RigidWallState = field(repr=False)
    note: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "levels": self.levels,
            "nodes_added": self.nodes_added,
            "touchdown_element_m": self.element_length,
            "base_touchdown_element_m": self.base_element_length,
            "touchdowns_m": list(self.touchdowns),
            "last_shift_m": self.shift,
            "note": self.note,
        }


def touchdown_elements(system: System, in_contact: NDArray[np.bool_]) -> IntArray:
    """Elements joining a node in contact (``in_contact``) to a free one, both able to touch
    the wall (a contact node of positive clearance whose lateral DOFs are free)."""
    con = system.contact
    lateral_free = np.zeros(system.n_dof, dtype=bool)
    lateral_free[system.free] = True
    dof = DOF_PER_NODE * np.arange(system.mesh.n_node)
    ring = con.active & (con.clearance > 0.0) & lateral_free[dof + UX] & lateral_free[dof + UY]
    edge = ring[:-1] & ring[1:] & (in_contact[:-1] != in_contact[1:])
    return np.flatnonzero(edge).astype(np.int64)


def _touchdowns(system: System, in_contact: NDArray[np.bool_]) -> FloatArray:
    """s of the node on the wall of each touchdown element, m."""
    e = touchdown_elements(system, in_contact)
    on_wall = np.where(in_contact[e], e, e + 1)
    out: FloatArray = system.mesh.s[on_wall]
    return out


def _touchdown_length(system: System, in_contact: NDArray[np.bool_]) -> float:
    e = touchdown_elements(system, in_contact)
    return float(np.max(system.mesh.length[e])) if e.size else 0.0


def refine_at_touchdowns(
    system: System,
    state: RigidWallState,
    solve: Callable[[System, FloatArray, NDArray[np.bool_]], RigidWallState | None],
) -> tuple[System, RigidWallState, TouchdownRefinement | None]:
    """Halve the elements round the touchdown points of ``state`` and solve again with
    ``solve``, until those elements are ``2**REFINE_LEVELS`` times shorter.

    Parameters
    ----------
    system : the system on the mesh the model asks for (built from its model)
    state : its equilibrium on the rigid wall
    solve : the rigid-wall equilibrium of a system from a start (DOFs, m and rad) and the
        nodes on the wall there, None where it fails: each level starts from the coarser
        level's state, interpolated; a level that fails ends the refinement at the one
        before (``note`` says so)

    Returns
    -------
    The refined system, its equilibrium, and how it was refined (None where no node in
    contact borders a free one, or the state is not a minimum: nothing to refine).
    """
    model = system.model
    base_length = _touchdown_length(system, state.in_contact)
    if base_length == 0.0 or not state.stable:  # a saddle is no rest state to refine
        return system, state, None
    base_nodes = system.mesh.n_node
    extra: list[float] = []
    passes_done = [(system, state)]  # the state after each pass, the mesh asked for first
    shift: float | None = None
    note: str | None = None
    levels = 0
    target = base_length / 2**REFINE_LEVELS
    floor = MIN_ELEMENT_FRACTION * float(system.mesh.s[-1] - system.mesh.s[0])
    slack = 1.0 + 1e-9  # lengths that differ by round-off are equal
    for passes in range(1, REFINE_LEVELS + EXTRA_PASSES + 1):
        edges = touchdown_elements(system, state.in_contact)
        if edges.size == 0:  # the contact left the free nodes (or all of them)
            break
        marked = np.zeros(system.mesh.n_elem, dtype=bool)
        for e in edges:
            marked[max(e - REFINE_SPAN, 0) : e + REFINE_SPAN + 1] = True
        # halve what is longer than the target, never below the floor
        length = system.mesh.length
        marked &= (length > target * slack) & (length * slack >= 2.0 * floor)
        if not np.any(marked[edges]):  # every touchdown element at its target (or floor)
            break
        s = system.mesh.s
        extra += (0.5 * (s[:-1] + s[1:]))[marked].tolist()
        before = _touchdowns(system, state.in_contact)
        fine = build_system(model, wall=system.wall, mesh=build_mesh(model, extra))
        solved = solve(fine, *_start(system, state, fine))
        if solved is None:
            note = f"the solve on the mesh of pass {passes} failed: kept pass {levels}"
            break
        levels = passes
        system, state = fine, solved
        passes_done.append((system, state))
        after = _touchdowns(system, state.in_contact)
        shift = float(np.max(np.abs(after - before))) if after.size == before.size else None
    if levels == 0:
        return system, state, None
    # the comparison: after REFINE_LEVELS - 1 passes, the touchdown elements twice as long
    previous, previous_state = passes_done[min(REFINE_LEVELS - 1, levels - 1)]
    return (
        system,
        state,
        TouchdownRefinement(
            levels=levels,
            nodes_added=int(system.mesh.n_node - base_nodes),
            element_length=_touchdown_length(system, state.in_contact) or base_length,
            base_element_length=base_length,
            touchdowns=tuple(float(v) for v in _touchdowns(system, state.in_contact)),
            shift=shift,
            previous=previous,
            previous_state=previous_state,
            note=note,
        ),
    )


def _start(
    coarse: System, state: RigidWallState, fine: System
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The state of ``coarse`` carried to the refined ``fine``: every DOF interpolated
    linearly along s, and a new node on the wall where both its neighbours are."""
    s0, s1 = coarse.mesh.s, fine.mesh.s
    q0 = state.q.reshape(-1, DOF_PER_NODE)
    q = np.column_stack([np.interp(s1, s0, q0[:, d]) for d in range(DOF_PER_NODE)]).ravel()
    on = np.interp(s1, s0, state.in_contact.astype(float))
    return q, on >= 1.0  # 1 exactly between two nodes on the wall (a convex mean of ones)
