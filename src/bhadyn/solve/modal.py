r"""Natural frequencies, mode shapes, whirl and critical speeds.

Non-rotating modes solve :math:`(K - \omega^2 M)\phi = 0` on the free DOFs, with ``K`` the
elastic plus geometric stiffness and, when the wall is included, the wall linearised about the
static contact state (the wall of ``numerics.static_wall``). On the rigid wall (default) each
node pressed on the wall moves only along it: its radial motion is constrained away and the
tangential motion keeps the "pendulum" stiffness :math:`F_n/r` of a section resting on the
curved wall. On the penalty wall the contact stiffness adds the normal stiffness
:math:`k\,n n^T` and the same tangential term. A
negative eigenvalue :math:`\omega^2 < 0` (buckled by axial compression) is kept and reported
with a negative frequency :math:`-\sqrt{|\omega^2|}/2\pi` and ``stable = False``.

With spin :math:`\Omega_z` (about +z, negative for the clockwise rotation of docs/model.md,
conventions) the
gyroscopic problem :math:`(\lambda^2 M + \lambda\Omega_z G + K)\phi = 0` is solved in the
basis of the lowest non-rotating modes (pseudo-modal reduction; the basis is several times
larger than the number of modes asked for) as a first-order eigenproblem. Each lateral mode is
labelled ``forward`` when its orbit turns with the string, ``backward`` otherwise. A mode's
type (lateral, axial, torsional) is the DOF group holding most of its kinetic energy.

:func:`whirl_stability` adds the damping of the free-standing rotor: the Rayleigh damping
:math:`C = \alpha M + \beta K_{el}` and, with ``damping.internal`` (βK_el then acts in the
frame turning with the string), the circulatory stiffness :math:`-\beta\Omega_z K_{el} J`;
it returns the complex eigenvalues of :math:`(\lambda^2 M + \lambda (C + \Omega_z G) + K - \beta
\Omega_z K_{el} J)\phi = 0` per speed (Jeffcott's internal-damping instability above
:math:`\omega_n (1 + c_{ext}/c_{int})`).

Critical speeds are the rotary speeds where a whirl frequency equals ``k`` times the rotation
frequency (``k`` in ``harmonics``), found by linear interpolation along the whirl branches of
the Campbell diagram over the whole range of the speeds (:mod:`bhadyn.solve.campbell`); with a
single speed the frequencies are taken as speed-independent.

From a model, on the wall, the static state comes on a mesh refined round its touchdown
points (:mod:`bhadyn.solve.touchdown`); the modes are solved there and again on the mesh one
halving coarser, and each mode's ``error`` is the relative change of its frequency between
the two (the estimate of the discretisation error left). All values SI except the ``rpm``
fields (r/min) and frequencies in Hz.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal, cast

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from bhadyn.fe import System, build_system
from bhadyn.model import DOF_PER_NODE, TX, TY, TZ, UX, UY, UZ, BHAModel
from bhadyn.solve.campbell import critical_speeds
from bhadyn.solve.statics import StaticResult, _contact_terms, solve_static
from bhadyn.solve.touchdown import TouchdownRefinement
from bhadyn.solve.wall_algebra import is_definite, tangent_map

FloatArray = NDArray[np.float64]

__all__ = ["Mode", "ModalResult", "WhirlStability", "solve_modes", "whirl_stability"]

#: Largest free-DOF count solved with a dense symmetric eigen-solver (or more than half of
#: them asked for); above it, ARPACK in shift-invert mode (about 0 where the stiffness is
#: definite): the lowest frequencies to their own round-off (a dense solve holds them to
#: ε times the largest, 7e-7 relative on the default mesh refined round its touchdown
#: points), 20 times faster at 1,500 DOFs.
DENSE_LIMIT = 300
#: |Re λ| / |λ| above which a gyroscopic mode counts as unstable.
UNSTABLE_TOL = 1e-7

#: Smallest |Im(a b̄)| / (|a|² + |b|²) of a lateral mode that gets a whirl direction (½: circle).
WHIRL_MIN_ELLIPTICITY = 1e-3

ModeType = Literal["lateral", "axial", "torsional"]


@dataclass(frozen=True)
class Mode:
    """One mode: ``frequency_hz`` < 0 flags an unstable (divergent) mode.

    ``error`` is the estimated relative discretisation error of its frequency on a mesh
    refined round the touchdown points (the relative change from the mesh one halving
    coarser there); None where the mesh was not refined (no wall contact, or a system
    passed in).
    """

    rpm: float
    frequency_hz: float
    type: ModeType
    whirl: Literal["forward", "backward"] | None
    stable: bool
    shape: NDArray[np.complex128] = field(repr=False)
    error: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "rpm": self.rpm,
            "frequency_hz": self.frequency_hz,
            "type": self.type,
            "whirl": self.whirl,
            "stable": self.stable,
            "discretisation_error": self.error,
        }


@dataclass(frozen=True)
class ModalResult:
    """Modes for each speed (Campbell data) and critical speeds (r/min).

    ``refinement`` says how the mesh was refined round the touchdown points of the static
    state (None: not refined); ``discretisation_error`` is then the largest estimated
    relative error of the frequencies (each mode's ``error``).
    """

    system: System
    modes: list[Mode]
    rpms: list[float]
    critical_speeds_rpm: list[float]
    static: StaticResult | None
    wall: bool

    @property
    def refinement(self) -> TouchdownRefinement | None:
        return None if self.static is None else self.static.refinement

    @property
    def discretisation_error(self) -> float | None:
        errors = [m.error for m in self.modes if m.error is not None]
        return max(errors) if errors else None

    def at(self, rpm: float) -> list[Mode]:
        return [m for m in self.modes if m.rpm == rpm]

    def to_dict(self) -> dict[str, Any]:
        ref = self.refinement
        return {
            "wall": self.wall,
            "rpms": self.rpms,
            "modes": [m.to_dict() for m in self.modes],
            "critical_speeds_rpm": self.critical_speeds_rpm,
            "refinement": None if ref is None else ref.to_dict(),
            "discretisation_error": self.discretisation_error,
        }


def _groups(system: System) -> dict[str, NDArray[np.bool_]]:
    local = system.free % DOF_PER_NODE
    return {
        "lateral": np.isin(local, [UX, UY, TX, TY]),
        "axial": local == UZ,
        "torsional": local == TZ,
    }


def _classify(
    system: System, Mf: Any, phi: NDArray[Any], spin: float
) -> tuple[ModeType, Literal["forward", "backward"] | None]:
    Mphi = Mf @ phi
    energy = {k: float(np.real(np.vdot(phi[g], Mphi[g]))) for k, g in _groups(system).items()}
    kind = cast(ModeType, max(energy, key=lambda k: energy[k]))
    if kind != "lateral" or spin == 0.0:
        return kind, None
    local = system.free % DOF_PER_NODE
    node = system.free // DOF_PER_NODE
    full_x = np.zeros(system.mesh.n_node, dtype=complex)
    full_y = np.zeros(system.mesh.n_node, dtype=complex)
    full_x[node[local == UX]] = phi[local == UX]
    full_y[node[local == UY]] = phi[local == UY]
    # x = Re(a e^{iωt}), y = Re(b e^{iωt}): the time average of x ẏ − y ẋ is ω Im(a conj(b))/2;
    # positive is counter-clockwise (e.g. a = 1, b = −i gives x = cos ωt, y = sin ωt).
    orbit = float(np.sum(np.imag(full_x * np.conj(full_y))))
    # A near-planar orbit (|Im(a b̄)| ≪ |a|² + |b|², e.g. across the wall) has no whirl sense;
    # a circular one has the ratio ½.
    if abs(orbit) < WHIRL_MIN_ELLIPTICITY * float(
        np.sum(np.abs(full_x) ** 2 + np.abs(full_y) ** 2)
    ):
        return kind, None
    return kind, ("forward" if np.sign(orbit) == np.sign(spin) else "backward")


def _basis(Kf: Any, Mf: Any, n: int) -> tuple[FloatArray, FloatArray]:
    """Lowest ``n`` eigenpairs of (Kf, Mf), mass-normalised."""
    size = Kf.shape[0]
    n = min(n, size)
    if size <= DENSE_LIMIT or 2 * n > size:
        w, v = sla.eigh(Kf.toarray(), Mf.toarray(), subset_by_index=[0, n - 1])
        return w, v
    # Shift-invert about 0 where Kf is definite: the lowest eigenvalues to round-off of their
    # own size (a shift of −1e-6 of the largest K/M ratio held them to 6e-6 relative on a
    # mesh refined round touchdown points).
    sigma = (
        0.0 if is_definite(Kf) else -1e-6 * float(abs(Kf.diagonal()).max() / Mf.diagonal().max())
    )
    start = np.ones(size)  # a fixed start vector: the same basis on every run
    w, v = spla.eigsh(Kf.tocsc(), k=n, M=Mf.tocsc(), sigma=sigma, which="LM", v0=start)
    order = np.argsort(w)
    return w[order], v[:, order]


def solve_modes(
    model: BHAModel | System,
    *,
    wall: bool = True,
    rpms: list[float] | None = None,
    count: int = 10,
    harmonics: tuple[int, ...] = (1,),
) -> ModalResult:
    """Modes of the string, free-standing or linearised about its static contact state.

    Parameters
    ----------
    model : a model or an assembled system
    wall : linearise about the static contact with the wall (False: free-standing)
    rpms : rotary speeds, r/min (default: the model's ``operation.rpm``)
    count : modes per speed
    harmonics : multiples of the rotation frequency for critical speeds

    Examples
    --------
    >>> from bhadyn import load_model
    >>> res = solve_modes(load_model(None, ["boundary.top=pinned"]), wall=False, rpms=[0])
    >>> round(res.modes[0].frequency_hz, 3)
    0.776
    """
    system = model if isinstance(model, System) else build_system(model, wall=wall)
    rpms = [system.model.operation.rpm] if rpms is None else [float(r) for r in rpms]
    static = None
    if system.wall and np.any(system.contact.active):
        # From a model, the static state on the rigid wall comes on a mesh refined round its
        # touchdown points: the modes are solved there, and again one halving coarser for
        # the estimate of their discretisation error.
        static = solve_static(system if isinstance(model, System) else model)
        system = static.system
    modes = _modes(system, static, rpms, count)
    if static is not None and static.coarser is not None:
        coarser = _modes(static.coarser.system, static.coarser, rpms, count)
        modes = _with_errors(modes, coarser)
    return ModalResult(
        system=system,
        modes=modes,
        rpms=rpms,
        critical_speeds_rpm=critical_speeds(modes, rpms, harmonics),
        static=static,
        wall=system.wall,
    )


def _with_errors(modes: list[Mode], coarser: list[Mode]) -> list[Mode]:
    """``modes`` with each one's relative change from the same (by order) mode at the same
    speed of ``coarser``, the modes on the mesh one halving coarser round the touchdowns."""
    out = []
    for rpm in dict.fromkeys(m.rpm for m in modes):
        here = [m for m in modes if m.rpm == rpm]
        there = [m for m in coarser if m.rpm == rpm]
        for j, m in enumerate(here):
            err = None
            if j < len(there):
                err = abs(m.frequency_hz - there[j].frequency_hz) / max(abs(m.frequency_hz), 1e-300)
            out.append(replace(m, error=err))
    return out


def _modes(
    system: System, static: StaticResult | None, rpms: list[float], count: int
) -> list[Mode]:
    """The ``count`` lowest modes at each speed of ``rpms`` (r/min) about ``static`` (None:
    solved here where the system has a wall to touch, on its own mesh)."""
    if static is None and system.wall and np.any(system.contact.active):
        static = solve_static(system)
    Kf = system.reduce(system.K)
    Mf = system.reduce(system.M)
    T = None
    if static is not None:
        if static.wall_model == "rigid":
            T, Kp = _wall_constraint(system, static)
            Kf = (T.T @ (Kf + Kp) @ T).tocsr()
        else:
            _, Kc, _, _ = _contact_terms(system, static.q, tangent=True)
            Kf = (Kf + system.reduce(Kc)).tocsr()
    Mb = Mf if T is None else (T.T @ Mf @ T).tocsr()
    n_basis = min(Kf.shape[0], max(4 * count, count + 30))
    w2, Phi = _basis(Kf, Mb, n_basis)
    if T is not None:
        Phi = np.asarray(T @ Phi)  # back to the free DOFs: Φᵀ M Φ = I still
    Gf = system.reduce(system.G)
    Gr = Phi.T @ (Gf @ Phi)

    modes: list[Mode] = []
    for rpm in rpms:
        spin = -rpm * 2 * np.pi / 60.0
        if spin == 0.0:
            for j in range(min(count, w2.size)):
                freq = np.sign(w2[j]) * np.sqrt(abs(w2[j])) / (2 * np.pi)
                shape = Phi[:, j].astype(complex)
                kind, _ = _classify(system, Mf, shape, 0.0)
                modes.append(Mode(rpm, float(freq), kind, None, bool(w2[j] >= 0), shape))
            continue
        m = w2.size
        A = np.zeros((2 * m, 2 * m))
        A[:m, m:] = np.eye(m)
        A[m:, :m] = -np.diag(w2)
        A[m:, m:] = -spin * Gr
        lam, Z = sla.eig(A)
        # Undamped gyroscopic eigenvalues come as ±λ, ±λ̄: keep one of each set — iω with
        # ω > 0 for a stable mode, the growing root (Re λ > 0, Im λ ≥ 0) for an unstable one.
        growing = lam.real > UNSTABLE_TOL * np.abs(lam)
        neutral = np.abs(lam.real) <= UNSTABLE_TOL * np.abs(lam)
        keep = (neutral & (lam.imag > 0)) | (growing & (lam.imag >= 0))
        lam, Z = lam[keep], Z[:, keep]
        order = np.argsort(np.abs(lam))
        for j in order[:count]:
            unstable = bool(growing[keep][j])
            # An unstable mode reports −|λ|/2π, as −√|ω²|/2π without spin.
            freq = -abs(lam[j]) / (2 * np.pi) if unstable else lam[j].imag / (2 * np.pi)
            shape = Phi @ Z[:m, j]
            kind, whirl = _classify(system, Mf, shape, spin)
            modes.append(Mode(rpm, float(freq), kind, whirl, not unstable, shape))
    return modes


def _wall_constraint(system: System, static: StaticResult) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    r"""The rigid wall linearised about the static state, on the free DOFs.

    A node pressed on the wall (:math:`|u_i| = c_i`) keeps only its tangential motion
    :math:`t_i = e_z \times n_i`: its ``(ux, uy)`` pair becomes one coordinate along
    :math:`t_i` (the gap constraint :math:`n_i^T \delta u_i = 0`). A node of zero clearance is
    held on the axis. Returns ``T``, shape (n_free, n_reduced), with :math:`q_f = T q_r`, and
    the constraint's curvature (the "pendulum" stiffness :math:`F_n / c_i` of a section resting
    on the curved wall, N/m) on the free DOFs.
    """
    n_free = system.free.size
    pos = np.full(system.n_dof, -1, dtype=np.int64)
    pos[system.free] = np.arange(n_free)
    con = system.contact
    ring = np.flatnonzero(static.in_contact & con.active & (con.clearance > 0.0))
    held = np.flatnonzero(con.active & (con.clearance <= 0.0))
    ix, iy = pos[DOF_PER_NODE * ring + UX], pos[DOF_PER_NODE * ring + UY]
    ok = (ix >= 0) & (iy >= 0)
    ring, ix, iy = ring[ok], ix[ok], iy[ok]
    hx, hy = pos[DOF_PER_NODE * held + UX], pos[DOF_PER_NODE * held + UY]
    r = np.hypot(static.q[DOF_PER_NODE * ring + UX], static.q[DOF_PER_NODE * ring + UY])
    nx = static.q[DOF_PER_NODE * ring + UX] / r
    ny = static.q[DOF_PER_NODE * ring + UY] / r
    T = tangent_map(n_free, ix, iy, nx, ny, held=np.r_[hx[hx >= 0], hy[hy >= 0]])
    pendulum = np.zeros(n_free)
    pendulum[ix] = pendulum[iy] = static.side_force[ring] / r
    return T, sp.diags(pendulum).tocsr()


@dataclass(frozen=True)
class WhirlStability:
    """Damped whirl eigenvalues of a free-standing rotor per speed (Jeffcott stability).

    rpms : rotary speeds, r/min (clockwise from the surface, as ``operation.rpm``)
    eigenvalues : per speed, the eigenvalues λ (1/s) of the damped linear system with
        Im λ ≥ 0 (one of each complex-conjugate pair), sorted by |Im λ| then Re λ;
        a mode grows as e^{Re λ t} and oscillates at |Im λ| rad/s
    growth_rate : per speed, the largest Re λ over all modes, 1/s (> 0: unstable)
    whirl : per speed, ``forward`` / ``backward`` sense of the least stable mode when it is
        a lateral whirl with a clear sense (forward: turning with the string), else None
    """

    rpms: list[float]
    eigenvalues: list[NDArray[np.complex128]] = field(repr=False)
    growth_rate: list[float]
    whirl: list[Literal["forward", "backward"] | None]

    @property
    def stable(self) -> list[bool]:
        return [g <= 0.0 for g in self.growth_rate]

    def to_dict(self) -> dict[str, Any]:
        return {
            "rpms": self.rpms,
            "growth_rate": self.growth_rate,
            "stable": self.stable,
            "whirl": self.whirl,
            "eigenvalues": [
                [[float(z.real), float(z.imag)] for z in lam] for lam in self.eigenvalues
            ],
        }


def whirl_stability(
    model: BHAModel | System, rpms: list[float], *, basis: int | None = 60
) -> WhirlStability:
    r"""Damped whirl eigenvalues of the free-standing string (no wall) at each rotary speed.

    Solves :math:`M\ddot q + (C + \Omega_z G)\dot q + (K - \beta\Omega_z K_{el} J) q = 0` on
    the free DOFs, with :math:`\Omega_z = -\mathrm{rpm}\,2\pi/60` (the clockwise rotation of
    docs/model.md, conventions), ``C`` the system's Rayleigh damping
    :math:`\alpha M + \beta K_{el}`, ``K`` elastic plus geometric stiffness and
    :math:`K_{el} J` the system's ``K_turned``; the circulatory term only when
    ``damping.internal`` is set. The eigenproblem is solved in first
    order form, in the basis of the lowest ``basis`` non-rotating modes (complete degenerate
    x/y pairs; None: all free DOFs, dense).

    Parameters
    ----------
    model : a model or an assembled system (a system's wall setting is ignored: no contact)
    rpms : rotary speeds, r/min
    basis : number of non-rotating modes in the reduced basis, or None for the full problem

    Examples
    --------
    >>> from bhadyn import load_model
    >>> mdl = load_model(None, {"boundary.top": "pinned", "damping.alpha": 0.0})
    >>> res = whirl_stability(mdl, [30.0, 60.0])
    >>> res.stable
    [True, False]
    """
    system = model if isinstance(model, System) else build_system(model, wall=False)
    mdl = system.model
    Kf = system.reduce(system.K)
    Mf = system.reduce(system.M)
    size = Kf.shape[0]
    if basis is None or basis + 1 >= size:
        w2, Phi = sla.eigh(Kf.toarray(), Mf.toarray())
    else:
        w2, Phi = _basis(Kf, Mf, basis + 1)
        # keep x/y pairs whole: the extra mode joins only as the twin of the last one
        twin = abs(w2[basis] - w2[basis - 1]) <= 1e-8 * abs(w2[basis])
        n = basis + 1 if twin else basis
        w2, Phi = w2[:n], Phi[:, :n]
    m = w2.size
    Cr = Phi.T @ (system.reduce(system.C) @ Phi)
    Gr = Phi.T @ (system.reduce(system.G) @ Phi)
    beta = mdl.damping.beta
    internal = mdl.damping.internal and beta > 0 and system.K_turned is not None
    Hr = Phi.T @ (system.reduce(system.K_turned) @ Phi) if internal else np.zeros((m, m))

    eigs: list[NDArray[np.complex128]] = []
    growth: list[float] = []
    whirl: list[Literal["forward", "backward"] | None] = []
    rpm_list = [float(r) for r in rpms]
    for rpm in rpm_list:
        spin = -rpm * 2 * np.pi / 60.0
        A = np.zeros((2 * m, 2 * m))
        A[:m, m:] = np.eye(m)
        A[m:, :m] = -(np.diag(w2) - beta * spin * Hr)
        A[m:, m:] = -(Cr + spin * Gr)
        lam, Z = sla.eig(A)
        j_max = int(np.argmax(lam.real))
        growth.append(float(lam.real[j_max]))
        # the least stable mode's sense: take the member of its pair with Im λ ≥ 0
        if lam.imag[j_max] < 0:
            z = np.conj(Z[:m, j_max])
        else:
            z = Z[:m, j_max]
        sense: Literal["forward", "backward"] | None = None
        if abs(lam.imag[j_max]) > 0 and spin != 0.0:
            kind, sense = _classify(system, Mf, Phi @ z, spin)
            if kind != "lateral":
                sense = None
        whirl.append(sense)
        keep = lam.imag >= 0
        lam = lam[keep]
        order = np.lexsort((lam.real, np.abs(lam.imag)))
        eigs.append(lam[order])
    return WhirlStability(rpms=rpm_list, eigenvalues=eigs, growth_rate=growth, whirl=whirl)
