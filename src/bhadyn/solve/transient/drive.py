"""The prescribed rotation of the top: speed Ω and start-up ramp."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Drive"]


@dataclass(frozen=True)
class Drive:
    """Prescribed rotation of the top: speed Ω (rad/s, clockwise from surface) and ramp T (s).

    During the ramp :math:`\\dot\\varphi = -\\Omega\\,\\tfrac12(1 - \\cos(\\pi t / T))`, −Ω
    afterwards (negative: clockwise seen from the surface, about +z).

    >>> Drive(speed=10.0, ramp=0.0).rate(1.0)
    -10.0
    """

    speed: float
    ramp: float

    def rate(self, t: float) -> float:
        """φ̇ about +z at ``t`` s, rad/s (negative: clockwise)."""
        if self.ramp > 0 and t < self.ramp:
            return -self.speed * 0.5 * (1.0 - math.cos(math.pi * t / self.ramp))
        return -self.speed

    def angle(self, t: float) -> float:
        """φ about +z at ``t`` s, rad."""
        T = self.ramp
        if T > 0 and t < T:
            return -self.speed * 0.5 * (t - T / math.pi * math.sin(math.pi * t / T))
        return -self.speed * (t - 0.5 * T)

    def accel(self, t: float) -> float:
        """φ̈ at ``t`` s, rad/s²."""
        T = self.ramp
        if T > 0 and t < T:
            return -self.speed * 0.5 * math.pi / T * math.sin(math.pi * t / T)
        return 0.0
