"""Global sparse matrices, loads, axial force and constraints of a model.

Builds the :class:`System` that solvers consume: sparse ``M``, ``K`` (elastic plus the
geometric stiffness of the static axial force), ``G`` (gyroscopic, per rad/s of spin about
+z), Rayleigh ``C = α M + β K``, the static load vector (buoyed weight and WOB), the nodal
contact data and the constrained DOFs. Conventions as in :mod:`bhadyn.model.mesh`; all values SI.

Axial force ``N`` is positive in tension: at the bit ``N(0) = −WOB`` and, going up, each
element carries the buoyed weight below it along the hole, ``N(s) = −WOB + ∫₀ˢ w_b cos(i) ds``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from bhadyn.fe.elements import (
    ElementMatrices,
    distributed_load_vectors,
    element_matrices,
    shear_coefficient,
)
from bhadyn.fe.loads import bow_load
from bhadyn.model import (
    DOF_PER_NODE,
    TX,
    TY,
    TZ,
    UX,
    UY,
    UZ,
    BHAModel,
    Mesh,
    build_mesh,
    eccentricity_profile,
    tube_area,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["System", "build_system", "scatter", "axial_force", "constrained_dofs", "to_banded"]


#: Environment variable of the round-off perturbation (tests and CI's second pass only): set
#: to ``1``, the assembly takes the elements in reverse order and nudges each element's
#: matrices and load vectors by four units in the last place (2⁻⁵⁰ relative, alternately up
#: and down), which is what another processor's BLAS kernels or another summation order do to
#: a result. Every result then moves in its last digits and no outcome may change with it
#: (``scripts/roundoff_perturbation.py`` prints by how much).
ROUNDOFF_PERTURBATION_ENV = "BHADYN_PERTURB_ROUNDOFF"

#: The relative size of that nudge: 4 ulp of 1.0.
ROUNDOFF_NUDGE = 4.0 * float(np.finfo(float).eps)


def roundoff_perturbed() -> bool:
    """Whether the round-off perturbation of the assembly is on (``BHADYN_PERTURB_ROUNDOFF=1``)."""
    return os.environ.get(ROUNDOFF_PERTURBATION_ENV, "") == "1"


def _element_dofs(n_elem: int) -> IntArray:
    """Global DOFs of each element, shape (n_elem, 12)."""
    return DOF_PER_NODE * np.arange(n_elem)[:, None] + np.arange(12)[None, :]


def _in_assembly_order(elem: FloatArray) -> tuple[FloatArray, IntArray]:
    """The element arrays (n_elem, ...) and their DOFs (n_elem, 12) in the order they are summed:
    bit to top, or, under the round-off perturbation, top to bit and nudged."""
    dofs = _element_dofs(elem.shape[0])
    if not roundoff_perturbed():
        return elem, dofs
    sign = np.where(np.arange(elem.shape[0]) % 2 == 0, 1.0, -1.0)
    nudged = elem * (1.0 + ROUNDOFF_NUDGE * sign).reshape((-1,) + (1,) * (elem.ndim - 1))
    return nudged[::-1], dofs[::-1]


def scatter(elem: FloatArray, n_dof: int) -> sp.csr_matrix:
    """Assemble element matrices (n_elem, 12, 12) into a sparse (n_dof, n_dof) matrix."""
    elem, dofs = _in_assembly_order(elem)
    rows = np.broadcast_to(dofs[:, :, None], elem.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], elem.shape).ravel()
    return sp.coo_matrix((elem.ravel(), (rows, cols)), shape=(n_dof, n_dof)).tocsr()


def scatter_vector(elem: FloatArray, n_dof: int) -> FloatArray:
    """Assemble element vectors (n_elem, 12) into a global vector (n_dof,)."""
    elem, dofs = _in_assembly_order(elem)
    out = np.zeros(n_dof)
    np.add.at(out, dofs.ravel(), elem.ravel())
    return out


def to_banded(A: sp.spmatrix, lower: int, upper: int) -> FloatArray:
    """LAPACK banded storage ``ab[upper + i − j, j] = A[i, j]`` (for solve_banded)."""
    coo = A.tocoo()
    n = A.shape[0]
    ab = np.zeros((lower + upper + 1, n))
    d = coo.row - coo.col
    keep = (d <= lower) & (-d <= upper)
    if not np.all(keep):
        raise ValueError("matrix has entries outside the declared band")
    np.add.at(ab, (upper + d, coo.col), coo.data)
    return ab


def axial_force(model: BHAModel, mesh: Mesh) -> FloatArray:
    """Static axial force at element midpoints, N (tension positive), shape (n_elem,)."""
    w_axial = mesh.buoyed_weight * math.cos(model.wellbore.inclination)
    le = mesh.length
    below = np.concatenate([[0.0], np.cumsum(w_axial * le)[:-1]])
    if mesh.lumped_weight.size:  # lumped weights at the nodes below each midpoint
        cos_i = math.cos(model.wellbore.inclination)
        below = below + cos_i * np.cumsum(mesh.lumped_weight)[:-1]
    force: FloatArray = -model.operation.wob + below + w_axial * le / 2.0
    return force


def constrained_dofs(model: BHAModel, mesh: Mesh, *, modal: bool = False) -> IntArray:
    """Constrained global DOFs.

    The top is on the hole axis (ux = uy = 0), axially fixed, and its rotation θz is
    prescribed (the drive); ``clamped`` also fixes θx, θy. A ``pinned`` bit is held on the
    axis (ux = uy = 0), a ``clamped`` one also in tilt (θx = θy = 0); ``bit_axial = "fixed"``
    holds its uz and ``bit_torsion = "fixed"`` its θz. By default the bit is axially free (it
    carries the WOB).
    """
    top = mesh.n_node - 1
    b = model.boundary
    fixed = [(top, UX), (top, UY), (top, UZ), (top, TZ)]
    if b.top == "clamped":
        fixed += [(top, TX), (top, TY)]
    if b.bit in ("pinned", "clamped"):
        fixed += [(0, UX), (0, UY)]
    if b.bit == "clamped":
        fixed += [(0, TX), (0, TY)]
    if b.bit_axial == "fixed":
        fixed += [(0, UZ)]
    if b.bit_torsion == "fixed":
        fixed += [(0, TZ)]
    return np.array(sorted(DOF_PER_NODE * n + d for n, d in fixed), dtype=np.int64)


@dataclass(frozen=True)
class ContactNodes:
    """Per-node wall-contact data (SI).

    clearance : radial clearance (D_hole − d_contact)/2 at each node, shape (n_node,), m
    radius : contact radius d_contact/2, m
    stiffness : contact stiffness Kc × tributary length, N/m
    damping : contact damping × tributary length, N·s/m
    active : nodes that may touch the wall (False where the node is held on the axis)
    """

    clearance: FloatArray
    radius: FloatArray
    stiffness: FloatArray
    damping: FloatArray
    active: NDArray[np.bool_]


@dataclass(frozen=True)
class System:
    """Linear(ised) FE system of a model; matrices are sparse (n_dof, n_dof), SI.

    ``K`` includes the geometric stiffness of the static axial force ``axial_force``;
    ``K_elastic`` does not. ``G`` is per rad/s of spin about +z. ``f_static`` holds the buoyed
    weight and the WOB. ``free`` lists the unconstrained DOFs.
    """

    model: BHAModel
    mesh: Mesh
    M: sp.csr_matrix
    K: sp.csr_matrix
    K_elastic: sp.csr_matrix
    K_geometric: sp.csr_matrix
    G: sp.csr_matrix
    C: sp.csr_matrix
    f_static: FloatArray
    axial_force: FloatArray
    fixed: IntArray
    free: IntArray
    contact: ContactNodes
    wall: bool = True
    lateral_mass_per_length: FloatArray = field(default_factory=lambda: np.zeros(0))
    #: Equivalent load of the bow in the sections' frame at t = 0, (n_node, 4) on
    #: [ux, uy, θx, θy], N and N·m (zeros for a straight string).
    bow_load: FloatArray = field(default_factory=lambda: np.zeros((0, 4)))
    #: Mass × eccentricity of each node, kg·m, and the angle of the offset at t = 0, rad.
    mass_eccentricity: FloatArray = field(default_factory=lambda: np.zeros(0))
    eccentricity_phase: FloatArray = field(default_factory=lambda: np.zeros(0))
    #: K J: the elastic stiffness acting on the lateral pairs turned by 90° (J (x, y) =
    #: (−y, x) on translations and rotations); −β Ω K J is the internal damping's
    #: circulatory term in fixed axes.
    K_turned: sp.csr_matrix | None = None

    @property
    def n_dof(self) -> int:
        return self.mesh.n_dof

    @property
    def spin(self) -> float:
        """Spin about +z of the set rotary speed, rad/s (negative: clockwise from surface)."""
        return -self.model.operation.rotary_speed

    @property
    def drive_inertia(self) -> FloatArray:
        """M e: the inertial load on every DOF per unit acceleration of the drive's spin, with
        e = 1 on every node's θz (the whole string turning with the drive), shape (n_dof,),
        kg·m² per node on θz and its coupling to the other DOFs."""
        e = np.zeros(self.n_dof)
        e[TZ::DOF_PER_NODE] = 1.0
        load: FloatArray = self.M @ e
        return load

    def reduce(self, A: sp.spmatrix) -> sp.csr_matrix:
        """Restrict a global matrix to the free DOFs."""
        return A.tocsr()[self.free][:, self.free]


def _element_set(model: BHAModel, mesh: Mesh, added: FloatArray | None = None) -> ElementMatrices:
    """The element matrices of ``mesh`` (Timoshenko shear if the model asks for it), with the
    lateral added mass ``added`` per length (kg/m) when given."""
    kappa = (
        shear_coefficient(mesh.poisson_ratio, mesh.inner_diameter / mesh.outer_diameter)
        if model.numerics.timoshenko
        else None
    )
    return element_matrices(
        mesh.length,
        mesh.area,
        mesh.second_moment,
        mesh.density,
        mesh.youngs_modulus,
        mesh.shear_modulus,
        shear_coefficients=kappa,
        lateral_added_mass=added,
    )


def unit_geometric_stiffness(model: BHAModel, mesh: Mesh) -> sp.csr_matrix:
    """Geometric stiffness of a unit axial tension (1 N in every element), (n_dof, n_dof),
    1/m: ``System.K_geometric`` is this with each element scaled by its axial force."""
    return scatter(_element_set(model, mesh).geometric, mesh.n_dof).tocsr()


def build_system(model: BHAModel, *, wall: bool = True, mesh: Mesh | None = None) -> System:
    """Assemble the FE system of ``model``.

    Parameters
    ----------
    model : the validated model
    wall : include wellbore contact (False: free-standing string)
    mesh : a mesh to reuse; built from the model when None
    """
    mesh = build_mesh(model) if mesh is None else mesh
    n_dof = mesh.n_dof
    fluid = model.fluid
    a_outer = tube_area(mesh.outer_diameter, 0.0)
    a_inner = tube_area(mesh.inner_diameter, 0.0)
    added = fluid.density * (fluid.added_mass_coefficient * a_outer + a_inner)
    em = _element_set(model, mesh, added)
    N = axial_force(model, mesh)
    M = scatter(em.mass, n_dof)
    K_el = scatter(em.stiffness, n_dof)
    K_g = scatter(em.geometric * N[:, None, None], n_dof)
    G = scatter(em.gyroscopic, n_dof)
    K = (K_el + K_g).tocsr()
    # mass eccentricity: m e per node and the added polar inertia m e² on θz
    m_node = mesh.node_mass
    ecc = model.eccentricity
    e_node = eccentricity_profile(ecc, mesh.s, float(mesh.s[-1]))
    me = m_node * e_node
    if np.any(me):
        tz = DOF_PER_NODE * np.arange(mesh.n_node) + TZ
        M = (M + sp.csr_matrix((me * e_node, (tz, tz)), shape=(n_dof, n_dof))).tocsr()
    M_lumped, G_lumped = _lumped_matrices(mesh)
    M, G = (M + M_lumped).tocsr(), (G + G_lumped).tocsr()
    K_turned = (K_el @ _turn_matrix(n_dof)).tocsr()
    C = (model.damping.alpha * M + model.damping.beta * K_el).tocsr()

    inc = model.wellbore.inclination
    w = mesh.buoyed_weight
    zero = np.zeros(mesh.n_elem)
    f = scatter_vector(
        distributed_load_vectors(mesh.length, zero, -w * math.sin(inc), -w * math.cos(inc)), n_dof
    )
    if mesh.lumped_weight.size:  # lumped masses' buoyed weights at their nodes
        f[UY::DOF_PER_NODE] -= mesh.lumped_weight * math.sin(inc)
        f[UZ::DOF_PER_NODE] -= mesh.lumped_weight * math.cos(inc)
    if model.boundary.bit_axial == "free":
        f[UZ] += model.operation.wob  # the rock pushes the bit up the hole (+z)

    fixed = constrained_dofs(model, mesh)
    free = np.setdiff1d(np.arange(n_dof), fixed)

    wb = model.wellbore
    clearance = (wb.diameter - mesh.contact_diameter) / 2.0
    active = np.ones(mesh.n_node, dtype=bool)
    active[-1] = False  # the top is held on the axis
    if model.boundary.bit in ("pinned", "clamped"):
        active[0] = False
    if not wall:
        active[:] = False
    contact = ContactNodes(
        clearance=clearance,
        radius=mesh.contact_diameter / 2.0,
        stiffness=wb.contact_stiffness * mesh.tributary_length,
        damping=wb.contact_damping * mesh.tributary_length,
        active=active,
    )
    return System(
        model=model,
        mesh=mesh,
        M=M,
        K=K,
        K_elastic=K_el,
        K_geometric=K_g,
        G=G,
        C=C,
        f_static=f,
        axial_force=N,
        fixed=fixed,
        free=free,
        contact=contact,
        wall=wall,
        lateral_mass_per_length=mesh.mass_per_length + added,
        bow_load=bow_load(model.bows, mesh),
        mass_eccentricity=me,
        eccentricity_phase=ecc.phase + ecc.twist * mesh.s,
        K_turned=K_turned,
    )


def _turn_matrix(n_dof: int) -> sp.csr_matrix:
    """J: (x, y) → (−y, x) on each node's translation and rotation pairs (uz, θz → 0)."""
    n_node = n_dof // DOF_PER_NODE
    base = DOF_PER_NODE * np.arange(n_node)
    rows = np.concatenate([base + UX, base + UY, base + TX, base + TY])
    cols = np.concatenate([base + UY, base + UX, base + TY, base + TX])
    vals = np.concatenate([-np.ones(n_node), np.ones(n_node), -np.ones(n_node), np.ones(n_node)])
    return sp.csr_matrix((vals, (rows, cols)), shape=(n_dof, n_dof))


def _lumped_matrices(mesh: Mesh) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Mass and gyroscopic (per rad/s of spin about +z) matrices of the lumped masses.

    A lumped mass m adds m on ux, uy, uz; its transverse inertia I_d on θx, θy and its polar
    inertia I_p on θz; the gyroscopic term of a spinning point inertia is I_p on (θx, θy) and
    −I_p on (θy, θx), the element's ∫ ρ I_p (N_θx^T N_θy − N_θy^T N_θx) dz for a point.
    Both are node-diagonal (inside the 6×6 node blocks the compiled step reads).
    """
    n_dof = mesh.n_dof
    if not mesh.lumped_mass.size:
        zero = sp.csr_matrix((n_dof, n_dof))
        return zero, zero
    base = DOF_PER_NODE * np.arange(mesh.n_node)
    m, ip, it = mesh.lumped_mass, mesh.lumped_inertia[:, 0], mesh.lumped_inertia[:, 1]
    rows = np.concatenate([base + UX, base + UY, base + UZ, base + TX, base + TY, base + TZ])
    vals = np.concatenate([m, m, m, it, it, ip])
    M = sp.csr_matrix((vals, (rows, rows)), shape=(n_dof, n_dof))
    G = sp.csr_matrix(
        (
            np.concatenate([ip, -ip]),
            (np.concatenate([base + TX, base + TY]), np.concatenate([base + TY, base + TX])),
        ),
        shape=(n_dof, n_dof),
    )
    return M, G
