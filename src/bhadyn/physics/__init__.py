"""Physical loads on the nodes: wellbore contact and friction, bows, eccentricity, fluid drag.

Plain functions over node arrays (the kernels a compiled step replaces). Other rooms import
this room through this module; its own modules import each other directly.
"""

from __future__ import annotations

from bhadyn.physics.bow import bow_force, bow_nodal_forces
from bhadyn.physics.contact import ContactForces, wall_contact
from bhadyn.physics.eccentricity import add_eccentric_loads
from bhadyn.physics.fluid import add_drag
from bhadyn.physics.rotation import rotate_pairs

__all__ = [
    "ContactForces",
    "add_drag",
    "add_eccentric_loads",
    "bow_force",
    "bow_nodal_forces",
    "rotate_pairs",
    "wall_contact",
]
