"""What a report reads from a folder: the run's model, summary and result, the series drawn
from it, the reasons behind each verdict, and the record of how the results were made.

A run folder (:func:`bhadyn.studies.run_job`) holds ``model.toml`` (the resolved model, SI),
``summary.json`` and usually ``result.nc``; the trajectories are read through
:func:`bhadyn.io.load_result` and ``Solution.trajectory``, so a result that stores only the
measuring positions is enough. ``provenance.json`` (:func:`record_provenance`, written by
``--report``) keeps the command and the model as the user gave it, units and all.

Units: lengths in m unless a key ends in ``_mm``; forces in N, torques in N·m, times in s.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel

from bhadyn.analysis import TrajectoryMetrics, classify
from bhadyn.io import load_result, write_text
from bhadyn.model import (
    BHAModel,
    Mesh,
    ModelError,
    apply_overrides,
    build_mesh,
    load_model,
    parse_override,
    raw_model,
)
from bhadyn.physics import wall_contact
from bhadyn.plot import SeriesData
from bhadyn.solve import duration_of
from bhadyn.studies.job import RESULT, SUMMARY
from bhadyn.studies.plan import resolved_value
from bhadyn.studies.store import read_json
from bhadyn.version import __version__

if TYPE_CHECKING:  # pragma: no cover
    from bhadyn.solve import Solution

__all__ = [
    "PROVENANCE",
    "RunData",
    "given_rows",
    "load_run",
    "position_series",
    "read_provenance",
    "record_provenance",
    "run_length",
    "sha256_of",
    "string_series",
    "verdict_reasons",
]

#: How a folder's results were made: the command and the model as given (JSON).
PROVENANCE = "provenance.json"


def run_length(model: BHAModel, duration_s: float | None = None) -> str:
    """How long a run of ``model`` is, as text: the simulated time (s) and the revolutions
    after the ramp (the speed ramps up from rest over ``operation.ramp_time``).

    ``duration_s`` is the time the run reached (``summary.json``'s ``time_reached_s``); None
    takes what the model asks for (``solver.duration``, else ``solver.revolutions``)."""
    t = duration_of(model) if duration_s is None else float(duration_s)
    ramp, rpm = model.operation.ramp_time, model.operation.rpm
    if rpm <= 0:
        return f"{t:.4g} s simulated, the string not turning"
    turns = f"{max(t - ramp, 0.0) * rpm / 60.0:.4g}"
    noun = "revolution" if turns == "1" else "revolutions"
    return f"{t:.4g} s simulated, {turns} {noun} after a {ramp:g} s ramp"


def sha256_of(path: Path) -> str:
    """SHA-256 (hex) of a file's bytes: of ``model.toml`` it is the model's digest
    (:func:`bhadyn.studies.model_digest`)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def record_provenance(
    directory: str | Path,
    *,
    command: str,
    model: str | Path | None = None,
    overrides: Iterable[str] = (),
) -> Path:
    """Write ``provenance.json`` into ``directory``: the ``command`` that made the results,
    the model source (a file or built-in name; None: the default model), the ``--set``
    overrides and the model as given (the raw mapping with the overrides applied, units as
    written); returns its path. A model that cannot be read is recorded without ``given``."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    sets = list(overrides)
    record: dict[str, Any] = {
        "command": command,
        "model": None if model is None else str(model),
        "overrides": sets,
        "bhadyn_version": __version__,
        "written_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    try:
        raw = raw_model(model)
        record["given"] = apply_overrides(raw, dict(parse_override(s) for s in sets))
    except (ModelError, ValueError, OSError):
        record["given"] = None
    return write_text(out / PROVENANCE, json.dumps(record, indent=2, default=str) + "\n")


def read_provenance(directory: Path) -> dict[str, Any] | None:
    """The folder's ``provenance.json``, or None."""
    found = read_json(directory / PROVENANCE)
    return found if isinstance(found, dict) else None


@dataclass(frozen=True)
class RunData:
    """A run folder: its resolved model, summary (``summary.json``), model hash and, where
    ``result.nc`` is there and readable, the solution (else None and ``note`` says why)."""

    directory: Path
    model: BHAModel
    summary: dict[str, Any]
    model_hash: str
    solution: Solution | None
    note: str = ""


def load_run(directory: Path, *, solution: bool = True) -> RunData:
    """Read a run folder (``model.toml``, ``summary.json``, optionally ``result.nc``).

    Raises
    ------
    ValueError
        When ``model.toml`` or ``summary.json`` is missing or unreadable.
    """
    model_file = directory / "model.toml"
    if not model_file.is_file():
        raise ValueError(f"{directory}: no model.toml (not a run folder)")
    try:
        model = load_model(tomllib.loads(model_file.read_text()))
    except (ModelError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{model_file}: not a readable model: {exc}") from None
    summary = read_json(directory / SUMMARY)
    if not isinstance(summary, dict):
        raise ValueError(f"{directory}: no readable {SUMMARY}")
    sol, note = None, ""
    if solution and (directory / RESULT).is_file():
        try:
            sol = load_result(directory / RESULT)
        except Exception as exc:  # noqa: BLE001 - a damaged file leaves the report without it
            note = f"{RESULT} could not be read ({type(exc).__name__}: {exc})"
    elif solution:
        note = f"no {RESULT} in the folder: tables only"
    return RunData(directory, model, summary, sha256_of(model_file), sol, note)


def _contact_at(
    sol: Solution, nodes: Sequence[int], mesh_nodes: Sequence[int], mesh: Mesh
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Wall contact of the stored nodes ``nodes`` (mesh nodes ``mesh_nodes`` of ``mesh``,
    the solution's model's) over time: normal force (N) and friction torque (N·m), each
    shape (n_out, len(nodes))."""
    wb = sol.model.wellbore
    n_out = sol.t.size
    u = sol.u[:, nodes, :].reshape(-1, sol.u.shape[2])
    v = sol.v[:, nodes, :].reshape(-1, sol.v.shape[2])
    k = np.asarray(mesh_nodes)

    def per_node(values: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
        return np.broadcast_to(values, (n_out, len(nodes))).reshape(-1)

    res = wall_contact(
        u[:, 0],
        u[:, 1],
        v[:, 0],
        v[:, 1],
        v[:, 2],
        v[:, 5],
        clearance=per_node(sol.clearance[list(nodes)]),
        radius=per_node(mesh.contact_diameter[k] / 2.0),
        stiffness=per_node(wb.contact_stiffness * mesh.tributary_length[k]),
        damping=per_node(wb.contact_damping * mesh.tributary_length[k]),
        friction=wb.friction,
        v_reg=wb.friction_velocity,
        tangent=False,
    )
    shape = (n_out, len(nodes))
    return res.normal.reshape(shape), res.force[:, 3].reshape(shape)


def _stored_node(sol: Solution, s: float) -> int | None:
    """The stored node at ``s`` m from the bit, or None when the result holds none there."""
    node = int(np.argmin(np.abs(sol.s - s)))
    return node if abs(float(sol.s[node]) - s) <= 1e-6 * max(1.0, abs(s)) else None


def position_series(sol: Solution) -> list[SeriesData]:
    """x, y (m), the wall's normal force (N) and friction torque (N·m) over time at each
    measuring position of the run: the stored contact force of the node at the position, and
    the friction torque of :func:`bhadyn.physics.wall_contact` on its stored motion (which
    reproduces the stored force to the stored precision); None where the result does not
    hold that node's motion."""
    out = []
    mesh = build_mesh(sol.model)
    for s in sol.model.numerics.measuring_positions:
        t, x, y = sol.trajectory(float(s))
        force = torque = None
        node = _stored_node(sol, float(s))
        if node is not None and sol.v.ndim == 3:
            _, m = _contact_at(sol, [node], [mesh.nearest_node(float(s))], mesh)
            force, torque = np.asarray(sol.contact_force[:, node], dtype=float), m[:, 0]
        out.append(SeriesData(f"{float(s):g} m", t, x, y, force, torque))
    return out


def string_series(sol: Solution) -> SeriesData | None:
    """The whole string's wall contact over time: the sum of the normal forces (N) and of the
    friction torques (N·m, positive: against the turning) over every node; None unless the
    result holds every node of the mesh."""
    mesh = build_mesh(sol.model)
    if sol.u.ndim != 3 or sol.u.shape[1] != mesh.n_node or sol.s.shape != mesh.s.shape:
        return None
    if not np.allclose(sol.s, mesh.s):
        return None
    nodes = list(range(mesh.n_node))
    f, m = _contact_at(sol, nodes, nodes, mesh)
    return SeriesData("whole string", sol.t, None, None, f.sum(axis=1), m.sum(axis=1))


def verdict_reasons(measures: Mapping[str, Any] | None) -> list[str]:
    """The criteria behind a verdict, re-read from a position's ``measures`` (its
    :class:`bhadyn.analysis.TrajectoryMetrics` as in ``summary.json``): the criteria that
    held for the state, then for each state tried before it the first that failed."""
    if not measures:
        return []
    try:
        return list(classify(TrajectoryMetrics.from_dict(measures)).reasons)
    except (TypeError, ValueError):
        return []


def _leaves(value: Any, prefix: str = "") -> Iterable[tuple[str, Any]]:
    if isinstance(value, Mapping):
        for k, v in value.items():
            yield from _leaves(v, f"{prefix}{k}.")
    elif isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
        for i, v in enumerate(value):
            yield from _leaves(v, f"{prefix}{i}.")
    else:
        yield prefix.rstrip("."), value


def _description(path: str) -> str:
    """The model field's description at a dotted path (its SI unit, mostly), or ""."""
    cls: Any = BHAModel
    info = None
    for part in path.split("."):
        if part.lstrip("-").isdigit():
            continue
        info = getattr(cls, "model_fields", {}).get(part)
        if info is None:
            return ""
        nxt = None
        for arg in (info.annotation, *typing.get_args(info.annotation)):
            for inner in typing.get_args(arg) or (arg,):
                if isinstance(inner, type) and issubclass(inner, BaseModel):
                    nxt = inner
        cls = nxt
    return "" if info is None else str(info.description or "")


def given_rows(given: Mapping[str, Any], model: BHAModel) -> list[tuple[str, str, str, str]]:
    """One row per value the user gave: its dotted path, the value as given (units as
    written), the resolved value (SI; ``operation.rpm`` in r/min) and the field's description
    (its unit)."""
    rows = []
    for path, value in _leaves(given):
        if not path:
            continue
        resolved = resolved_value(model, path, None)
        shown = f"{resolved:.6g}" if isinstance(resolved, float) else json.dumps(resolved)
        rows.append((path, json.dumps(value, default=str), shown, _description(path)))
    return rows
