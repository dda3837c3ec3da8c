"""Critical speeds from the Campbell diagram: the rotary speeds where a lateral whirl branch
crosses ``k`` times the rotation frequency.

A branch is the ``i``-th lowest lateral frequency of one whirl sense (forward, backward, or
none: a plane mode) at each speed; the crossings are interpolated linearly between the given
speeds, over their whole range. Without spin no mode has a sense: a pair of equal frequencies
(the two planes of a round string) starts a forward and a backward branch. With one speed
only, the frequencies are taken as speed-independent. Speeds in r/min, frequencies in Hz.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from bhadyn.solve.modal import Mode

__all__ = ["PAIR_RTOL", "critical_speeds"]

#: Two frequencies without spin closer than this (relative) are one pair of planes, where a
#: forward and a backward whirl branch start (equal to round-off for a round string: 1e-12).
PAIR_RTOL = 1e-6
#: Critical speeds closer than this (relative) are one.
UNIQUE_RTOL = 1e-3


def critical_speeds(
    modes: list[Mode], rpms: list[float], harmonics: tuple[int, ...]
) -> list[float]:
    """Speeds (r/min) where a lateral whirl branch of the Campbell diagram crosses k × the
    rotation frequency, interpolated linearly between the given speeds (one speed: the
    frequencies taken as speed-independent)."""
    out: list[float] = []
    lateral = [m for m in modes if m.type == "lateral" and m.stable]
    if len(rpms) < 2:
        freqs = sorted({round(m.frequency_hz, 9) for m in lateral})
        for k in harmonics:
            out += [60.0 * f / k for f in freqs if f > 0]
        return sorted(_unique(out))
    r = np.array(sorted(set(rpms)))
    branches = [_branches([m for m in lateral if m.rpm == rpm]) for rpm in r]
    for whirl in ("forward", "backward", None):
        per_speed = [b[whirl] for b in branches]
        for i in range(min(len(p) for p in per_speed)):
            f = np.array([p[i] for p in per_speed])
            for k in harmonics:
                g = f - k * r / 60.0
                for a in range(len(r) - 1):
                    if g[a] == 0:
                        out.append(float(r[a]))
                    elif g[a] * g[a + 1] < 0:
                        out.append(float(r[a] - g[a] * (r[a + 1] - r[a]) / (g[a + 1] - g[a])))
    return sorted(_unique(out))


def _branches(lateral: list[Mode]) -> dict[str | None, list[float]]:
    """The lateral frequencies (Hz) of one speed by whirl branch, ascending.

    Without spin no mode has a whirl sense: a pair of equal frequencies (to ``PAIR_RTOL``:
    the two planes of a round string) is where a forward and a backward branch start, so it
    joins both; a single frequency (a plane mode, e.g. across the wall) stays with the modes
    of no whirl sense.
    """
    out: dict[str | None, list[float]] = {"forward": [], "backward": [], None: []}
    if any(m.whirl is not None for m in lateral):
        for m in lateral:
            out[m.whirl].append(m.frequency_hz)
        return {k: sorted(v) for k, v in out.items()}
    freqs = sorted(m.frequency_hz for m in lateral)
    j = 0
    while j < len(freqs):
        if j + 1 < len(freqs) and freqs[j + 1] - freqs[j] <= PAIR_RTOL * abs(freqs[j + 1]):
            out["forward"].append(freqs[j])
            out["backward"].append(freqs[j])
            j += 2
        else:
            out[None].append(freqs[j])
            j += 1
    return out


def _unique(values: list[float], rel: float = UNIQUE_RTOL) -> list[float]:
    out: list[float] = []
    for v in sorted(values):
        if not out or abs(v - out[-1]) > rel * max(abs(v), 1.0):
            out.append(v)
    return out
