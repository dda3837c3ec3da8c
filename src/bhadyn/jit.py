"""The compiler of the package's numerical kernels (the bottom layer): numba's ``njit`` with
the on-disk cache on, typed so that a compiled function keeps its signature for mypy.

A second process loads the compiled kernels from numba's cache instead of compiling them
again (the cache lives beside the package's modules, in ``__pycache__``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

__all__ = ["jit"]

F = TypeVar("F", bound=Callable[..., Any])


def jit(fn: F) -> F:
    """Compile ``fn`` in nopython mode, cached on disk, without fast-math (IEEE results)."""
    return cast(F, numba.njit(cache=True, fastmath=False, nogil=True)(fn))
