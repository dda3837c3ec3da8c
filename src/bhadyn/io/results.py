"""Result files: a :class:`~bhadyn.solve.Solution` as an xarray Dataset / NetCDF file.

The file (``result.nc``, written with h5netcdf, compressed with shuffle + zlib and
checksummed) holds the node DOFs at the output times (``u``: ux, uy, uz, θx, θy, θz), the
velocities ``v``, the wall normal force per node, the measuring positions' x, y, radial gap,
contact force and whirl angle, and as attributes the fully resolved model (TOML), the package
version, the solver settings and the run's status. Units are CF-style ``units`` attributes.
All values SI.

Which nodes and how precisely is the model's ``output`` section (:class:`bhadyn.model.Output`):
by default the nodes the measuring positions are read from; ``u``, the wall force and the
times always in float64 (what the summary, ``bhadyn classify`` and the figures read, so that
they agree with the run to the last digit), the velocities and the measuring positions'
series in float32 unless ``output.precision = "double"``. ``node`` numbers the stored nodes
in the run's mesh. Files of older versions (every node, uncompressed float64) load as before.

:func:`save_result` writes a :class:`~bhadyn.solve.Solution` held in memory;
:func:`save_record` writes the :class:`~bhadyn.solve.RunRecord` of a run that streamed its
node fields (:func:`bhadyn.solve.record_run` with :func:`stream_layout`), copying them from
the stream a block at a time: the same file either way.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import interpolate_lateral
from bhadyn.model import BHAModel, build_mesh, nearest_node
from bhadyn.solve import NodeStream, Recorded, RunRecord, Solution, Track, stream_dtype

if TYPE_CHECKING:
    import xarray as xr

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "RESULT_FORMAT",
    "ResultFileError",
    "interpolate_lateral",
    "load_result",
    "position_is_stored",
    "save_record",
    "save_result",
    "stored_nodes",
    "stream_layout",
    "to_dataset",
]

DOF_NAMES = ["ux", "uy", "uz", "theta_x", "theta_y", "theta_z"]
DOF_UNITS = ["m", "m", "m", "rad", "rad", "rad"]
#: The version of the file layout written here (attribute ``bhadyn_result_format``); files
#: without it are the first layout: every node, float64, θz total.
RESULT_FORMAT = 2
#: Compression of every stored array: byte shuffle, zlib level 4, Fletcher-32 checksums (a
#: damaged chunk fails to read instead of giving wrong numbers).
COMPRESSION: dict[str, Any] = {"zlib": True, "complevel": 4, "shuffle": True, "fletcher32": True}
#: Variables and attributes every result file has.
REQUIRED = ("u", "v", "contact_force", "clearance", "s", "time")


class ResultFileError(ValueError):
    """A file that is not a readable bhadyn result: the message names it and says why."""


def _element(s_nodes: FloatArray, s: float) -> int:
    """The element that :func:`interpolate_lateral` reads ``s`` (m) from."""
    return int(np.clip(np.searchsorted(s_nodes, s, side="right") - 1, 0, s_nodes.size - 2))


def stored_nodes(model: BHAModel, s_nodes: FloatArray) -> IntArray:
    """The mesh nodes (indices into ``s_nodes``, m) that ``model.output.nodes`` keeps: both
    nodes of each measuring position's element, plus every node (``"all"``) or every k-th node
    and the top (an integer k).

    >>> from bhadyn.model import default_model
    >>> m = default_model()
    >>> stored_nodes(m, build_mesh(m).s).size
    8
    """
    n = s_nodes.size
    choice = model.output.nodes
    if choice == "all" or n < 2:
        return np.arange(n, dtype=np.int64)
    keep: set[int] = set()
    for p in model.numerics.measuring_positions:
        e = _element(s_nodes, float(p))
        keep.update((e, e + 1, nearest_node(s_nodes, float(p))))
    if isinstance(choice, int):
        keep.update(range(0, n, choice))
        keep.add(n - 1)
    return np.asarray(sorted(keep), dtype=np.int64)


def position_is_stored(sol: Solution, s: float) -> bool:
    """Whether the nodes of ``sol`` (as loaded, perhaps a subset of the mesh) give the centre
    at ``s`` m from the bit exactly: ``s`` is a stored node, or the element that holds it is
    stored whole."""
    full = build_mesh(sol.model).s
    if sol.s.size == full.size:
        return True
    tol = 1e-12 * max(1.0, float(full[-1]))

    def stored(x: float) -> bool:
        return bool(np.any(np.abs(sol.s - x) <= tol))

    e = _element(full, s)
    return stored(s) or (stored(full[e]) and stored(full[e + 1]))


def _node_fields(sol: Solution) -> tuple[FloatArray, FloatArray, FloatArray]:
    """u, v (n_t, n_node, 6) and the contact force (n_t, n_node), empty runs included."""
    n_t, n_node = sol.t.size, sol.s.size
    u = np.asarray(sol.u, dtype=float).reshape(n_t, n_node, 6)
    v = np.asarray(sol.v, dtype=float).reshape(n_t, n_node, 6)
    fc = np.asarray(sol.contact_force, dtype=float).reshape(n_t, n_node)
    return u, v, fc


def to_dataset(sol: Solution) -> xr.Dataset:
    """The solution as an ``xarray.Dataset`` with coordinates, units and provenance (SI,
    CF-style ``units`` attributes), storing the nodes and precision of ``sol.model.output``."""
    u, v, fc = _node_fields(sol)
    tracks = []
    for pos in sol.model.numerics.measuring_positions:
        x, y = interpolate_lateral(sol.s, u, float(pos))
        node = nearest_node(sol.s, float(pos))
        tracks.append(Track(sol.t, x, y, fc[:, node], float(sol.clearance[node])))
    keep = stored_nodes(sol.model, sol.s)
    return _dataset(sol, tracks, keep, (u[:, keep], v[:, keep], fc[:, keep]))


def _velocity_type(model: BHAModel) -> type[np.floating[Any]]:
    """The floating type of the velocities and the measuring positions' series in a file."""
    return np.float64 if model.output.precision == "double" else np.float32


def stream_layout(model: BHAModel) -> tuple[IntArray, type[np.floating[Any]]]:
    """What a streamed run of ``model`` sends to its node stream for :func:`save_record`: the
    mesh nodes that ``result.nc`` keeps (:func:`stored_nodes`) and the floating type of
    their velocities in it."""
    return stored_nodes(model, build_mesh(model).s), _velocity_type(model)


#: (name, dimensions, attributes) of the node fields, in the order of the file.
_NODE_FIELDS: tuple[tuple[str, tuple[str, ...], dict[str, str]], ...] = (
    (
        "u",
        ("time", "node", "dof"),
        {"long_name": "node displacements and rotations (θz total: drive and twist)"},
    ),
    ("v", ("time", "node", "dof"), {"long_name": "node velocities"}),
    ("contact_force", ("time", "node"), {"units": "N"}),
)


def _dataset(
    sol: Recorded,
    tracks: list[Track],
    keep: IntArray,
    node_fields: tuple[FloatArray, FloatArray, FloatArray] | None,
) -> xr.Dataset:
    """The dataset of a run: the measuring positions' series from ``tracks`` (one per
    position), the nodes ``keep`` of the mesh ``sol.s``, and their fields (u, v, wall force;
    left out when None, to be appended by :func:`_append_node_fields`)."""
    import xarray as xr

    from bhadyn.model import dump_toml
    from bhadyn.version import __version__

    model = sol.model
    meas = np.asarray(model.numerics.measuring_positions, dtype=float)
    n_t = sol.t.size
    real = _velocity_type(model)

    def per_position(values: Callable[[Track], FloatArray]) -> NDArray[Any]:
        # one position at a time, cast on assignment: memory holds one position's series in
        # float64 at a time, not all of them (the numbers of a cast of the whole array)
        out = np.empty((n_t, meas.size), dtype=real)
        for j, k in enumerate(tracks):
            out[:, j] = values(k)
        return out

    def whirl(k: Track) -> FloatArray:
        x, y = np.ascontiguousarray(k.x), np.ascontiguousarray(k.y)
        return np.unwrap(np.arctan2(y, x)) if n_t else x

    data: dict[str, Any] = {}
    if node_fields is not None:
        u, v, fc = node_fields
        for (name, dims, attrs), values in zip(_NODE_FIELDS, (u, v.astype(real), fc), strict=True):
            data[name] = (dims, values, dict(attrs))
    data["clearance"] = (("node",), sol.clearance[keep], {"units": "m"})
    centre = ("time", "position")
    data["x"] = (
        centre,
        per_position(lambda k: k.x),
        {"units": "m", "long_name": "centre x (right)"},
    )
    data["y"] = (
        centre,
        per_position(lambda k: k.y),
        {"units": "m", "long_name": "centre y (high side)"},
    )
    data["radial_gap"] = (
        centre,
        per_position(lambda k: np.hypot(k.x, k.y) - k.clearance),
        {"units": "m", "long_name": "r - clearance (positive: pressed into the wall)"},
    )
    data["position_contact_force"] = (
        centre,
        per_position(lambda k: k.contact_force),
        {"units": "N"},
    )
    data["whirl_angle"] = (
        centre,
        per_position(whirl),
        {"units": "rad", "long_name": "polar angle of the centre, unwrapped"},
    )
    return xr.Dataset(
        data,
        coords={
            "time": ("time", np.asarray(sol.t, dtype=float), {"units": "s"}),
            "node": ("node", keep, {"long_name": "node number in the run's mesh"}),
            "s": ("node", sol.s[keep], {"units": "m", "long_name": "distance from the bit"}),
            "dof": ("dof", DOF_NAMES),
            "dof_units": ("dof", DOF_UNITS),
            "position": ("position", meas, {"units": "m", "long_name": "measuring position"}),
        },
        attrs={
            "title": f"bhadyn transient run of {model.name}",
            "bhadyn_version": __version__,
            "bhadyn_result_format": RESULT_FORMAT,
            "mesh_nodes": int(sol.s.size),
            "output_nodes": str(model.output.nodes or "positions"),
            "model_toml": dump_toml(model),
            "solver_settings": json.dumps(
                {k: val for k, val in sol.stats.items() if not isinstance(val, (list, dict))}
            ),
            "status": sol.status.name,
            "message": sol.message,
            "conventions": "x right, y up, seen from the surface looking downhole "
            "(docs/model.md, conventions)",
        },
    )


def save_result(sol: Solution, path: str | Path) -> Path:
    """Write ``sol`` to NetCDF (h5netcdf engine, compressed) at ``path``, atomically (a
    temporary file in the same folder, renamed when complete); returns the path written."""
    from bhadyn.io.files import atomic_path

    path = Path(path)
    ds = to_dataset(sol)
    encoding = {name: dict(COMPRESSION) for name, var in ds.data_vars.items() if var.size > 0}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
    return path


#: Output times read from the node stream per block (about; a whole number of the file's
#: chunks along time, so that each chunk is compressed once): 10 MB for the default model.
STREAM_BLOCK = 16384


def _chunks(shape: tuple[int, ...], itemsize: int, rows: int | None) -> tuple[int, ...]:
    """The HDF5 chunk of a node field of ``shape``: h5py's own choice for the whole array
    (what xarray gets when it writes the array at once), with ``rows`` output times when
    given (one length along time for every node field, so that blocks of whole chunks fit
    them all)."""
    try:
        from h5py._hl.filters import guess_chunk

        chunk = tuple(int(c) for c in guess_chunk(shape, None, itemsize))
    except (ImportError, AttributeError, TypeError, ValueError):  # another h5py
        chunk = (min(shape[0], 1024), *shape[1:])
    return chunk if rows is None else (rows, *chunk[1:])


def save_record(rec: RunRecord, path: str | Path) -> Path:
    """Write the streamed run ``rec`` to NetCDF at ``path``, atomically: the same variables,
    attributes and numbers as :func:`save_result` of the run's :class:`Solution`, the node
    fields copied from its node stream (``rec.nodes_file``, laid out by
    :func:`stream_layout`) a block at a time, so that memory holds one block of them, not
    the run. Returns the path written.

    Raises
    ------
    ValueError
        When ``rec`` has no node stream, or one of other nodes than the file keeps.
    """
    from bhadyn.io.files import atomic_path

    path = Path(path)
    keep, real = stream_layout(rec.model)
    if rec.nodes_file is None or not np.array_equal(rec.nodes, keep):
        what = "no node fields" if rec.nodes_file is None else "other nodes"
        raise ValueError(f"{path}: the run streamed {what} than result.nc keeps ({keep.tolist()})")
    tracks = [rec.track(float(p)) for p in rec.positions]
    ds = _dataset(rec, tracks, keep, None)
    encoding = {name: dict(COMPRESSION) for name, var in ds.data_vars.items() if var.size > 0}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
        _append_node_fields(tmp, rec, stream_dtype(keep.size, real), real)
    return path


def _append_node_fields(
    target: Path, rec: RunRecord, dtype: np.dtype[Any], real: type[np.floating[Any]]
) -> None:
    """Add u, v and the wall force of the kept nodes to the NetCDF file ``target`` (written by
    xarray without them) from ``rec``'s node stream, as xarray would have written them
    (compressed, checksummed, NaN fill values, the ``coordinates`` they name)."""
    import h5netcdf

    n_t, n_keep = rec.t.size, rec.nodes.size
    assert rec.nodes_file is not None
    full = (n_t, n_keep, len(DOF_NAMES))
    rows = _chunks(full, 8, None)[0] if n_t * n_keep > 0 else 1
    with h5netcdf.File(target, "a") as f:
        variables = []
        for name, dims, attrs in _NODE_FIELDS:
            kind = real if name == "v" else np.float64
            options: dict[str, Any] = {}
            if n_t * n_keep > 0:  # as COMPRESSION: shuffle, zlib level 4, Fletcher-32
                chunks = _chunks(full[: len(dims)], np.dtype(kind).itemsize, rows)
                options = {"chunks": chunks, "compression": "gzip", "compression_opts": 4}
                options.update(shuffle=True, fletcher32=True)
            var = f.create_variable(name, dims, kind, fillvalue=kind(np.nan), **options)
            var.attrs.update(attrs)
            var.attrs["coordinates"] = "dof_units s" if "dof" in dims else "s"
            variables.append(var)
        if "coordinates" in f.attrs:  # xarray put dof_units there for want of a variable
            del f.attrs["coordinates"]
        row = 0
        block_rows = rows * max(1, STREAM_BLOCK // rows)
        for block in NodeStream.blocks(rec.nodes_file, dtype, block_rows):
            n = min(block.size, n_t - row)
            for var, field in zip(variables, ("u", "v", "contact_force"), strict=True):
                var[row : row + n] = block[field][:n]
            row += n
        if row != n_t:
            raise ValueError(
                f"{rec.nodes_file}: the node stream holds {row} output times, the run {n_t}"
            )


def _open(path: Path) -> xr.Dataset:
    """The dataset of ``path``, loaded; :class:`ResultFileError` for anything unreadable."""
    import xarray as xr

    if not path.exists():
        raise ResultFileError(f"{path}: file not found")
    if path.is_dir():
        raise ResultFileError(f"{path}: a folder, not a result file (result.nc)")
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return ds.load()
    except Exception as exc:  # noqa: BLE001 - HDF5 reports damage as many exception types
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ResultFileError(
            f"{path}: not a readable bhadyn result file (NetCDF written by bhadyn run): "
            f"{reason}"
        ) from None


def load_result(path: str | Path) -> Solution:
    """Load a ``result.nc`` back into a :class:`~bhadyn.solve.Solution` (SI).

    The solution holds the stored nodes (``s`` may be a subset of the mesh: the measuring
    positions' by default), θz total as in a run. Files of every layout load.

    Raises
    ------
    ResultFileError
        When the file is missing, not NetCDF, truncated, damaged, or not a bhadyn result.
    """
    import tomllib

    from bhadyn.model import ModelError, load_model
    from bhadyn.solve import Stats, Status

    path = Path(path)
    ds = _open(path)
    missing = [n for n in REQUIRED if n not in ds.variables] + [
        a for a in ("model_toml", "status") if a not in ds.attrs
    ]
    if missing:
        raise ResultFileError(
            f"{path}: not a bhadyn result file (it lacks {', '.join(missing)})"
        )
    try:
        model = load_model(tomllib.loads(str(ds.attrs["model_toml"])))
    except (ModelError, tomllib.TOMLDecodeError) as exc:
        raise ResultFileError(f"{path}: its model cannot be read: {exc}") from None
    try:
        status = Status[str(ds.attrs["status"])]
        stats = Stats.from_mapping(json.loads(ds.attrs.get("solver_settings", "{}")))
    except (KeyError, ValueError, TypeError) as exc:
        raise ResultFileError(f"{path}: its run status cannot be read: {exc}") from None
    return Solution(
        model=model,
        s=np.asarray(ds["s"].values, dtype=float),
        t=np.asarray(ds["time"].values, dtype=float),
        u=np.asarray(ds["u"].values, dtype=float),
        v=np.asarray(ds["v"].values, dtype=float),
        contact_force=np.asarray(ds["contact_force"].values, dtype=float),
        clearance=np.asarray(ds["clearance"].values, dtype=float),
        status=status,
        message=str(ds.attrs.get("message", "")),
        stats=stats,
    )
