"""What every figure of the package shares: the figure factory (matplotlib's Agg backend,
nothing is shown), the clearance circle of a lateral view, and how a parameter value is
written in titles, legends, tables and case ids.

>>> value_label(0.46), value_label(300), value_label([0.1, 0.2])
('0.46', '300', '0.1+0.2')
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["clearance_circle", "new_figure", "value_label"]


def new_figure(**kw: Any) -> Figure:
    """A matplotlib ``Figure`` (keywords as for ``Figure``: ``figsize`` in inches, ``layout``)
    on the non-interactive Agg backend, not registered with pyplot."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    return Figure(**kw)


def clearance_circle(ax: Axes, c_mm: float) -> None:
    """Draw the wall, a circle of radius ``c_mm`` (the radial clearance, mm), and the hole's
    centre on ``ax``, with equal axes 10 % beyond it."""
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(c_mm * np.cos(th), c_mm * np.sin(th), "k-", lw=1)
    ax.plot(0, 0, "k+", ms=6)
    ax.set_aspect("equal")
    lim = 1.1 * c_mm
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)


def value_label(value: Any) -> str:
    """A parameter value as text: floats in ``g`` format, sequences joined by ``+``, anything
    else as ``str`` (a value with units, ``"0.46 N"``, stays as written)."""
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "+".join(value_label(v) for v in value)
    return str(value)
