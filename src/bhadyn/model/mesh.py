"""Mesh of the string along the hole axis; DOF numbering.

Axes (docs/model.md, conventions): ``z`` along the hole axis, pointing from the bit toward the top
(so the
node coordinate ``s`` is the distance from the bit); ``x`` to the right and ``y`` up (the high
side) as seen from the surface looking downhole. (x, y, z) is right-handed, so the clockwise
rotation of the string seen from the surface is a *negative* rotation about ``z``.

DOF order per node (stated once, here)::

    0 ux   1 uy   2 uz   3 θx   4 θy   5 θz

and node ``i`` owns global DOFs ``6 i … 6 i + 5``; element ``e`` joins nodes ``e`` and ``e + 1``.
All values SI (m).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bhadyn.model.config import BHAModel
from bhadyn.model.sections import buoyed_weight, tube_area, tube_second_moment

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["DOF_PER_NODE", "UX", "UY", "UZ", "TX", "TY", "TZ", "Mesh", "build_mesh", "nearest_node"]

DOF_PER_NODE = 6
UX, UY, UZ, TX, TY, TZ = range(6)

#: Nodes closer than this fraction of the element length are merged (a measuring position
#: this close to a node uses the node).
MERGE_FRACTION = 0.05
#: An extra node this close to a node (× the string's length) is that node: positions that
#: differ by round-off make one node, not an element of zero length.
SAME_NODE = 1e-12


@dataclass(frozen=True)
class Mesh:
    """Nodes and per-element properties (SI).

    Attributes
    ----------
    s : node positions from the bit, shape (n_node,), m
    section : section index of each element, shape (n_elem,)
    outer_diameter, inner_diameter : element diameters, shape (n_elem,), m
    density, youngs_modulus, shear_modulus, poisson_ratio : element material, SI
    contact_diameter : diameter meeting the wall at each node, shape (n_node,), m
    tributary_length : length of string each node stands for, shape (n_node,), m
    measuring_nodes : node index of each measuring position, shape (n_meas,)
    area : element cross-section areas, shape (n_elem,), m²
    second_moment : element second moments of area, shape (n_elem,), m⁴
    polar_moment : element polar moments of area (= torsion constant of a tube), m⁴
    mass_per_length : ρA per element, kg/m
    buoyed_weight : g ρ A (1 − ρ_f / ρ_m) per element (the same fluid inside and outside; the
        steel, of density ρ_m, displaces the fluid), N/m
    node_mass : tributary mass of each node, shape (n_node,), kg

    The section properties are computed once, here, from the sections' diameters and
    materials (:mod:`bhadyn.model.sections`); every other room reads them from the mesh.
    """

    s: FloatArray
    section: IntArray
    outer_diameter: FloatArray
    inner_diameter: FloatArray
    density: FloatArray
    youngs_modulus: FloatArray
    shear_modulus: FloatArray
    poisson_ratio: FloatArray
    contact_diameter: FloatArray
    tributary_length: FloatArray
    measuring_positions: FloatArray
    measuring_nodes: IntArray
    area: FloatArray
    second_moment: FloatArray
    polar_moment: FloatArray
    mass_per_length: FloatArray
    buoyed_weight: FloatArray
    node_mass: FloatArray
    #: Lumped masses (a tool's internals) at the nodes, (n_node,), kg; their polar and
    #: transverse inertias, (n_node, 2), kg·m²; their buoyed weights, (n_node,), N. Not in
    #: ``node_mass`` (which is the string's own, read by the mass eccentricity).
    lumped_mass: FloatArray = field(default_factory=lambda: np.zeros(0))
    lumped_inertia: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    lumped_weight: FloatArray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_node(self) -> int:
        return int(self.s.size)

    @property
    def n_elem(self) -> int:
        return int(self.s.size - 1)

    @property
    def n_dof(self) -> int:
        return DOF_PER_NODE * self.n_node

    @property
    def length(self) -> FloatArray:
        """Element lengths, shape (n_elem,), m."""
        return np.diff(self.s)

    def nearest_node(self, s: float) -> int:
        """Index of the node nearest to ``s`` m from the bit (the lower one on a tie).

        The one place a position becomes a node: results, summaries and figures all ask here.
        """
        return nearest_node(self.s, s)

    def dof(self, node: int | IntArray, local: int) -> int | IntArray:
        """Global DOF index of a local DOF at a node."""
        index: int | IntArray = DOF_PER_NODE * np.asarray(node) + local
        return index


def nearest_node(s_nodes: FloatArray, s: float) -> int:
    """Index of the entry of the node positions ``s_nodes`` (m) nearest to ``s`` (m).

    >>> nearest_node(np.array([0.0, 0.5, 1.0]), 0.7)
    1
    """
    return int(np.argmin(np.abs(np.asarray(s_nodes) - s)))


def build_mesh(model: BHAModel, extra_nodes: Sequence[float] = ()) -> Mesh:
    """Mesh the string: section ends and measuring positions become nodes.

    The element count requested by ``numerics`` sets a target length ``h = L / n``; every
    section is cut into ``ceil(length / h)`` equal elements (a bit into one), each piece of it
    between its cuts (a stabiliser's blade edges, a lumped mass) alike; then each
    measuring position moves a node within 5 % of an element onto itself, or splits the
    element that holds it.

    Parameters
    ----------
    model : the model
    extra_nodes : positions from the bit, m, that split the element holding them (a local
        refinement, e.g. round the touchdown points of the static state); one within
        ``SAME_NODE`` of the string's length of a node is that node
    """
    total = model.length
    h = total / model.n_elements
    edges = [0.0]
    sec_of: list[int] = []
    for i, sec in enumerate(model.bha.sections):
        # A bit is one element: a short, stiff body whose face node carries the bit's gauge.
        # (Interior bit nodes at zero clearance would act as extra supports, i.e. a clamp.)
        # Blade edges and lumped masses cut a section into pieces, each meshed alike.
        start = edges[-1]
        cuts = (0.0, *sec.cuts, sec.length)
        for a, b in zip(cuts[:-1], cuts[1:], strict=False):
            n = 1 if sec.kind == "bit" else max(1, math.ceil((b - a) / h - 1e-9))
            for k in range(1, n + 1):
                edges.append(start + a + (b - a) * k / n)
                sec_of.append(i)
    s = np.asarray(edges, dtype=float)
    sec_idx = np.asarray(sec_of, dtype=np.int64)
    starts = model.bha.starts
    fixed = {0.0, total, *np.cumsum([sec.length for sec in model.bha.sections]).tolist()}
    fixed |= {st + c for st, sec in zip(starts, model.bha.sections, strict=True) for c in sec.cuts}
    for pos in model.numerics.measuring_positions:
        j = nearest_node(s, pos)
        local = np.diff(s)[min(j, s.size - 2)]
        if abs(s[j] - pos) <= MERGE_FRACTION * local:
            # Close to a node: move that node onto the position (section ends stay put).
            if not any(abs(s[j] - f) < 1e-12 for f in fixed):
                s[j] = pos
            continue
        e = int(np.searchsorted(s, pos) - 1)
        s = np.insert(s, e + 1, pos)
        sec_idx = np.insert(sec_idx, e, sec_idx[e])
    add = np.sort(np.asarray(extra_nodes, dtype=float))
    add = add[(add > 0.0) & (add < total)]
    if add.size:
        above = np.clip(np.searchsorted(s, add), 1, s.size - 1)
        apart = np.minimum(s[above] - add, add - s[above - 1]) > SAME_NODE * total
        add = add[apart]
        add = add[np.r_[True, np.diff(add) > SAME_NODE * total]] if add.size else add
        split = np.searchsorted(s, add) - 1  # the element holding each: split it
        s = np.insert(s, split + 1, add)
        sec_idx = np.insert(sec_idx, split, sec_idx[split])
    meas = np.asarray(model.numerics.measuring_positions, dtype=float)
    meas_nodes = np.asarray([nearest_node(s, p) for p in meas], dtype=np.int64)

    sections = model.bha.sections
    od = np.array([sections[k].outer_diameter for k in sec_idx])
    idd = np.array([sections[k].inner_diameter for k in sec_idx])
    mats = [model.material(sections[k]) for k in sec_idx]
    rho = np.array([sections[k].density(m) for k, m in zip(sec_idx, mats, strict=True)])
    E = np.array([m.youngs_modulus for m in mats])
    G = np.array([m.shear_modulus for m in mats])
    nu = np.array([m.poisson_ratio for m in mats])
    # A stabiliser's body meets the wall with its OD, its blades with theirs (below).
    dc_elem = np.array(
        [
            sections[k].outer_diameter
            if sections[k].kind == "stabiliser"
            else sections[k].wall_contact_diameter
            for k in sec_idx
        ]
    )
    # A node meets the wall with the contact diameter of the element above it: a section's
    # contact diameter covers its lower end and its interior nodes. (Taking the wider of the
    # two neighbours instead would turn a full-gauge bit of one element into two supports a
    # bit-length apart, i.e. an artificial clamp.) The top node takes the last element's.
    dc_node = np.empty(s.size)
    dc_node[:-1] = dc_elem
    dc_node[-1] = dc_elem[-1]
    # Every node on a stabiliser's blades, both blade edges included, meets the wall with the
    # blade OD: the blades touch where they are, whatever the mesh. A point-contact stabiliser
    # (blade_contact = "point") gives the blade OD to its blade-centre node only.
    lumped = np.zeros((s.size, 3))  # mass kg, polar and transverse inertia kg·m²
    lumped_weight = np.zeros(s.size)
    for sec, st in zip(sections, starts, strict=True):
        if (blade := sec.wall_interval) is not None:
            on = (s >= st + blade[0] - 1e-9) & (s <= st + blade[1] + 1e-9)
            dc_node[on] = np.maximum(dc_node[on], sec.wall_contact_diameter)
        if (at := sec.lumped_at) is not None:
            j = nearest_node(s, st + at)
            mass = sec.lumped_mass or 0.0
            lumped[j] += (
                mass,
                sec.lumped_polar_inertia or 0.0,
                sec.lumped_transverse_inertia or 0.0,
            )
            lumped_weight[j] += model.lumped_weight(sec)
    le = np.diff(s)
    trib = np.zeros(s.size)
    trib[:-1] += le / 2
    trib[1:] += le / 2
    area = tube_area(od, idd)
    second = tube_second_moment(od, idd)
    mass_per_length = rho * area
    m_elem = mass_per_length * le
    node_mass = np.zeros(s.size)
    node_mass[:-1] += m_elem / 2
    node_mass[1:] += m_elem / 2
    return Mesh(
        s=s,
        section=sec_idx,
        outer_diameter=od,
        inner_diameter=idd,
        density=rho,
        youngs_modulus=E,
        shear_modulus=G,
        poisson_ratio=nu,
        contact_diameter=dc_node,
        tributary_length=trib,
        measuring_positions=meas,
        measuring_nodes=meas_nodes,
        area=area,
        second_moment=second,
        polar_moment=2.0 * second,
        mass_per_length=mass_per_length,
        buoyed_weight=buoyed_weight(
            area, rho, model.fluid.density, model.gravity, np.array([m.density for m in mats])
        ),
        node_mass=node_mass,
        lumped_mass=lumped[:, 0],
        lumped_inertia=lumped[:, 1:],
        lumped_weight=lumped_weight,
    )
