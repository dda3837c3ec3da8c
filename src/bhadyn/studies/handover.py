"""Handing a run to another process on this machine: its large arrays through a file in
shared memory, the rest as a pickle.

A pipe moves arrays at about 0.3-0.4 GB/s on a small machine (a :class:`~bhadyn.solve.Solution`
of the default run holds 52 MB of node fields: 0.13-0.16 s, plus pickling and unpickling
them; the :class:`~bhadyn.solve.RunRecord` of an hour's run 190 MB of paths); writing them into
a file in ``/dev/shm`` costs a memory copy, and the other process maps the file instead of
reading it. Where there is no such folder, or not room enough in it, the arrays travel in the
pickle: the receiver cannot tell the difference.
"""

from __future__ import annotations

import mmap
import os
import pickle
import shutil
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.io.files import TEMP_PREFIX
from bhadyn.solve import RunRecord, Solution

__all__ = ["SHARED_MEMORY", "pack", "unpack"]

#: The shared-memory folder the arrays go through (tmpfs on Linux).
SHARED_MEMORY = Path("/dev/shm")
#: The fields of each kind of run that go through the file (those that grow with the run; the
#: rest is small).
LARGE: dict[type, tuple[str, ...]] = {
    Solution: ("u", "v", "contact_force"),
    RunRecord: ("t", "x", "y", "contact_force"),
}
#: Room to leave free in the shared-memory folder, bytes.
MARGIN = 64 * 2**20


def pack(sol: Solution | RunRecord, extra: Any = None) -> tuple[bytes, Path | None]:
    """``(sol, extra)`` as bytes for :func:`unpack`, and the shared-memory file that holds
    the large arrays (None when they are in the bytes). The receiver removes the file once it
    has mapped it; the sender removes it too when the receiver may not have (``unlink``
    with ``missing_ok``)."""
    large = LARGE[type(sol)]
    arrays = [np.ascontiguousarray(getattr(sol, name)) for name in large]
    size = sum(a.nbytes for a in arrays)
    path = _write(arrays, size) if size > 0 else None
    if path is None:
        return pickle.dumps((sol, None, (), extra), protocol=pickle.HIGHEST_PROTOCOL), None
    try:
        layout, offset = [], 0
        for name, a in zip(large, arrays, strict=True):
            layout.append((name, a.dtype.str, a.shape, offset))
            offset += a.nbytes
        emptied: dict[str, Any] = dict.fromkeys(large, np.zeros(0))
        light = replace(sol, **emptied)
        data = (light, str(path), tuple(layout), extra)
        return pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL), path
    except BaseException:
        path.unlink(missing_ok=True)
        raise


def unpack(data: bytes) -> tuple[Any, Any]:
    """The run (:class:`~bhadyn.solve.Solution` or :class:`~bhadyn.solve.RunRecord`) and the
    extra of :func:`pack`'s bytes; maps (then removes) its shared-memory file. The mapped
    arrays are read-only."""
    sol, name, layout, extra = pickle.loads(data)
    if name is None:
        return sol, extra
    with open(name, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        mapped = mmap.mmap(fh.fileno(), size, access=mmap.ACCESS_READ)
    os.unlink(name)  # the mapping stays valid
    arrays = {
        field: np.frombuffer(
            mapped, dtype=np.dtype(dtype), count=int(np.prod(shape)), offset=offset
        ).reshape(shape)
        for field, dtype, shape, offset in layout
    }
    return replace(sol, **arrays), extra


def _write(arrays: list[NDArray[Any]], size: int) -> Path | None:
    """The arrays one after the other in a new file in shared memory; None where there is no
    shared-memory folder, not room enough, or the write fails (nothing is left behind)."""
    try:
        if not SHARED_MEMORY.is_dir() or shutil.disk_usage(SHARED_MEMORY).free < size + MARGIN:
            return None
        fd, name = tempfile.mkstemp(
            prefix=f"{TEMP_PREFIX}{os.getpid()}-", suffix=".arrays", dir=SHARED_MEMORY
        )
    except OSError:
        return None
    path = Path(name)
    try:
        with os.fdopen(fd, "wb") as fh:
            for a in arrays:
                fh.write(a.data)  # contiguous (ascontiguousarray in pack)
    except OSError:
        path.unlink(missing_ok=True)
        return None
    except BaseException:  # interrupted mid-write: nothing is left behind
        path.unlink(missing_ok=True)
        raise
    return path
