"""Tests of bhadyn.analysis.classify: one synthetic, noisy trajectory of each motion state
(docs/model.md,
motion states).

The laboratory rig's clearance (1.5 mm) and 100 r/min throughout. Each state must be told
apart at 200 Hz and 1 kHz sampling and over 10 and 20 revolutions: the criteria are relative
to the clearance and per revolution, so neither may change the verdict.
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bhadyn.analysis.classify import (
    DEFAULT_THRESHOLDS,
    Classification,
    MotionState,
    Thresholds,
    classify,
    state_miss,
)
from bhadyn.analysis.metrics import trajectory_metrics
from bhadyn.analysis.verdict import classify_trajectory

C = 1.5e-3  # clearance of the laboratory rig, (8 mm - 5 mm) / 2, m
RPM = 100.0
F_ROT = RPM / 60.0  # Hz
OMEGA = 2.0 * math.pi * F_ROT  # rad/s
NOISE = 0.005  # sensor noise, fraction of c (7.5 µm in the rig: a laser displacement sensor)


def times(fs: float, revs: float) -> np.ndarray:
    return np.arange(0.0, revs / F_ROT, 1.0 / fs)


def noisy(x, y, sigma, rng):
    return x + sigma * C * rng.standard_normal(x.size), y + sigma * C * rng.standard_normal(y.size)


def arc_swing(t, rng, theta0_deg=30.0, amp_deg=15.0):
    """On the wall in the lower right, swinging ±amp along it once per revolution."""
    theta = math.radians(theta0_deg) + math.radians(amp_deg) * np.sin(OMEGA * t + 0.3)
    return noisy(C * np.sin(theta), -C * np.cos(theta), NOISE, rng)


def figure_eight(t, rng):
    """Lissajous x = a sin(wt), y = b sin(2wt), offset to the lower right, off the wall."""
    phase = OMEGA * t + 0.4
    x = 0.3 * C + 0.2 * C * np.sin(phase)
    y = -0.5 * C + 0.08 * C * np.sin(2 * phase)
    return noisy(x, y, NOISE, rng)


def dot_like(t, rng, sense=-1):
    """A clockwise circle of radius 0.05 c centred right of the centre."""
    x = 0.3 * C + 0.05 * C * np.cos(OMEGA * t)
    y = -0.05 * C + sense * 0.05 * C * np.sin(OMEGA * t)
    return noisy(x, y, NOISE, rng)


def whirl(t, rng, sense, ratio):
    """A circle of radius c about the centre; sense -1 clockwise (forward), +1 backward."""
    x = C * np.cos(ratio * OMEGA * t)
    y = sense * C * np.sin(ratio * OMEGA * t)
    return noisy(x, y, NOISE, rng)


def resting(t, rng):
    """A fixed point on the wall, 20° right of the bottom, with noise of 1e-3 c."""
    theta = math.radians(20.0)
    return noisy(
        np.full(t.size, C * math.sin(theta)), np.full(t.size, -C * math.cos(theta)), 1e-3, rng
    )


def noise_cloud(t, rng):
    """Independent positions filling the clearance uniformly."""
    r = 0.95 * C * np.sqrt(rng.random(t.size))
    a = 2 * math.pi * rng.random(t.size)
    return r * np.cos(a), r * np.sin(a)


def random_walk(t, rng):
    """A random walk kept inside the clearance, with the same diffusivity at any sampling rate."""
    step = 0.03 * C * math.sqrt((t[1] - t[0]) / 1e-3)  # 0.03 c per step at 1 kHz
    steps = step * (rng.standard_normal(t.size) + 1j * rng.standard_normal(t.size))
    z = np.empty(t.size, dtype=complex)
    z[0] = 0.0
    for k in range(1, t.size):  # reflect at 0.98 c: a few thousand cheap steps
        zn = z[k - 1] + steps[k]
        z[k] = zn if abs(zn) <= 0.98 * C else zn / abs(zn) * 0.98 * C
    return z.real, z.imag


CASES: dict[MotionState | str, Callable] = {
    MotionState.CIRCULAR_ARC_SWING: arc_swing,
    MotionState.FIGURE_EIGHT_SWING: figure_eight,
    MotionState.DOT_LIKE_CIRCULAR: dot_like,
    MotionState.FORWARD_WHIRL: lambda t, rng: whirl(t, rng, sense=-1, ratio=1.0),
    MotionState.BACKWARD_WHIRL: lambda t, rng: whirl(t, rng, sense=+1, ratio=2.7),
    MotionState.RESTING_CONTACT: resting,
    "irregular: noise cloud": noise_cloud,
    "irregular: random walk": random_walk,
}


def expected(key: MotionState | str) -> MotionState:
    return key if isinstance(key, MotionState) else MotionState.IRREGULAR


def run(key, fs=1000.0, revs=10, seed=0) -> Classification:
    t = times(fs, revs)
    x, y = CASES[key](t, np.random.default_rng(seed))
    return classify_trajectory(t, x, y, clearance=C, rpm=RPM)


@pytest.mark.parametrize("key", list(CASES), ids=str)
@pytest.mark.parametrize(("fs", "revs"), [(200.0, 10), (1000.0, 10), (1000.0, 20)])
def test_each_state_is_recognised_at_any_rate_and_duration(key, fs, revs):
    result = run(key, fs, revs, seed=int(fs) + revs)
    assert result.state is expected(key), result.reasons


@pytest.mark.parametrize("key", list(CASES), ids=str)
def test_measures_do_not_depend_on_sampling_rate_or_duration(key):
    slow, fast, long = run(key, 200.0, 10, 1), run(key, 1000.0, 10, 2), run(key, 1000.0, 20, 3)
    if expected(key) is MotionState.IRREGULAR:
        return  # noise: only the verdict is stable
    for other in (fast, long):
        m, n = slow.measures, other.measures
        # Fractions to 0.05, angles to 3°, crossings to 0.2 per cycle (a window may start at
        # a node of the 8), the amplitude to 10 % (noise adds a little more at 1 kHz).
        assert_allclose(n["contact_fraction"], m["contact_fraction"], atol=0.05)
        assert_allclose(n["arc_span_deg"], m["arc_span_deg"], atol=3.0)
        if expected(key) not in (MotionState.FORWARD_WHIRL, MotionState.BACKWARD_WHIRL):
            # (the mean position of an orbit about the centre is ~0: its angle is noise)
            assert_allclose(n["mean_angle_deg"], m["mean_angle_deg"], atol=3.0)
        assert_allclose(n["self_crossings_per_cycle"], m["self_crossings_per_cycle"], atol=0.2)
        assert_allclose(n["amplitude_over_c"], m["amplitude_over_c"], rtol=0.1)


def test_counter_clockwise_small_circle_is_not_dot_like():
    t = times(1000.0, 10)
    x, y = dot_like(t, np.random.default_rng(0), sense=+1)
    result = classify_trajectory(t, x, y, clearance=C, rpm=RPM)
    assert result.state is MotionState.IRREGULAR
    assert any("not dot-like" in r and "forward_backward_ratio" in r for r in result.reasons)


def test_reference_table_ranges_classify_as_named():
    """Trajectories with the docs/model.md, reference studies reference ranges get the reference's
    state names."""
    t = times(1000.0, 10)
    rng = np.random.default_rng(7)
    for x_pp, y_pp in [(0.70e-3, 0.20e-3), (0.49e-3, 0.17e-3)]:  # 1.0 m and 0.3 m from the bit
        # On the wall: x range 2 c A cos(theta0), y range 2 c A sin(theta0) for a small A.
        theta0 = math.atan2(y_pp, x_pp)
        amp = math.hypot(x_pp, y_pp) / (2 * C)
        x, y = arc_swing(t, rng, math.degrees(theta0), math.degrees(amp))
        result = classify_trajectory(t, x, y, clearance=C, rpm=RPM)
        assert result.state is MotionState.CIRCULAR_ARC_SWING, (x_pp, result.reasons)
    # Next to the bit: 0.13 mm x 0.10 mm, a clockwise ellipse right of the centre.
    x = 0.2 * C + 0.065e-3 * np.cos(OMEGA * t)
    y = -0.05e-3 * np.sin(OMEGA * t)
    result = classify_trajectory(t, *noisy(x, y, NOISE, rng), clearance=C, rpm=RPM)
    assert result.state is MotionState.DOT_LIKE_CIRCULAR, result.reasons
    # 0.1 m from the bit: a figure-of-eight of 0.35 mm x 0.14 mm.
    phase = OMEGA * t + 0.4
    x = 0.4 * C + 0.175e-3 * np.sin(phase)
    y = -0.6 * C + 0.07e-3 * np.sin(2 * phase)
    result = classify_trajectory(t, *noisy(x, y, NOISE, rng), clearance=C, rpm=RPM)
    assert result.state is MotionState.FIGURE_EIGHT_SWING, result.reasons


def test_arc_swing_in_the_lower_left_is_not_an_arc_swing():
    # Friction drives a clockwise string up the right-hand wall; a swing on the left is not the
    # state of docs/model.md, motion states.
    t = times(1000.0, 10)
    x, y = arc_swing(t, np.random.default_rng(0), theta0_deg=-60.0)
    result = classify_trajectory(t, x, y, clearance=C, rpm=RPM)
    assert result.state is MotionState.IRREGULAR
    assert any("not circular arc swing: mean_angle_deg" in r for r in result.reasons)


def test_transient_is_discarded_before_classifying():
    t = times(1000.0, 14)
    rng = np.random.default_rng(0)
    x, y = arc_swing(t, rng)
    startup = t < 2.4  # four revolutions of forward whirl first
    wx, wy = whirl(t, rng, sense=-1, ratio=1.0)
    x, y = np.where(startup, wx, x), np.where(startup, wy, y)
    kept = classify_trajectory(t, x, y, clearance=C, rpm=RPM, transient=2.4)
    assert kept.state is MotionState.CIRCULAR_ARC_SWING, kept.reasons


def test_explicit_contact_flags_are_used():
    # The same arc swing, but a simulation says the collar never touched: not riding the wall.
    t = times(1000.0, 10)
    x, y = arc_swing(t, np.random.default_rng(0))
    free = np.zeros(t.size, dtype=bool)
    result = classify_trajectory(t, x, y, clearance=C, rpm=RPM, contact=free)
    assert result.measures["contact_fraction"] == 0.0
    assert result.state is not MotionState.CIRCULAR_ARC_SWING


def test_reasons_state_the_criteria_that_held_and_the_rejections():
    result = run(MotionState.CIRCULAR_ARC_SWING)
    assert result.reasons[0].startswith("contact_fraction = ")
    assert any(r.startswith("arc_span_deg = ") and "in [10, 180]" in r for r in result.reasons)
    rejected = [r for r in result.reasons if r.startswith("not ")]
    # Resting, dot-like, forward and backward whirl were tried first and rejected.
    assert len(rejected) == 4
    assert rejected[0].startswith("not resting contact: amplitude_over_c")
    irregular = run("irregular: noise cloud")
    assert irregular.reasons[0] == "no state's criteria all hold"
    assert len([r for r in irregular.reasons if r.startswith("not ")]) == 6


def test_classify_from_metrics_and_custom_thresholds():
    t = times(1000.0, 10)
    x, y = arc_swing(t, np.random.default_rng(0))
    metrics = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert classify(metrics).state is MotionState.CIRCULAR_ARC_SWING
    # Demanding a larger arc than the 30° swing rejects it.
    strict = Thresholds(arc_min_span_deg=40.0)
    result = classify(metrics, thresholds=strict)
    assert result.state is MotionState.IRREGULAR
    assert any("not circular arc swing: arc_span_deg" in r for r in result.reasons)


def test_thresholds_are_validated():
    with pytest.raises(ValueError, match="arc_min_span_deg"):
        Thresholds(arc_min_span_deg=200.0)
    with pytest.raises(ValueError, match="whirl_min_sense_ratio"):
        Thresholds(whirl_min_sense_ratio=0.5)
    with pytest.raises(ValueError, match="finite"):
        Thresholds(rest_max_amplitude=float("nan"))
    assert DEFAULT_THRESHOLDS == Thresholds()


def test_thresholds_are_all_documented():
    text = inspect.getsource(Thresholds)
    for name in Thresholds.__dataclass_fields__:
        # Each field is followed by its docstring.
        assert f"{name}: float = " in text
        after = text.split(f"{name}: float = ", 1)[1].split("\n", 2)[1]
        assert after.strip().startswith('"""'), name


def test_to_dict_is_json_safe():
    for key in (MotionState.FORWARD_WHIRL, MotionState.RESTING_CONTACT):
        d = run(key).to_dict()
        assert json.loads(json.dumps(d, allow_nan=False)) == d
        assert d["state"] == key.value
        assert isinstance(d["reasons"], list) and d["reasons"]


def test_motion_state_names():
    assert MotionState.FIGURE_EIGHT_SWING.value == '"8" shape swing'
    assert MotionState.DOT_LIKE_CIRCULAR == "dot-like circular motion"
    assert isinstance(MotionState.CIRCULAR_ARC_SWING, str)
    assert str(MotionState.FORWARD_WHIRL) == "forward whirl"
    assert {s.value for s in MotionState} == {
        "circular arc swing",
        '"8" shape swing',
        "dot-like circular motion",
        "forward whirl",
        "backward whirl",
        "resting contact",
        "irregular",
    }


def test_a_still_point_off_the_wall_is_dot_like():
    # No motion at all: the spectral measures are undefined (NaN), which must not block the
    # dot-like verdict (a stabiliser holding the collar still).
    t = times(200.0, 5)
    result = classify_trajectory(
        t, np.full(t.size, 0.2 * C), np.zeros(t.size), clearance=C, rpm=RPM
    )
    assert result.state is MotionState.DOT_LIKE_CIRCULAR, result.reasons
    assert result.to_dict()["measures"]["forward_backward_ratio"] is None


# --- state_miss: how far a trajectory is from a named state --------------------------------

TARGETS = [s for s in MotionState if s is not MotionState.IRREGULAR]


@pytest.mark.parametrize("key", list(CASES), ids=str)
def test_state_miss_is_zero_exactly_when_classify_names_the_state(key):
    t = times(1000.0, 10)
    x, y = CASES[key](t, np.random.default_rng(3))
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    named = classify(m).state
    for state in TARGETS:
        miss = state_miss(m, state)
        assert (miss == 0.0) == (state is named), (state, miss)
        assert miss >= 0.0
    # the summary's measures (a plain mapping, with strings among the numbers) give the same
    as_summary = {**m.to_dict(), "whirl_direction": "none"}
    for state in TARGETS:
        assert state_miss(as_summary, state) == pytest.approx(state_miss(m, state))


#: The measures of an "8" shape swing off the wall (a summary's mapping form).
EIGHT = {
    "amplitude_over_c": 0.2,
    "contact_fraction": 0.0,
    "r_mean_over_c": 0.5,
    "r_std_over_c": 0.02,
    "arc_span_deg": 0.0,
    "angular_span_deg": 20.0,
    "mean_angle_deg": 6.0,
    "forward_backward_ratio": 1.2,
    "self_crossings_per_cycle": 1.0,
}


def test_state_miss_counts_each_shortfall_in_its_unit():
    eight = dict(EIGHT)
    assert classify_measures(eight) is MotionState.FIGURE_EIGHT_SWING
    assert state_miss(eight, MotionState.FIGURE_EIGHT_SWING) == 0.0
    # no crossing: one unit (half a crossing per cycle) short of the 0.5 needed
    assert state_miss({**eight, "self_crossings_per_cycle": 0.0}, '"8" shape swing') == 1.0
    # a sense ratio of 6 is one octave above the balanced bound 3
    assert state_miss({**eight, "forward_backward_ratio": 6.0}, '"8" shape swing') == (
        pytest.approx(1.0)
    )
    # shortfalls add: an amplitude of 0.1 c is 0.05 c (half a unit) below the 0.15 floor, plus
    # the missing crossing (on the wall 70 % of the time, so that the dot state does not hold)
    both = {
        **eight,
        "amplitude_over_c": 0.1,
        "contact_fraction": 0.7,
        "self_crossings_per_cycle": 0.0,
    }
    assert classify_measures(both) is MotionState.IRREGULAR
    assert state_miss(both, '"8" shape swing') == pytest.approx(0.5 + 1.0)
    # an arc swing with contact just short of the 0.6 needed: 0.03 / 0.1
    arc = {**eight, "contact_fraction": 0.57, "arc_span_deg": 25.0, "amplitude_over_c": 0.4}
    arc["self_crossings_per_cycle"] = 0.0
    assert state_miss(arc, MotionState.CIRCULAR_ARC_SWING) == pytest.approx(0.3)
    # the shortfall shrinks as the measure approaches its bound, and vanishes at it
    misses = [
        state_miss({**arc, "contact_fraction": f}, MotionState.CIRCULAR_ARC_SWING)
        for f in (0.3, 0.45, 0.55, 0.6)
    ]
    assert misses == sorted(misses, reverse=True) and misses[-1] == 0.0
    # a small motion off the wall is taken by the dot-like state first: aiming at the 8,
    # it counts how deep inside the dot state it lies (here the amplitude margin 0.01/0.1)
    dot = {**eight, "amplitude_over_c": 0.14}
    assert classify_measures(dot) is MotionState.DOT_LIKE_CIRCULAR
    assert state_miss(dot, '"8" shape swing') == pytest.approx(0.1 + 0.1)
    with pytest.raises(ValueError, match="irregular"):
        state_miss(eight, MotionState.IRREGULAR)
    with pytest.raises(ValueError):
        state_miss(eight, "spiral")


def classify_measures(measures: dict[str, float]) -> MotionState:
    """The verdict that :func:`classify` gives measures like these (state_miss is 0 for it)."""
    hits = [s for s in TARGETS if state_miss(measures, s) == 0.0]
    assert len(hits) <= 1
    return hits[0] if hits else MotionState.IRREGULAR


def test_state_miss_with_a_margin_asks_for_room_inside_the_state():
    eight = {
        **EIGHT,
        "amplitude_over_c": 0.3,
        "forward_backward_ratio": 1.0,
        "self_crossings_per_cycle": 0.55,
    }
    assert state_miss(eight, '"8" shape swing') == 0.0
    # 0.55 crossings is 0.1 units inside the 0.5 floor: a margin of 0.2 wants 0.6
    assert state_miss(eight, '"8" shape swing', margin=0.2) == pytest.approx(0.1)
    held = {**eight, "self_crossings_per_cycle": 1.0}
    assert state_miss(held, "\"8\" shape swing", margin=0.2) == 0.0
    # an arc swing 0.05 c above the resting state's amplitude: inside the arc with room, but
    # resting contact is 0.05 units away, so a margin of 0.2 counts the 0.15 missing
    arc = {
        **eight,
        "amplitude_over_c": 0.105,
        "contact_fraction": 0.95,
        "arc_span_deg": 60.0,
        "angular_span_deg": 60.0,
        "mean_angle_deg": 40.0,
        "self_crossings_per_cycle": 0.0,
    }
    assert state_miss(arc, MotionState.CIRCULAR_ARC_SWING) == 0.0
    assert state_miss(arc, MotionState.CIRCULAR_ARC_SWING, margin=0.2) == pytest.approx(0.15)
    # once resting contact takes it, the margin is added to how deep inside it lies (floor 0.05)
    rest = {**arc, "amplitude_over_c": 0.095}
    assert state_miss(rest, MotionState.CIRCULAR_ARC_SWING) == pytest.approx(0.05)
    assert state_miss(rest, MotionState.CIRCULAR_ARC_SWING, margin=0.2) == pytest.approx(0.25)


def test_state_miss_caps_one_sided_sense_ratios():
    whirl = {
        "amplitude_over_c": 1.9,
        "contact_fraction": 0.9,
        "r_mean_over_c": 0.95,
        "r_std_over_c": 0.02,
        "arc_span_deg": 360.0,
        "angular_span_deg": 360.0,
        "mean_angle_deg": 0.0,
        "forward_backward_ratio": math.inf,  # all the energy clockwise
        "self_crossings_per_cycle": 0.0,
    }
    assert state_miss(whirl, MotionState.FORWARD_WHIRL) == 0.0
    # the ratio 0 (all counter-clockwise) is 8 octaves out, like infinity: finite, and the
    # same distance from the balanced band [1/3, 3] either way
    swing = {**whirl, "angular_span_deg": 30.0, "arc_span_deg": 30.0, "mean_angle_deg": 20.0}
    cw = state_miss({**swing, "forward_backward_ratio": math.inf}, "circular arc swing")
    ccw = state_miss({**swing, "forward_backward_ratio": 0.0}, "circular arc swing")
    assert cw == pytest.approx(ccw) == pytest.approx(8.0 - math.log2(3.0))
