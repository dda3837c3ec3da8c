"""Physical loads on the nodes: wellbore contact and friction, bows, eccentricity, fluid.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.physics.contact import (
    ContactForces,
    wall_contact,
)

__all__ = [
    "ContactForces",
    "wall_contact",
]
