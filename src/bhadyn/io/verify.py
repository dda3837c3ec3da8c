"""Checking a result file before trusting it: it opens, every stored array reads back (the
checksums of a damaged chunk fail), it is of the model expected and it reached its end.

A study resumes on this (:mod:`bhadyn.studies.store`): a case whose ``result.nc`` fails any
check is run again instead of being skipped.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

__all__ = ["result_problem"]


def result_problem(
    path: str | Path, digest: str | None = None, t_end: float | None = None
) -> str | None:
    """Why the result file ``path`` cannot be trusted, or None when it can.

    Parameters
    ----------
    path : the ``result.nc``
    digest : SHA-256 (hex) of the resolved model TOML the file must hold (None: any model)
    t_end : time the run must have reached, s (None: any); the status must be SUCCESS too
    """
    import h5py

    path = Path(path)
    if not path.is_file():
        return f"{path}: missing"
    try:
        with h5py.File(path, "r") as f:
            for name in f:
                item = f[name]
                if isinstance(item, h5py.Dataset) and item.size:
                    item[...]  # reads every chunk: a checksum or decompression error raises
            attrs = dict(f.attrs)
            times = np.asarray(f["time"][...], dtype=float) if "time" in f else None
    except Exception as exc:  # noqa: BLE001 - HDF5 reports damage as many exception types
        first = str(exc).splitlines()[0] if str(exc) else ""
        return f"{path}: unreadable ({type(exc).__name__}: {first})"
    toml = attrs.get("model_toml")
    if isinstance(toml, bytes):
        toml = toml.decode("utf-8", "replace")
    if not isinstance(toml, str) or times is None:
        return f"{path}: not a bhadyn result (no model or no time)"
    if digest is not None and hashlib.sha256(toml.encode()).hexdigest() != digest:
        return f"{path}: holds another model (its SHA-256 differs)"
    status = attrs.get("status")
    if isinstance(status, bytes):
        status = status.decode()
    if t_end is not None:
        if status != "SUCCESS":
            return f"{path}: the run ended {status}"
        reached = float(times[-1]) if times.size else 0.0
        if reached < t_end * (1 - 1e-9) - 1e-12:
            return f"{path}: reached t = {reached:.6g} s of {t_end:.6g} s"
    return None
