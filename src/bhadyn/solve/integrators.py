r"""Implicit time-integration schemes of the Newmark family, as frozen parameter sets.

Symbols (Chung & Hulbert 1993): the generalised-α equation of motion is enforced at
intermediate times,

.. math::

    M a_{n+1-\alpha_m} + f_{int}(q_{n+1-\alpha_f}, v_{n+1-\alpha_f})
        = f_{ext}(t_{n+1-\alpha_f}),\qquad x_{n+1-\alpha} = (1-\alpha)x_{n+1} + \alpha x_n,

with the Newmark updates

.. math::

    q_{n+1} = q_n + \Delta t\, v_n + \Delta t^2\big((\tfrac12-\beta) a_n + \beta a_{n+1}\big),\qquad
    v_{n+1} = v_n + \Delta t\big((1-\gamma) a_n + \gamma a_{n+1}\big).

``newmark`` is the average-acceleration rule (α_m = α_f = 0, β = ¼, γ = ½: second order,
energy-conserving for linear undamped systems); ``hht`` is Hilber–Hughes–Taylor with
α_f = (1 − ρ∞)/(1 + ρ∞); ``generalized-alpha`` is Chung–Hulbert's optimal set for a given
spectral radius at infinite frequency ρ∞. All are second-order accurate and unconditionally
stable for linear problems; ρ∞ < 1 damps the highest (mesh and contact) frequencies.
Nonlinear forces are weighted like the linear ones (the HHT practice for contact).

References
----------
1. Newmark, N.M. (1959) A method of computation for structural dynamics. J. Eng. Mech. 85.
2. Hilber, H.M., Hughes, T.J.R., Taylor, R.L. (1977) Earthq. Eng. Struct. Dyn. 5, 283–292.
3. Chung, J., Hulbert, G.M. (1993) J. Appl. Mech. 60, 371–375.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["GeneralizedAlpha", "integrator"]


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Parameters of a generalised-α scheme; ``order`` is the declared accuracy order."""

    name: str
    alpha_m: float
    alpha_f: float
    beta: float
    gamma: float
    order: int = 2

    @classmethod
    def newmark(cls) -> GeneralizedAlpha:
        return cls("newmark", 0.0, 0.0, 0.25, 0.5)

    @classmethod
    def hht(cls, rho_inf: float) -> GeneralizedAlpha:
        af = (1.0 - rho_inf) / (1.0 + rho_inf)
        if not 0.0 <= af <= 1.0 / 3.0:
            raise ValueError(f"HHT needs rho_inf in [0.5, 1], got {rho_inf}")
        return cls("hht", 0.0, af, (1.0 + af) ** 2 / 4.0, 0.5 + af)

    @classmethod
    def generalized_alpha(cls, rho_inf: float) -> GeneralizedAlpha:
        am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
        af = rho_inf / (rho_inf + 1.0)
        return cls("generalized-alpha", am, af, (1.0 - am + af) ** 2 / 4.0, 0.5 - am + af)


def integrator(name: str, rho_inf: float = 0.8) -> GeneralizedAlpha:
    """The scheme called ``name`` (``newmark`` | ``hht`` | ``generalized-alpha``)."""
    if name == "newmark":
        return GeneralizedAlpha.newmark()
    if name == "hht":
        return GeneralizedAlpha.hht(rho_inf)
    if name == "generalized-alpha":
        return GeneralizedAlpha.generalized_alpha(rho_inf)
    raise ValueError(f"unknown integrator {name!r}; allowed: newmark, hht, generalized-alpha")
