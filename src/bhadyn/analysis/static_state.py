"""Whether a static equilibrium is one the string can rest in.

:func:`bhadyn.solve.solve_static` finds a state where the forces balance. Under an axial load
above the string's buckling load, with nothing pressing it on the wall (a vertical hole, a
straight string), that state is the straight, unbuckled one: it balances, but the least
disturbance takes the string away from it. :func:`static_problem` says so, from the stiffness
at the equilibrium (elastic plus the geometric stiffness of the axial force): without wall
contact the equilibrium is stable only where that stiffness is positive definite.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

if TYPE_CHECKING:
    from bhadyn.solve import StaticResult

__all__ = ["is_positive_definite", "static_problem"]


def is_positive_definite(matrix: sp.spmatrix) -> bool:
    """Whether the symmetric sparse ``matrix`` is positive definite (a banded Cholesky
    factorisation of its symmetric part succeeds).

    >>> is_positive_definite(sp.diags([2.0, 1.0])), is_positive_definite(sp.diags([1.0, -1.0]))
    (True, False)
    """
    from scipy.linalg import LinAlgError, cholesky_banded

    a = sp.coo_matrix((matrix + matrix.T) * 0.5)
    n = a.shape[0]
    if n == 0:
        return True
    upper = a.col >= a.row
    rows, cols, data = a.row[upper], a.col[upper], a.data[upper]
    width = int(np.max(cols - rows)) if rows.size else 0
    banded = np.zeros((width + 1, n))
    np.add.at(banded, (width + rows - cols, cols), data)
    if not np.all(np.isfinite(banded)):
        return False
    try:
        cholesky_banded(banded, lower=False, check_finite=False)
    except LinAlgError:
        return False
    return True


def static_problem(res: StaticResult) -> str | None:
    """Why the equilibrium ``res`` is not a state the string can rest in, or None.

    Without wall contact, an equilibrium whose stiffness (elastic plus geometric, on the free
    DOFs) is not positive definite is unstable: the axial load (WOB and weight) exceeds the
    string's buckling load, and the straight shape found is not where it stays. With contact,
    the wall holds the buckled string and the equilibrium stands.
    """
    if np.any(res.in_contact):
        return None
    system = res.system
    if is_positive_definite(system.reduce(system.K)):
        return None
    model = system.model
    return (
        f"the equilibrium found has no wall contact and is unstable: the axial load (WOB "
        f"{model.operation.wob:g} N and the string's weight along the hole, inclination "
        f"{np.degrees(model.wellbore.inclination):.3g}°) exceeds the buckling load of this "
        "string, so it cannot rest straight. Allowed: a WOB below the buckling load (bhadyn "
        "modes shows the stiffness left), or a hole it can lean on"
    )
