"""Quantitative classification of the lateral motion state of a BHA cross-section.

docs/model.md, motion states names the states by the shape of the centre's trajectory; here each
state is a list of
stated criteria on the measures of :mod:`bhadyn.analysis.metrics`, and the states are tried in a
fixed
order, the first whose criteria all hold winning:

1. **resting contact** - on the wall with tiny motion;
2. **dot-like circular motion** - small motion off the wall, not turning against the string;
3. **forward / backward whirl** - a near-circular orbit around the wellbore centre at a large
   radius with the spectral energy in one sense of rotation;
4. **circular arc swing** - riding the wall in the lower right, swinging back and forth along
   an arc of tens of degrees;
5. **"8" shape swing** - a balanced back-and-forth motion of medium amplitude in the lower
   right whose path crosses itself about once per cycle;
6. **irregular** - none of the above.

The order goes from the most specific test to the least: small motion first (its spectral
measures are dominated by noise, so they must not be read as a whirl or a swing), then the
orbits (whose wall contact would otherwise satisfy the arc swing's contact test), then the two
swings, the arc swing (defined by the wall) before the "8" (defined by shape).

Every threshold is relative - to the clearance c, to a revolution or cycle, or a ratio of
spectral energies - so the verdict does not depend on the sampling rate, the record length or
the scale of the rig. Conventions as in :mod:`bhadyn.analysis.metrics`: seen from the surface
looking
downhole, x right, y up, the string turning clockwise, angles from the bottom of the hole,
positive to the right. See ``docs/motion_states.md`` for the reasoning behind each value.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum
from typing import Any

from bhadyn.analysis.metrics import TrajectoryMetrics

__all__ = [
    "DEFAULT_THRESHOLDS",
    "Classification",
    "MotionState",
    "Thresholds",
    "classify",
    "state_miss",
]


class MotionState(StrEnum):
    """Lateral motion states of a BHA cross-section (docs/model.md, motion states); the value is
    the printed name.

    A :class:`enum.StrEnum`, i.e. a ``str`` and an ``Enum`` at once (the ``(str, Enum)`` mix-in
    that ruff's UP042 retires): ``MotionState.FORWARD_WHIRL == "forward whirl"``.
    """

    CIRCULAR_ARC_SWING = "circular arc swing"
    FIGURE_EIGHT_SWING = '"8" shape swing'
    DOT_LIKE_CIRCULAR = "dot-like circular motion"
    FORWARD_WHIRL = "forward whirl"
    BACKWARD_WHIRL = "backward whirl"
    RESTING_CONTACT = "resting contact"
    IRREGULAR = "irregular"


@dataclass(frozen=True)
class Thresholds:
    """Thresholds of the motion-state criteria; all dimensionless or in degrees.

    "Amplitude" is :attr:`TrajectoryMetrics.amplitude_over_c`, the larger robust
    (1-99 percentile) range of x and y divided by the clearance c. The sense ratio is
    :attr:`TrajectoryMetrics.forward_backward_ratio` (forward, clockwise energy over backward).
    """

    # --- resting contact: on the wall, (almost) still -------------------------------------
    rest_min_contact_fraction: float = 0.9
    """Least fraction of samples on the wall."""
    rest_max_amplitude: float = 0.10
    """Largest amplitude / c (0.1 c = 0.15 mm in the rig: below the smallest swing reported)."""

    # --- dot-like circular motion: small, off the wall, not turning against the string ------
    dot_max_amplitude: float = 0.15
    """Largest amplitude / c (the rig's dot at 0.05 m has 0.13 mm / 1.5 mm = 0.09 c)."""
    dot_max_contact_fraction: float = 0.5
    """Most fraction of samples on the wall (the bit or a stabiliser holds it off the wall)."""
    dot_min_sense_ratio: float = 0.5
    """Least forward/backward energy ratio: a near-point may have no clear sense, but a motion
    with twice as much counter-clockwise as clockwise energy is not the clockwise dot. A still
    point (no spectrum, ratio undefined) passes."""

    # --- forward / backward whirl: an orbit around the wellbore centre ---------------------
    whirl_min_angular_span_deg: float = 300.0
    """Least angular span of the positions seen from the centre, degrees (a full orbit is 360)."""
    whirl_min_radius: float = 0.5
    """Least mean radius / c: the orbit is at a large radius, not a wobble about the centre."""
    whirl_max_radial_variation: float = 0.25
    """Largest r_std / r_mean: near-circular (a uniform cloud filling the hole gives 0.35)."""
    whirl_min_sense_ratio: float = 4.0
    """Energy in one sense at least this many times that in the other (forward ratio >= 4,
    or <= 1/4 for backward): 80 % of the energy in one sense."""

    # --- swings: balanced back-and-forth motion in the lower right -----------------------
    swing_max_sense_ratio: float = 3.0
    """A swing has no net orbit: the forward/backward ratio lies in [1/3, 3] (a thin ellipse
    of axis ratio 0.27 gives 3)."""
    lower_right_min_deg: float = -15.0
    """Least mean angle from the bottom, degrees (a swing may straddle the bottom a little)."""
    lower_right_max_deg: float = 110.0
    """Largest mean angle from the bottom, degrees (90 is the right-hand wall)."""

    # --- circular arc swing: rides the wall, large arc ------------------------------------
    arc_min_contact_fraction: float = 0.6
    """Least fraction of samples on the wall ("rides the wall")."""
    arc_min_span_deg: float = 10.0
    """Least arc span in contact, degrees (the rig's arc at 0.3 m spans about 20°)."""
    arc_max_span_deg: float = 180.0
    """Largest arc span in contact, degrees (more is an orbit, not a swing)."""
    arc_max_crossings_per_cycle: float = 1.5
    """Most self-crossings per cycle: an arc retraces itself (0), a thin loop on the wall may
    cross once; a tangle does not ride an arc."""

    # --- "8" shape swing: medium amplitude, figure-of-eight -------------------------------
    eight_min_amplitude: float = 0.15
    """Least amplitude / c (smaller is dot-like)."""
    eight_max_amplitude: float = 1.0
    """Largest amplitude / c ("medium": the rig's 8 at 0.1 m has 0.35 mm / 1.5 mm = 0.23 c)."""
    eight_min_crossings_per_cycle: float = 0.5
    """Least self-crossings per cycle (a figure-of-eight crosses itself once per cycle)."""
    eight_max_crossings_per_cycle: float = 2.5
    """Most self-crossings per cycle (more is a tangle, not an 8)."""

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not math.isfinite(value):
                raise ValueError(f"threshold {name} must be finite, got {value!r}")
        pairs = (
            ("dot_max_amplitude", "eight_max_amplitude"),
            ("lower_right_min_deg", "lower_right_max_deg"),
            ("arc_min_span_deg", "arc_max_span_deg"),
            ("eight_min_amplitude", "eight_max_amplitude"),
            ("eight_min_crossings_per_cycle", "eight_max_crossings_per_cycle"),
        )
        for low, high in pairs:
            if getattr(self, low) > getattr(self, high):
                raise ValueError(
                    f"threshold {low} = {getattr(self, low)} exceeds {high} = {getattr(self, high)}"
                )
        for name in ("whirl_min_sense_ratio", "swing_max_sense_ratio"):
            if getattr(self, name) < 1.0:
                raise ValueError(f"threshold {name} must be >= 1, got {getattr(self, name)}")


DEFAULT_THRESHOLDS = Thresholds()
"""The thresholds documented in ``docs/motion_states.md``."""


@dataclass(frozen=True)
class Classification:
    """The verdict on one trajectory and the evidence for it.

    Attributes
    ----------
    state
        The motion state.
    measures
        The measures the criteria read (dimensionless ratios, degrees, Hz), by name; NaN where a
        measure is undefined.
    reasons
        Human-readable lines: the criteria that held for the chosen state, then, for each state
        tried before it, the first criterion that failed.
    """

    state: MotionState
    measures: dict[str, float] = field(default_factory=dict)
    reasons: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-safe values (NaN and infinities become None).

        Returns
        -------
        dict
            ``{"state": str, "measures": {name: float | None}, "reasons": [str, ...]}``.
        """
        return {
            "state": self.state.value,
            "measures": {
                key: (float(value) if math.isfinite(value) else None)
                for key, value in self.measures.items()
            },
            "reasons": list(self.reasons),
        }


@dataclass(frozen=True)
class _Criterion:
    measure: str
    test: Callable[[float], bool]
    text: str  # the condition, e.g. ">= 0.9"
    low: float = -math.inf  # the bounds the test checks (for state_miss)
    high: float = math.inf


def _at_least(limit: float) -> _Criterion:
    return _Criterion("", lambda v: v >= limit, f">= {limit:g}", low=limit)


def _at_most(limit: float) -> _Criterion:
    return _Criterion("", lambda v: v <= limit, f"<= {limit:g}", high=limit)


def _at_least_or_undefined(limit: float) -> _Criterion:
    # NaN (no motion at all, so no spectrum) passes: a still point has no sense of rotation.
    return _Criterion(
        "", lambda v: not v < limit, f">= {limit:g} (or undefined: no motion)", low=limit
    )


def _between(low: float, high: float) -> _Criterion:
    return _Criterion("", lambda v: low <= v <= high, f"in [{low:g}, {high:g}]", low, high)


def _on(measure: str, criterion: _Criterion) -> _Criterion:
    return replace(criterion, measure=measure)


#: The unit in which :func:`state_miss` counts a criterion's shortfall, per measure: a tenth
#: of the clearance or of the samples, 10 degrees, half a crossing per cycle; the sense ratio
#: is compared in octaves (log2), as its bounds are reciprocal.
_MISS_UNIT = {
    "amplitude_over_c": 0.1,
    "contact_fraction": 0.1,
    "r_mean_over_c": 0.1,
    "radial_variation": 0.05,
    "arc_span_deg": 10.0,
    "angular_span_deg": 10.0,
    "mean_angle_deg": 10.0,
    "self_crossings_per_cycle": 0.5,
}
_LOG_MEASURES = frozenset({"forward_backward_ratio"})


def _measures(metrics: TrajectoryMetrics) -> dict[str, float]:
    r_mean = metrics.r_mean_over_c
    return {
        "amplitude_over_c": metrics.amplitude_over_c,
        "contact_fraction": metrics.contact_fraction,
        "r_mean_over_c": r_mean,
        "radial_variation": metrics.r_std_over_c / r_mean if r_mean > 0.0 else math.nan,
        "arc_span_deg": metrics.arc_span_deg,
        "angular_span_deg": metrics.angular_span_deg,
        "mean_angle_deg": metrics.mean_angle_deg,
        "forward_backward_ratio": metrics.forward_backward_ratio,
        "self_crossings_per_cycle": metrics.self_crossings_per_cycle,
        "whirl_frequency_hz": metrics.whirl_frequency_hz,
    }


def _rules(th: Thresholds) -> list[tuple[MotionState, list[_Criterion]]]:
    """The states in decision order, each with the criteria that must all hold."""
    lower_right = _on("mean_angle_deg", _between(th.lower_right_min_deg, th.lower_right_max_deg))
    balanced = _on(
        "forward_backward_ratio",
        _between(1.0 / th.swing_max_sense_ratio, th.swing_max_sense_ratio),
    )
    orbit = [
        _on("angular_span_deg", _at_least(th.whirl_min_angular_span_deg)),
        _on("r_mean_over_c", _at_least(th.whirl_min_radius)),
        _on("radial_variation", _at_most(th.whirl_max_radial_variation)),
    ]
    return [
        (
            MotionState.RESTING_CONTACT,
            [
                _on("contact_fraction", _at_least(th.rest_min_contact_fraction)),
                _on("amplitude_over_c", _at_most(th.rest_max_amplitude)),
            ],
        ),
        (
            MotionState.DOT_LIKE_CIRCULAR,
            [
                _on("amplitude_over_c", _at_most(th.dot_max_amplitude)),
                _on("contact_fraction", _at_most(th.dot_max_contact_fraction)),
                _on("forward_backward_ratio", _at_least_or_undefined(th.dot_min_sense_ratio)),
            ],
        ),
        (
            MotionState.FORWARD_WHIRL,
            [*orbit, _on("forward_backward_ratio", _at_least(th.whirl_min_sense_ratio))],
        ),
        (
            MotionState.BACKWARD_WHIRL,
            [*orbit, _on("forward_backward_ratio", _at_most(1.0 / th.whirl_min_sense_ratio))],
        ),
        (
            MotionState.CIRCULAR_ARC_SWING,
            [
                _on("contact_fraction", _at_least(th.arc_min_contact_fraction)),
                _on("arc_span_deg", _between(th.arc_min_span_deg, th.arc_max_span_deg)),
                balanced,
                lower_right,
                _on("self_crossings_per_cycle", _at_most(th.arc_max_crossings_per_cycle)),
            ],
        ),
        (
            MotionState.FIGURE_EIGHT_SWING,
            [
                _on("amplitude_over_c", _between(th.eight_min_amplitude, th.eight_max_amplitude)),
                _on(
                    "self_crossings_per_cycle",
                    _between(th.eight_min_crossings_per_cycle, th.eight_max_crossings_per_cycle),
                ),
                balanced,
                lower_right,
            ],
        ),
    ]


#: Sense ratios are compared in octaves, capped at this many either side (a ratio of 0 or of
#: infinity, energy in one sense only, is 8 octaves from balanced, not infinitely far).
_LOG_CAP = 8.0


def _log_bounds(criterion: _Criterion) -> tuple[float, float]:
    lo = math.log2(criterion.low) if criterion.low > 0 else -math.inf
    hi = math.log2(criterion.high) if math.isfinite(criterion.high) else math.inf
    return lo, hi


def _octaves(value: float) -> float:
    """log2 of a ratio, capped at ±:data:`_LOG_CAP` (0 and infinity included)."""
    if value <= 0.0:
        return -_LOG_CAP
    return min(max(math.log2(value), -_LOG_CAP), _LOG_CAP)


def _frame(criterion: _Criterion, value: float) -> tuple[float, float, float, float]:
    """``value`` and the criterion's bounds on the scale :func:`state_miss` measures on, and
    the unit there: octaves (unit 1) for the sense ratio, else the measure's own scale in
    :data:`_MISS_UNIT`."""
    if criterion.measure in _LOG_MEASURES:
        lo, hi = _log_bounds(criterion)
        return _octaves(value), lo, hi, 1.0
    return value, criterion.low, criterion.high, _MISS_UNIT.get(criterion.measure, 1.0)


def _shortfall(criterion: _Criterion, value: float, margin: float = 0.0) -> float:
    """How far ``value`` lies outside the criterion's bounds, each moved ``margin`` units
    inward, in the measure's unit (0 inside); NaN counts as one unit outside unless the
    criterion lets it pass."""
    if math.isnan(value):
        return 0.0 if criterion.test(value) else 1.0
    if margin == 0.0 and criterion.test(value):
        return 0.0
    v, lo, hi, unit = _frame(criterion, value)
    room = margin * unit
    return max(lo + room - v, v - hi + room, 0.0) / unit


def _surplus(criteria: list[_Criterion], measures: dict[str, float]) -> float:
    """How deep inside all its criteria a state is: the smallest margin, in the units of
    :func:`_shortfall` (the distance to leave that state)."""
    margins = []
    for c in criteria:
        if math.isnan(measures[c.measure]):
            margins.append(1.0)
            continue
        v, lo, hi, unit = _frame(c, measures[c.measure])
        margins.append(min(v - lo, hi - v) / unit)
    return max(min(margins), 0.0)


def state_miss(
    metrics: TrajectoryMetrics | Mapping[str, float],
    state: MotionState | str,
    *,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    margin: float = 0.0,
) -> float:
    """How far a trajectory is from being classified as ``state``: 0 when :func:`classify`
    names it, else a positive number that shrinks as it approaches (dimensionless).

    It is the sum of the shortfalls of ``state``'s criteria that fail, each in a unit of its
    measure (0.1 for fractions of c or of the samples, 10° for angles, half a crossing per
    cycle, an octave of the sense ratio), plus, where an earlier state in the decision order
    would take the trajectory first, the margin by which that state holds. A calibration adds
    it to its residuals, so that a fit keeps the named states (``docs/calibration.md``).

    Parameters
    ----------
    metrics
        The trajectory's measures, or the ``measures`` mapping a run's summary holds (JSON
        writes an infinite sense ratio as null, which this reads as undefined: compare with
        the summary's own ``state`` where that matters, as the calibration does).
    state
        The state wanted (:class:`MotionState` or its printed name); ``irregular`` is not a
        target.
    thresholds
        The criteria's thresholds.
    margin
        Ask for ``state`` with room to spare: each of its criteria must hold by this many
        units (0.1 c, 10°, half a crossing, an octave ...), an earlier state that takes the
        trajectory counts this much more, and one that is less than this many units (summed
        over its criteria) from taking it counts the difference. With a margin > 0 the miss
        is 0 only well inside the state, so that a small change of the model does not lose
        it.

    Returns
    -------
    float
        0.0 when the verdict is ``state`` (with a margin: and holds by it); otherwise > 0.

    Examples
    --------
    >>> m = {"amplitude_over_c": 0.2, "contact_fraction": 0.0, "r_mean_over_c": 0.5,
    ...      "radial_variation": 0.05, "arc_span_deg": 0.0, "angular_span_deg": 20.0,
    ...      "mean_angle_deg": 6.0, "forward_backward_ratio": 1.2,
    ...      "self_crossings_per_cycle": 0.0}
    >>> round(state_miss(m, '"8" shape swing'), 3)    # crosses itself 0 times: 1 unit short
    1.0
    >>> state_miss({**m, "self_crossings_per_cycle": 1.0}, '"8" shape swing')
    0.0
    """
    wanted = MotionState(state)
    if wanted is MotionState.IRREGULAR:
        raise ValueError("irregular is not a state to aim at")
    if isinstance(metrics, TrajectoryMetrics):
        measures = _measures(metrics)
    else:
        numbers = {k: v for k, v in metrics.items() if isinstance(v, (int, float))}
        measures = _measures(TrajectoryMetrics.from_dict(numbers))
        if "radial_variation" in numbers:  # a mapping may give it directly
            measures["radial_variation"] = float(numbers["radial_variation"])
    miss = 0.0
    for st, criteria in _rules(thresholds):
        if st is wanted:
            return miss + sum(_shortfall(c, measures[c.measure], margin) for c in criteria)
        distance = sum(_shortfall(c, measures[c.measure]) for c in criteria)
        if distance == 0.0:
            # an earlier state takes it: count how deep inside that state it lies (at least
            # a small step, so that the miss is never 0 while the verdict differs)
            miss += max(_surplus(criteria, measures), 0.05) + margin
        elif distance < margin:
            # an earlier state is within the margin of taking it
            miss += margin - distance
    raise ValueError(f"unknown state {state!r}")  # pragma: no cover - every state has a rule


def _describe(criterion: _Criterion, value: float) -> str:
    return f"{criterion.measure} = {value:.4g} {criterion.text}"


def classify(
    metrics: TrajectoryMetrics, *, thresholds: Thresholds = DEFAULT_THRESHOLDS
) -> Classification:
    """Classify a trajectory's motion state from its measures.

    Parameters
    ----------
    metrics
        The measures of the trajectory, from :func:`bhadyn.analysis.metrics.trajectory_metrics`.
    thresholds
        The criteria's thresholds (dimensionless ratios and degrees).

    Returns
    -------
    Classification
        The first state in the decision order (module docstring) whose criteria all hold, or
        :attr:`MotionState.IRREGULAR`, with the measures read and the reasons.

    Examples
    --------
    A point resting on the wall, 20° to the right of the bottom:

    >>> import numpy as np
    >>> from bhadyn.analysis.metrics import trajectory_metrics
    >>> c = 1.5e-3
    >>> t = np.linspace(0.0, 6.0, 1200)
    >>> x = np.full_like(t, c * np.sin(0.35)) + 1e-6 * np.sin(40 * t)
    >>> y = np.full_like(t, -c * np.cos(0.35))
    >>> classify(trajectory_metrics(t, x, y, clearance=c, rpm=100.0)).state.value
    'resting contact'
    """
    measures = _measures(metrics)
    rejected: list[str] = []
    for state, criteria in _rules(thresholds):
        failed = next((c for c in criteria if not c.test(measures[c.measure])), None)
        if failed is None:
            held = tuple(_describe(c, measures[c.measure]) for c in criteria)
            return Classification(state, measures, (*held, *rejected))
        value = measures[failed.measure]
        rejected.append(f"not {state.value}: {failed.measure} = {value:.4g}, needs {failed.text}")
    return Classification(
        MotionState.IRREGULAR, measures, ("no state's criteria all hold", *rejected)
    )
