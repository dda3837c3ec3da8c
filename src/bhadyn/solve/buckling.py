r"""Lateral buckling of the string in the wellbore: an eigen-analysis about its wall state.

The load parameter is the WOB: raising it by :math:`\lambda` lowers the axial force everywhere
by :math:`\lambda`, so the stiffness becomes :math:`K + K_w - \lambda K_{g1}` (``K``: elastic
plus the geometric stiffness of the static axial force; :math:`K_{g1}`: geometric stiffness
of a unit tension; :math:`K_w`: the wall, linearised). The first buckling WOB is

.. math::

    (K + K_w)\,\phi = \lambda\, K_{g1}\,\phi, \qquad
    \mathrm{WOB}_{cr} = \mathrm{WOB} + \lambda_{\min},

on the lateral DOFs [ux, uy, θx, θy] (a straight beam's axial and torsional DOFs do not
couple to them), where :math:`K_{g1}` is positive definite (the top is held on the axis): a
symmetric definite pencil, solved densely or by ARPACK in shift-invert mode about a
buckling WOB of zero (``solve/buckling_pencil.py``: the lowest loads, not those nearest the
current WOB; a mechanism is an error).

The wall at a node in contact (normal force :math:`N_i`, centre at :math:`r_i = |u_i|` from
the hole axis, :math:`r_i = c_i` on a rigid wall, normal :math:`n_i`, tangent :math:`t_i =
e_z\times n_i`): radially it holds the node, :math:`n_i\cdot u = 0` (bilateral while
:math:`N_i > 0`; so no penalty stiffness enters); tangentially its force :math:`-N_i n(u)`
turns with the contact point, :math:`\partial n/\partial u = (I - n n^T)/r`, a restoring
stiffness :math:`N_i/r_i` on :math:`t_i\cdot u` — per length :math:`w\sin\alpha/c`, the
foundation of Dawson & Paslay. docs/buckling.md derives it.

The string's first mode includes its free spans. Each *contact section* (a run of contact
nodes) gets the load of its zone (the section and its free spans, the neighbouring sections
held) and its load on the wall alone (the rest held): what the closed forms describe away
from the ends of a long section. The mode-weighted compression
:math:`-\phi^T K_g(N_{cr})\phi / \phi^T K_{g1}\phi` is the uniform compression that buckles
the same mode (the WOB itself in a horizontal hole). Closed forms at a section's weakest node:
sinusoidal :math:`F_s = 2\sqrt{EI\,w\sin\alpha/c}` (Dawson & Paslay 1984), helical
:math:`\sqrt2 F_s` (Chen, Lin & Cheatham 1990) and helical on loading :math:`(2\sqrt2 - 1)F_s`
(Wu & Juvkam-Wold 1993); the helical loads are closed forms only, not eigenvalues. Margins:
``critical − WOB`` (N, positive below the load) and the ratio ``critical / WOB``.

References: R. Dawson, P. R. Paslay, Drillpipe buckling in inclined holes, JPT 36 (1984)
1734–1738. Y.-C. Chen, Y.-H. Lin, J. B. Cheatham, Tubing and casing buckling in horizontal
wells, JPT 42 (1990) 140–141 (SPE 19176). J. Wu, H. C. Juvkam-Wold, Study of helical
buckling of pipes in horizontal wells, SPE 25503 (1993). A. Lubinski, A study of the
buckling of rotary drilling strings, API Drilling and Production Practice (1950).

All values SI (N, m, rad); mode shapes are lateral (x, y) per node, shape (n_node, 2), scaled
to a largest amplitude of 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System, build_system
from bhadyn.model import BHAModel
from bhadyn.solve.buckling_pencil import Mechanism, Pencil, build_pencil, held_nodes
from bhadyn.solve.statics import SolverError, StaticResult, contact_intervals, solve_static

FloatArray = NDArray[np.float64]

__all__ = [
    "BucklingResult",
    "SectionBuckling",
    "buckling_analysis",
    "helical_load",
    "helical_load_wu",
    "sinusoidal_load",
]

#: A free node within this fraction of the clearance from the wall does not end a contact
#: section (the discrete touchdown: a point force, then a lift-off of micrometres).
NEAR_WALL = 1e-3
#: A first buckling WOB below this fraction of π² EI_min / L² is a mechanism (zero, to
#: round-off).
MECHANISM_RTOL = 1e-6
#: The self-consistent iteration (``iterate=True``): at most so many steps, to this tolerance.
MAX_ITERATIONS = 12
ITERATION_RTOL = 1e-3
#: sin α below this counts as a vertical hole: gravity does not hold the string on the wall.
VERTICAL_SIN = 1e-9


def sinusoidal_load(EI: float, w: float, inclination: float, clearance: float) -> float | None:
    r"""Dawson–Paslay sinusoidal buckling load :math:`2\sqrt{EI w \sin\alpha / c}`, N.

    Parameters
    ----------
    EI : bending stiffness, N·m²
    w : buoyed weight per length, N/m
    inclination : hole inclination α, rad (0 vertical)
    clearance : radial clearance c, m

    Returns None where gravity does not press the string on the wall (w sin α ≤ 0).

    Examples
    --------
    >>> round(sinusoidal_load(1e6, 1e3, math.pi / 2, 0.025))
    400000
    """
    q = w * math.sin(inclination)
    if q <= VERTICAL_SIN * abs(w) or clearance <= 0:
        return None
    return 2.0 * math.sqrt(EI * q / clearance)


def helical_load(EI: float, w: float, inclination: float, clearance: float) -> float | None:
    r"""Helical load of Chen, Lin & Cheatham, :math:`\sqrt2 F_s`, N (as sinusoidal_load)."""
    fs = sinusoidal_load(EI, w, inclination, clearance)
    return None if fs is None else math.sqrt(2.0) * fs


def helical_load_wu(EI: float, w: float, inclination: float, clearance: float) -> float | None:
    r"""Helical load of Wu & Juvkam-Wold, :math:`(2\sqrt2 - 1) F_s`, N (as sinusoidal_load)."""
    fs = sinusoidal_load(EI, w, inclination, clearance)
    return None if fs is None else (2.0 * math.sqrt(2.0) - 1.0) * fs


@dataclass(frozen=True)
class SectionBuckling:
    """First lateral buckling of one contact section (SI).

    start, end : the contact interval along s from the bit, m
    zone : the section with its free spans, up to the neighbouring sections (or the ends), m
    critical_wob : the lowest buckling WOB of the zone, the neighbouring sections held, N
    compression : its mode-weighted compression, N
    shape : its mode, lateral (x, y) per node, shape (n_node, 2), largest amplitude 1
    on_wall_wob, on_wall_compression : the same for the section alone, the rest held: what
        the closed forms describe away from the ends of a long section, N (None if short)
    EI, w, clearance : at the section's weakest node, N·m², N/m, m
    sinusoidal, helical, helical_wu : closed forms there, N (None in a vertical hole)
    half_wavelength : π (EI c / (w sin α))^¼ of the sinusoidal mode, m (None: vertical)
    short : shorter than two half-wavelengths (a point contact): the closed forms, of a long
        section, do not describe it
    margin : critical_wob − current WOB, N; ratio : critical_wob / current WOB (None at 0)
    """

    start: float
    end: float
    zone: tuple[float, float]
    critical_wob: float
    compression: float
    shape: FloatArray = field(repr=False)
    on_wall_wob: float | None
    on_wall_compression: float | None
    EI: float
    w: float
    clearance: float
    sinusoidal: float | None
    helical: float | None
    helical_wu: float | None
    half_wavelength: float | None
    short: bool
    margin: float
    ratio: float | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "interval_m": [self.start, self.end],
            "zone_m": list(self.zone),
            "critical_wob_N": self.critical_wob,
            "mode_compression_N": self.compression,
            "on_wall_wob_N": self.on_wall_wob,
            "on_wall_compression_N": self.on_wall_compression,
            "EI_Nm2": self.EI,
            "buoyed_weight_N_m": self.w,
            "radial_clearance_m": self.clearance,
            "sinusoidal_N": self.sinusoidal,
            "helical_N": self.helical,
            "helical_wu_N": self.helical_wu,
            "half_wavelength_m": self.half_wavelength,
            "short": self.short,
            "margin_N": self.margin,
            "ratio": self.ratio,
        }


@dataclass(frozen=True)
class BucklingResult:
    """Lateral buckling of the string about its static state (SI).

    wob : the current WOB, N
    inclination : rad
    wall : whether the wall was part of the analysis
    critical_wob : the first (lowest) buckling WOB of the whole string, free spans
        included, N
    compression : its mode-weighted compression, N
    shape : its mode, lateral (x, y) per node, shape (n_node, 2), largest amplitude 1
    location : s of the mode's largest amplitude, m
    in_section : index into ``sections`` of the contact section holding ``location``
        (None: a free span)
    margin, ratio : critical_wob − wob (N) and critical_wob / wob (None at zero WOB)
    free_string : no node rests on the wall: the load is that of the free string on its
        supports (Euler's, or Lubinski's with the weight where the hole is not horizontal)
    sections : one entry per contact section, from the bit up
    critical_wobs : the WOB of the string's lowest modes, ascending, N
    s : node positions from the bit, m
    static : the static state it was linearised about (None without contact nodes)
    linearised_at : the WOB of that state, N (None: the current WOB)
    iterations : fixed-point steps WOB ← critical_wob taken (0: linearised at the current WOB)
    discretisation_error : estimated relative error of ``critical_wob`` on the mesh refined
        round the touchdown points (its relative change from the mesh one halving coarser
        there; None: not refined); the static state's ``refinement`` says how it was refined
    converged : whether they converged (None: not asked); note: why they stopped, if not
    above_load : the current WOB is above the first load (margin < 0): the straight or
        current state is unstable there
    """

    model_name: str
    wob: float
    inclination: float
    wall: bool
    critical_wob: float
    compression: float
    shape: FloatArray = field(repr=False)
    location: float
    in_section: int | None
    margin: float
    ratio: float | None
    free_string: bool
    sections: list[SectionBuckling]
    critical_wobs: FloatArray = field(repr=False)
    s: FloatArray = field(repr=False)
    static: StaticResult | None = field(repr=False)
    linearised_at: float | None = None
    iterations: int = 0
    converged: bool | None = None
    note: str | None = None
    discretisation_error: float | None = None

    @property
    def above_load(self) -> bool:
        return self.margin < 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with the keys of ``bhadyn buckling --json``."""
        return {
            "model": self.model_name,
            "wob_N": self.wob,
            "inclination_rad": self.inclination,
            "wall": self.wall,
            "free_string": self.free_string,
            "critical_wob_N": self.critical_wob,
            "mode_compression_N": self.compression,
            "location_m": self.location,
            "in_section": self.in_section,
            "margin_N": self.margin,
            "ratio": self.ratio,
            "above_first_load": self.above_load,
            "linearised_at_wob_N": self.wob if self.linearised_at is None else self.linearised_at,
            "iterations": self.iterations,
            "converged": self.converged,
            "note": self.note,
            "discretisation_error": self.discretisation_error,
            "refinement": None
            if self.static is None or self.static.refinement is None
            else self.static.refinement.to_dict(),
            "sections": [sec.to_dict() for sec in self.sections],
            "mode_critical_wobs_N": self.critical_wobs.tolist(),
        }


def _node_average(values: FloatArray) -> FloatArray:
    """Element values averaged onto the nodes (an end node takes its one element's)."""
    pad = np.concatenate([values[:1], values, values[-1:]])
    out: FloatArray = 0.5 * (pad[:-1] + pad[1:])
    return out


def _sections_along(
    s: FloatArray, contact: NDArray[np.bool_], near: NDArray[np.bool_]
) -> list[tuple[float, float]]:
    """Contact sections (s from, s to), m: runs of contact nodes, joined across free nodes
    that all lie within ``NEAR_WALL`` of the wall."""
    runs = contact_intervals(s, contact)
    out: list[tuple[float, float]] = []
    for a, b in runs:
        if out and np.all(near[(s > out[-1][1]) & (s < a)]):
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out


def _mechanism(system: System, crit: float) -> SolverError:
    mdl = system.model
    return SolverError(
        f"buckling: the string moves sideways at no WOB (first buckling WOB {crit:.3g} N): "
        f"a mechanism on its supports (boundary.top = {mdl.boundary.top!r}, boundary.bit = "
        f"{mdl.boundary.bit!r}{'' if system.wall else ', no wall'}); hold the top or the bit"
    )


def buckling_analysis(
    model: BHAModel | System, *, wall: bool = True, modes: int = 6, iterate: bool = False
) -> BucklingResult:
    """First lateral buckling WOB (N) of the string about its static state, and of each
    contact section.

    Parameters
    ----------
    model : a model, or an assembled system (its ``wall`` setting then applies)
    wall : linearise about the static contact with the wall (False: the free string on its
        supports, without the wall)
    modes : how many of the string's lowest modes to report in ``critical_wobs``
    iterate : re-linearise about the static state at the trial WOB, WOB ← critical_wob,
        until it is self-consistent (``MAX_ITERATIONS`` steps, to ``ITERATION_RTOL``); a
        static solve that fails there keeps the last value (``converged`` False, ``note``)

    Raises
    ------
    SolverError
        When the static state cannot be found, or the string is a mechanism on its supports.

    Examples
    --------
    >>> from bhadyn import load_model
    >>> res = buckling_analysis(load_model("field-prototype"))
    >>> len(res.sections), res.critical_wob > 1e5
    (1, True)
    """
    system = model if isinstance(model, System) else build_system(model, wall=wall)
    res = _linearised(system, modes) if isinstance(model, System) else _refined(system, modes)
    if not iterate:
        return res
    wob = system.model.operation.wob
    trial, note, converged, steps = res, None, False, 0
    for steps in range(1, MAX_ITERATIONS + 1):
        w_k = trial.critical_wob
        mdl = system.model
        at = mdl.model_copy(update={"operation": mdl.operation.model_copy(update={"wob": w_k})})
        try:
            trial = _refined(build_system(at, wall=system.wall), modes)
        except SolverError as exc:
            steps -= 1
            note = f"static solve at the trial WOB {w_k:.4g} N failed ({exc}); kept {w_k:.4g} N"
            break
        if abs(trial.critical_wob - w_k) <= ITERATION_RTOL * abs(w_k):
            converged = True
            break
    else:
        note = f"not converged in {MAX_ITERATIONS} steps"
    base = res if steps == 0 else trial
    return replace(
        _rebase(base, wob),
        linearised_at=base.wob,
        iterations=steps,
        converged=converged,
        note=note,
    )


def _rebase(res: BucklingResult, wob: float) -> BucklingResult:
    """``res`` with its margins and ratios against the current WOB ``wob``."""
    sections = [
        replace(
            sec, margin=sec.critical_wob - wob, ratio=sec.critical_wob / wob if wob > 0 else None
        )
        for sec in res.sections
    ]
    crit = res.critical_wob
    return replace(
        res,
        wob=wob,
        margin=crit - wob,
        ratio=crit / wob if wob > 0 else None,
        sections=sections,
    )


def _refined(system: System, modes: int) -> BucklingResult:
    """The analysis of ``system``'s model about its static state on a mesh refined round the
    touchdown points, with the estimate of the discretisation error left (the same analysis
    on the mesh one halving coarser there)."""
    if not (system.wall and np.any(system.contact.active)):
        return _linearised(system, modes)
    static = solve_static(system.model)
    res = _linearised(static.system, modes, static)
    if static.coarser is None:
        return res
    coarser = _linearised(static.coarser.system, modes, static.coarser)
    change = abs(res.critical_wob - coarser.critical_wob) / max(abs(res.critical_wob), 1e-300)
    return replace(res, discretisation_error=change)


def _linearised(system: System, modes: int, static: StaticResult | None = None) -> BucklingResult:
    """The analysis about the static state at the model's WOB (``static``, or solved here on
    the system's mesh)."""
    mdl, mesh = system.model, system.mesh
    n_node = mesh.n_node
    contact = np.zeros(n_node, dtype=bool)
    q = np.zeros(system.n_dof)
    normal = np.zeros(n_node)
    if system.wall and np.any(system.contact.active):
        static = solve_static(system) if static is None else static
        q = static.q
        r = np.hypot(static.x, static.y)
        # in contact: the static state's decision on its side force (above its tolerance)
        contact = static.in_contact & system.contact.active & (r > 0)
        contact &= ~held_nodes(system)
        normal = np.where(contact, static.side_force, 0.0)
    pencil = build_pencil(system, contact, q, normal)
    near = np.zeros(n_node, dtype=bool)
    if static is not None:
        near = np.hypot(static.x, static.y) >= (1.0 - NEAR_WALL) * system.contact.clearance
    intervals = _sections_along(mesh.s, contact, near)
    wob = mdl.operation.wob
    try:
        lam, phi = pencil.solve(max(1, modes), wob)
    except Mechanism:
        raise _mechanism(system, 0.0) from None
    # a load at or below zero WOB (to round-off against the string's Euler scale π² EI / L²)
    scale = math.pi**2 * float(np.min(mesh.youngs_modulus * mesh.second_moment))
    scale /= float(mesh.s[-1] - mesh.s[0]) ** 2
    if wob + lam[0] <= MECHANISM_RTOL * scale:
        raise _mechanism(system, float(wob + lam[0]))
    shape = pencil.shape(phi[:, 0], n_node)
    location = float(mesh.s[int(np.argmax(np.hypot(shape[:, 0], shape[:, 1])))])
    holding = [j for j, (a, b) in enumerate(intervals) if a <= location <= b]
    bounds = [-math.inf] + [x for iv in intervals for x in iv] + [math.inf]
    sections = [
        _section(system, pencil, contact, iv, (bounds[2 * j], bounds[2 * j + 3]))
        for j, iv in enumerate(intervals)
    ]
    return BucklingResult(
        model_name=mdl.name,
        wob=wob,
        inclination=mdl.wellbore.inclination,
        wall=system.wall,
        critical_wob=float(wob + lam[0]),
        compression=pencil.compression(phi[:, 0], float(lam[0])),
        shape=shape,
        location=location,
        in_section=holding[0] if holding else None,
        margin=float(lam[0]),
        ratio=float((wob + lam[0]) / wob) if wob > 0 else None,
        free_string=not intervals,
        sections=sections,
        critical_wobs=wob + lam,
        s=mesh.s.copy(),
        static=static,
    )


def _section(
    system: System,
    pencil: Pencil,
    contact: NDArray[np.bool_],
    span: tuple[float, float],
    neighbours: tuple[float, float],
) -> SectionBuckling:
    """One contact section ``span``: its zone's load (open up to the ``neighbours``: the end
    of the section below, the start of the one above, m) and its own load on the wall."""
    mdl, mesh = system.model, system.mesh
    wob = mdl.operation.wob
    inc = mdl.wellbore.inclination
    s = mesh.s[pencil.coord_node]
    in_zone = (s > neighbours[0]) & (s < neighbours[1])
    zone = pencil.restrict(in_zone)
    lam, phi = zone.solve(1, wob)
    crit = float(wob + lam[0])
    ei_node = _node_average(mesh.youngs_modulus * mesh.second_moment)
    w_node = _node_average(mesh.buoyed_weight)
    clearance = system.contact.clearance
    idx = np.flatnonzero(contact & (mesh.s >= span[0]) & (mesh.s <= span[1]))
    # the weakest node of the section: the least EI w / c (the lowest closed form)
    i = int(idx[np.argmin(ei_node[idx] * w_node[idx] / clearance[idx])])
    EI, w, c = float(ei_node[i]), float(w_node[i]), float(clearance[i])
    q = w * math.sin(inc)
    half = math.pi * (EI * c / q) ** 0.25 if q > VERTICAL_SIN * abs(w) else None
    short = half is None or span[1] - span[0] < 2.0 * half
    on_wall: tuple[float, float] | None = None
    if not short:
        alone = pencil.restrict((s >= span[0]) & (s <= span[1]))
        lam_w, phi_w = alone.solve(1, wob)
        on_wall = (float(wob + lam_w[0]), alone.compression(phi_w[:, 0], float(lam_w[0])))
    return SectionBuckling(
        start=span[0],
        end=span[1],
        zone=(float(s[in_zone].min()), float(s[in_zone].max())),
        critical_wob=crit,
        compression=zone.compression(phi[:, 0], float(lam[0])),
        shape=zone.shape(phi[:, 0], mesh.n_node),
        on_wall_wob=None if on_wall is None else on_wall[0],
        on_wall_compression=None if on_wall is None else on_wall[1],
        EI=EI,
        w=w,
        clearance=c,
        sinusoidal=sinusoidal_load(EI, w, inc, c),
        helical=helical_load(EI, w, inc, c),
        helical_wu=helical_load_wu(EI, w, inc, c),
        half_wavelength=half,
        short=short,
        margin=crit - wob,
        ratio=crit / wob if wob > 0 else None,
    )
