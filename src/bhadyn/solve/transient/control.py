"""Step-size control: accept or reject an attempt, and the next step.

An attempt is rejected when Newton did not converge, or when too many nodes changed contact
state in one step (:attr:`StepPolicy.max_contact_change`); the step is then halved. After
:data:`GROW_AFTER` good steps at a reduced step it is doubled again, up to the nominal step.
Below ``dt_min`` the run stops. :func:`divergence` tells a state that has left the physics
(a node deeper in the wall than its clearance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bhadyn.model import Mesh
from bhadyn.physics import ContactForces
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.newton import Attempt

__all__ = ["GROW_AFTER", "StepController", "StepPolicy", "divergence"]

#: Successful steps at a reduced step before it is doubled again.
GROW_AFTER = 8


@dataclass(frozen=True)
class StepPolicy:
    """Nominal step ``dt``, floor ``dt_min`` (s) and the tolerated share of nodes that change
    contact state in one step before it is retried at half the step."""

    dt: float = 1e-3
    dt_min: float = 1e-6
    max_contact_change: float = 0.25
    #: Local error per step the step size is held to, as a share of the length scale of the
    #: convergence test (the clearance); None: fixed steps. (A model's ``solver`` section
    #: defaults to error control; this policy, built by hand, to fixed steps.)
    error_tolerance: float | None = None
    #: The largest step error control may take, s (None: the output interval).
    dt_max: float | None = None


class StepController:
    """Decides each step's size and whether an attempt is accepted."""

    def __init__(self, policy: StepPolicy, output_interval: float, n_contact_nodes: int):
        self.policy = policy
        self.nominal = min(policy.dt, output_interval)
        self.dt = self.nominal
        self.good = 0
        self.n_contact_nodes = n_contact_nodes
        self.controlled = policy.error_tolerance is not None
        if self.controlled:
            cap = output_interval if policy.dt_max is None else policy.dt_max
            self.nominal = max(self.nominal, min(cap, output_interval))
        self.errors_small = 0

    def step(self, t: float, next_output: float, t_end: float) -> float:
        """The next step from ``t`` (s): the current step, cut to land on the next output time
        and on the end of the run."""
        h = min(self.dt, next_output - t, t_end - t)
        if abs(h - self.dt) <= 1e-9 * self.dt:
            return self.dt  # a cut at rounding level is no cut: keep the step's matrices
        return h if h > 0 else self.dt

    def acceptable(self, attempt: Attempt, previous: ContactForces | None) -> bool:
        """Whether to accept a converged attempt: its local error within the tolerance (when
        the step is error-controlled), and not too many contact changes at once."""
        if not attempt.converged:
            return False
        tol = self.policy.error_tolerance
        if tol is not None and attempt.error_norm > tol and attempt.h > 4 * self.policy.dt_min:
            return False
        res = attempt.contact
        if res is None or previous is None:
            return True
        changed = int(np.count_nonzero(res.in_contact != previous.in_contact))
        limit = max(2, self.policy.max_contact_change * self.n_contact_nodes)
        return not (changed > limit and attempt.h > 4 * self.policy.dt_min)

    def rejected(self, h: float, t: float) -> str | None:
        """Halve the step after a rejected attempt of ``h`` s from ``t`` s; when it fell below
        ``dt_min`` (the run cannot go on), say so."""
        self.dt = h / 2
        self.good = 0
        if self.dt >= self.policy.dt_min:
            return None
        return (
            f"Newton did not converge at t = {t:.6g} s even with a step of {h:.3g} s (below "
            f"solver.dt_min = {self.policy.dt_min:g} s); results up to t = {t:.6g} s are kept"
        )

    def accepted(self, attempt: Attempt | None = None) -> None:
        """Count a good step; grow a reduced step after :data:`GROW_AFTER` of them. With error
        control the step doubles (up to ``dt_max``) after :data:`GROW_AFTER` steps in a row
        whose error would stay within the tolerance at twice the step (the error of these
        schemes grows as h³: below 1/8 of the tolerance)."""
        tol = self.policy.error_tolerance
        if tol is not None and attempt is not None:
            self.errors_small = self.errors_small + 1 if attempt.error_norm < tol / 8 else 0
            if self.errors_small >= GROW_AFTER and self.dt < self.nominal:
                self.dt = min(self.nominal, 2 * self.dt)
                self.errors_small = 0
                self.good = 0
                return
            if attempt.error_norm >= tol / 8:
                return
        self.good += 1
        if self.dt < self.nominal and self.good >= GROW_AFTER:
            self.dt = min(self.nominal, 2 * self.dt)
            self.good = 0


def divergence(dyn: Dynamics, mesh: Mesh, contact: ContactForces | None, t: float) -> str | None:
    """Why the state at ``t`` (s) has diverged, or None: a node deeper in the wall than its
    clearance (or than 1e-3 of the string's length)."""
    if contact is None or not (contact.gap > dyn.gap_limit).any():
        return None
    worst = int(dyn.active[int(np.argmax(contact.gap))])
    return (
        f"diverged at t = {t:.6g} s: node at s = {mesh.s[worst]:.4g} m is "
        f"{contact.gap.max():.3g} m into the wall (more than its clearance); the contact "
        "stiffness or the time step may be too large/small — results are kept up to "
        "this time"
    )
