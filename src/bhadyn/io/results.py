"""Result files: a :class:`~bhadyn.solve.Solution` as an xarray Dataset / NetCDF file.

The file (``result.nc``, written with h5netcdf) holds every node's DOFs at the output times
(``u``: ux, uy, uz, θx, θy, θz with θz the total section rotation), the velocities, the wall
normal force per node, the measuring positions' x, y, radial gap, contact force and whirl angle,
and as attributes the fully resolved model (TOML), the package version, the solver settings
and the run's status. Units are CF-style ``units`` attributes. All values SI.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import interpolate_lateral
from bhadyn.model import nearest_node
from bhadyn.solve import Solution

if TYPE_CHECKING:
    import xarray as xr

FloatArray = NDArray[np.float64]

__all__ = ["interpolate_lateral", "to_dataset", "save_result", "load_result"]

DOF_NAMES = ["ux", "uy", "uz", "theta_x", "theta_y", "theta_z"]
DOF_UNITS = ["m", "m", "m", "rad", "rad", "rad"]


def to_dataset(sol: Solution) -> xr.Dataset:
    """The solution as an ``xarray.Dataset`` with coordinates, units and provenance (SI, CF-style
    ``units`` attributes)."""
    import xarray as xr

    from bhadyn.model import dump_toml
    from bhadyn.version import __version__

    model = sol.model
    meas = np.asarray(model.numerics.measuring_positions, dtype=float)
    xs, ys, gaps, fcs = [], [], [], []
    for pos in meas:
        x, y = interpolate_lateral(sol.s, sol.u, float(pos))
        xs.append(x)
        ys.append(y)
        node = nearest_node(sol.s, float(pos))
        gaps.append(np.hypot(x, y) - sol.clearance[node])
        fcs.append(sol.contact_force[:, node])
    shape = (sol.t.size, meas.size)
    x_m = np.array(xs).T.reshape(shape)
    y_m = np.array(ys).T.reshape(shape)
    ds = xr.Dataset(
        {
            "u": (
                ("time", "node", "dof"),
                sol.u,
                {"long_name": "node displacements and rotations"},
            ),
            "v": (("time", "node", "dof"), sol.v, {"long_name": "node velocities"}),
            "contact_force": (("time", "node"), sol.contact_force, {"units": "N"}),
            "clearance": (("node",), sol.clearance, {"units": "m"}),
            "x": (("time", "position"), x_m, {"units": "m", "long_name": "centre x (right)"}),
            "y": (("time", "position"), y_m, {"units": "m", "long_name": "centre y (high side)"}),
            "radial_gap": (
                ("time", "position"),
                np.array(gaps).T.reshape(shape),
                {"units": "m", "long_name": "r - clearance (positive: pressed into the wall)"},
            ),
            "position_contact_force": (
                ("time", "position"),
                np.array(fcs).T.reshape(shape),
                {"units": "N"},
            ),
            "whirl_angle": (
                ("time", "position"),
                np.unwrap(np.arctan2(y_m, x_m), axis=0),
                {"units": "rad", "long_name": "polar angle of the centre, unwrapped"},
            ),
        },
        coords={
            "time": ("time", sol.t, {"units": "s"}),
            "node": ("node", np.arange(sol.s.size)),
            "s": ("node", sol.s, {"units": "m", "long_name": "distance from the bit"}),
            "dof": ("dof", DOF_NAMES),
            "dof_units": ("dof", DOF_UNITS),
            "position": ("position", meas, {"units": "m", "long_name": "measuring position"}),
        },
        attrs={
            "title": f"bhadyn transient run of {model.name}",
            "bhadyn_version": __version__,
            "model_toml": dump_toml(model),
            "solver_settings": json.dumps(
                {k: v for k, v in sol.stats.items() if not isinstance(v, (list, dict))}
            ),
            "status": sol.status.name,
            "message": sol.message,
            "conventions": "x right, y up, seen from the surface looking downhole "
            "(docs/model.md, conventions)",
        },
    )
    return ds


def save_result(sol: Solution, path: str | Path) -> Path:
    """Write ``sol`` to NetCDF (h5netcdf engine) at ``path``; returns the path written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    to_dataset(sol).to_netcdf(path, engine="h5netcdf")
    return path


def load_result(path: str | Path) -> Solution:
    """Load a ``result.nc`` back into a :class:`~bhadyn.solve.Solution` (SI)."""
    import tomllib

    import xarray as xr

    from bhadyn.model import load_model
    from bhadyn.solve import Stats, Status

    with xr.open_dataset(Path(path), engine="h5netcdf") as ds:
        ds.load()
        model = load_model(tomllib.loads(ds.attrs["model_toml"]))
        stats = Stats.from_mapping(json.loads(ds.attrs.get("solver_settings", "{}")))
        return Solution(
            model=model,
            s=np.asarray(ds["s"].values, dtype=float),
            t=np.asarray(ds["time"].values, dtype=float),
            u=np.asarray(ds["u"].values, dtype=float),
            v=np.asarray(ds["v"].values, dtype=float),
            contact_force=np.asarray(ds["contact_force"].values, dtype=float),
            clearance=np.asarray(ds["clearance"].values, dtype=float),
            status=Status[ds.attrs["status"]],
            message=str(ds.attrs["message"]),
            stats=stats,
        )
