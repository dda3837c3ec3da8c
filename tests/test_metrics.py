"""Tests of bhadyn.analysis.metrics: analytic trajectories with known ranges, means, spectra and
shapes; and of the CSV reader of measured trajectories, bhadyn.io.read_trajectory_csv.

Conventions as in the module: seen from the surface, x right, y up, the string turning
clockwise; a clockwise orbit z = c exp(-i w t) is forward whirl.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import j0

from bhadyn.analysis.metrics import TrajectoryMetrics, trajectory_metrics
from bhadyn.io import read_trajectory_csv

C = 1.5e-3  # clearance of the laboratory rig, (8 mm - 5 mm) / 2, m
RPM = 100.0
F_ROT = RPM / 60.0  # Hz
OMEGA = 2.0 * math.pi * F_ROT  # rad/s


def times(fs: float, revs: float) -> np.ndarray:
    """Uniform sample times over a whole number of revolutions (end point excluded), s."""
    return np.arange(0.0, revs / F_ROT, 1.0 / fs)


def arc_swing(t, theta0_deg=30.0, amp_deg=15.0, noise=0.0, seed=0):
    """The centre on the wall, swinging along it: theta = theta0 + A sin(w t), from the bottom."""
    theta = math.radians(theta0_deg) + math.radians(amp_deg) * np.sin(OMEGA * t)
    x, y = C * np.sin(theta), -C * np.cos(theta)
    rng = np.random.default_rng(seed)
    return x + noise * C * rng.standard_normal(t.size), y + noise * C * rng.standard_normal(t.size)


def figure_eight(t, omega=OMEGA, a=0.2 * C, b=0.08 * C, noise=0.005, seed=0):
    """Lissajous 1:2 figure-of-eight centred in the lower right, inside the clearance."""
    phase = omega * t + 0.4
    rng = np.random.default_rng(seed)
    x = 0.3 * C + a * np.sin(phase) + noise * C * rng.standard_normal(t.size)
    y = -0.5 * C + b * np.sin(2.0 * phase) + noise * C * rng.standard_normal(t.size)
    return x, y


def circle(t, radius=C, frequency=F_ROT, sense=-1, noise=0.0, seed=0):
    """Orbit about the centre; sense -1 is clockwise (forward), +1 counter-clockwise."""
    rng = np.random.default_rng(seed)
    x = radius * np.cos(2 * math.pi * frequency * t)
    y = sense * radius * np.sin(2 * math.pi * frequency * t)
    return x + noise * C * rng.standard_normal(t.size), y + noise * C * rng.standard_normal(t.size)


# --- ranges, means, radial statistics ------------------------------------------------------


def test_arc_swing_ranges_and_means_match_analytic_values():
    t = times(1000.0, 10)
    theta0, amp = math.radians(30.0), math.radians(15.0)
    m = trajectory_metrics(t, *arc_swing(t), clearance=C, rpm=RPM)
    # theta spans [15°, 45°]: x = c sin(theta) and y = -c cos(theta) are monotonic there.
    x_pp = 2 * C * math.cos(theta0) * math.sin(amp) * 1e3
    y_pp = 2 * C * math.sin(theta0) * math.sin(amp) * 1e3
    # 1 kHz samples a 1.67 Hz swing finely: the sampled extreme misses by < 1e-5 relative.
    assert_allclose([m.x_range_mm, m.y_range_mm], [x_pp, y_pp], rtol=1e-4)
    # Mean of sin(theta0 + A sin wt) over whole periods is sin(theta0) J0(A), exactly for
    # uniform samples of a periodic function (the rectangle rule is spectrally accurate).
    x_mean = C * math.sin(theta0) * j0(amp) * 1e3
    y_mean = -C * math.cos(theta0) * j0(amp) * 1e3
    assert_allclose([m.x_mean_mm, m.y_mean_mm], [x_mean, y_mean], rtol=1e-6)
    assert_allclose(m.mean_angle_deg, 30.0, atol=1e-6)  # symmetric swing about theta0
    # On the wall throughout: r = c exactly.
    assert_allclose([m.r_mean_over_c, m.r_max_over_c], [1.0, 1.0], rtol=1e-12)
    assert m.r_std_over_c < 1e-12
    assert m.contact_fraction == 1.0
    assert_allclose(m.arc_span_deg, 30.0, atol=0.05)  # 2 A, turning points sampled to 0.01°
    # The robust amplitude is the 1-99 % spread: within 1 % of the peak-to-peak range here.
    assert_allclose(m.amplitude_over_c, max(x_pp, y_pp) * 1e-3 / C, rtol=0.01)
    assert_allclose(m.revolutions, 10.0, rtol=1e-3)  # last sample is one step short of 6 s
    assert m.samples == t.size
    assert_allclose(m.duration_s, t[-1] - t[0])
    assert m.clearance == C and m.rpm == RPM


def test_radial_statistics_of_an_off_centre_circle():
    t = times(1000.0, 10)
    # A circle of radius 0.4 c about the centre: r = 0.4 c everywhere.
    m = trajectory_metrics(t, *circle(t, radius=0.4 * C), clearance=C, rpm=RPM)
    assert_allclose([m.r_mean_over_c, m.r_max_over_c], [0.4, 0.4], rtol=1e-12)
    assert_allclose([m.x_range_mm, m.y_range_mm], [0.8 * C * 1e3] * 2, rtol=1e-4)
    assert_allclose([m.x_mean_mm, m.y_mean_mm], [0.0, 0.0], atol=1e-12)
    assert m.contact_fraction == 0.0
    assert m.arc_span_deg == 0.0
    assert m.angular_span_deg > 359.0


@pytest.mark.parametrize(
    ("x", "y", "angle"),
    [(0.0, -1.0, 0.0), (1.0, 0.0, 90.0), (-1.0, 0.0, -90.0), (1.0, -1.0, 45.0)],
)
def test_mean_angle_is_measured_from_the_bottom_positive_to_the_right(x, y, angle):
    t = times(200.0, 2)
    rng = np.random.default_rng(0)
    xs = 0.9 * C * x / math.hypot(x, y) + 1e-3 * C * rng.standard_normal(t.size)
    ys = 0.9 * C * y / math.hypot(x, y) + 1e-3 * C * rng.standard_normal(t.size)
    m = trajectory_metrics(t, xs, ys, clearance=C, rpm=RPM)
    assert_allclose(m.mean_angle_deg, angle, atol=0.1)


# --- contact and arc span --------------------------------------------------------------


def test_contact_fraction_geometric_and_explicit():
    t = times(1000.0, 4)
    half = t < t[-1] / 2
    r = np.where(half, 0.99 * C, 0.5 * C)
    x, y = r * np.sin(0.3), -r * np.cos(0.3)
    # r = 0.99 c is within the default 2 % tolerance of the wall, 0.5 c is not.
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert_allclose(m.contact_fraction, np.mean(half), atol=1e-12)
    # A tighter tolerance puts nothing in contact.
    assert (
        trajectory_metrics(t, x, y, clearance=C, rpm=RPM, contact_tol=0.005).contact_fraction == 0
    )
    # An explicit contact array overrides the geometric test.
    flags = np.zeros(t.size, dtype=bool)
    flags[: t.size // 4] = True
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM, contact=flags)
    assert_allclose(m.contact_fraction, 0.25, atol=1e-3)
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM, contact=flags.astype(int))
    assert_allclose(m.contact_fraction, 0.25, atol=1e-3)


@pytest.mark.parametrize("centre_deg", [0.0, 180.0, 60.0])
def test_arc_span_handles_wrap_around(centre_deg):
    # A ±10° swing centred at the bottom (angles -10..10) or at the top (170..190, where atan2
    # wraps at ±180°) spans 20°, not 340°.
    t = times(1000.0, 5)
    m = trajectory_metrics(t, *arc_swing(t, centre_deg, 10.0), clearance=C, rpm=RPM)
    assert_allclose(m.arc_span_deg, 20.0, atol=0.05)
    assert_allclose(m.angular_span_deg, 20.0, atol=0.05)


# --- spectrum: whirl frequency, direction, forward/backward energy ------------------------


@pytest.mark.parametrize(
    ("frequency", "sense", "direction"),
    [(F_ROT, -1, "forward"), (2.3, -1, "forward"), (3.7, +1, "backward"), (F_ROT, +1, "backward")],
)
def test_whirl_frequency_and_direction_of_a_circle(frequency, sense, direction):
    t = times(500.0, 10)
    x, y = circle(t, frequency=frequency, sense=sense, noise=0.01)
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    bin_width = 1.0 / (t[-1] - t[0])  # FFT resolution, Hz
    assert abs(m.whirl_frequency_hz - frequency) < bin_width
    assert m.whirl_direction == direction
    # Clockwise (forward) energy sits at negative frequencies of x + i y.
    if direction == "forward":
        assert m.forward_backward_ratio > 100.0
    else:
        assert m.forward_backward_ratio < 0.01


def test_whirl_frequency_is_refined_between_bins():
    # 2.3 Hz over 6 s falls 0.8 bins off a bin centre; interpolation gets within 0.1 bin.
    t = times(500.0, 10)
    m = trajectory_metrics(t, *circle(t, frequency=2.3), clearance=C, rpm=RPM)
    assert abs(m.whirl_frequency_hz - 2.3) < 0.1 / (t[-1] - t[0])


def test_back_and_forth_motion_has_no_direction_and_balanced_energy():
    t = times(1000.0, 10)
    m = trajectory_metrics(t, *arc_swing(t, noise=0.005), clearance=C, rpm=RPM)
    assert m.whirl_direction == "none"
    assert_allclose(m.whirl_frequency_hz, F_ROT, rtol=0.01)
    assert_allclose(m.forward_backward_ratio, 1.0, rtol=0.05)


def test_non_uniform_sampling_is_resampled():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 6.0, 6000))
    x, y = circle(t, frequency=2.3, sense=-1)
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert abs(m.whirl_frequency_hz - 2.3) < 1.0 / 6.0
    assert m.whirl_direction == "forward"
    assert_allclose(m.r_mean_over_c, 1.0, rtol=1e-9)


def test_no_motion_gives_undefined_spectral_measures():
    t = times(200.0, 3)
    m = trajectory_metrics(t, np.full(t.size, 0.1 * C), np.zeros(t.size), clearance=C, rpm=RPM)
    assert math.isnan(m.whirl_frequency_hz) and math.isnan(m.forward_backward_ratio)
    assert m.whirl_direction == "none"
    assert m.x_range_mm == 0.0 and m.self_crossings_per_rev == 0.0
    assert m.mean_angle_deg == 90.0  # (0.1 c, 0): the right-hand side
    d = m.to_dict()
    assert d["whirl_frequency_hz"] is None and d["forward_backward_ratio"] is None


# --- self-crossings ------------------------------------------------------------------------


@pytest.mark.parametrize("fs", [200.0, 1000.0])
def test_figure_eight_crosses_itself_once_per_cycle(fs):
    t = times(fs, 20)
    m = trajectory_metrics(t, *figure_eight(t), clearance=C, rpm=RPM)
    # One node per figure-of-eight; a window may start at a node pass and miss it, hence 0.15.
    assert_allclose(m.self_crossings_per_cycle, 1.0, atol=0.15)
    assert_allclose(m.self_crossings_per_rev, 1.0, atol=0.15)
    assert_allclose(m.cycle_revs, 1.0, atol=0.02)


def test_slow_figure_eight_counts_over_its_whole_period():
    # An 8 traced once every two revolutions: one crossing per cycle, half a crossing per rev.
    t = times(500.0, 20)
    m = trajectory_metrics(t, *figure_eight(t, omega=OMEGA / 2), clearance=C, rpm=RPM)
    assert_allclose(m.cycle_revs, 2.0, atol=0.05)
    assert_allclose(m.self_crossings_per_cycle, 1.0, atol=0.15)
    assert_allclose(m.self_crossings_per_rev, 0.5, atol=0.08)


def test_tall_figure_eight_uses_the_fundamental_period():
    # The vertical (2x) component dominates the spectrum; the window is still one 8.
    t = times(500.0, 20)
    x, y = figure_eight(t, a=0.06 * C, b=0.12 * C)
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert_allclose(m.whirl_frequency_hz, 2 * F_ROT, rtol=0.01)
    assert_allclose(m.self_crossings_per_cycle, 1.0, atol=0.15)


@pytest.mark.parametrize(
    "path",
    [
        lambda t: arc_swing(t, noise=0.01),
        lambda t: circle(t, noise=0.01),
        lambda t: circle(t, frequency=2.7 * F_ROT, sense=1, noise=0.01),
    ],
    ids=["noisy arc swing", "forward whirl", "backward whirl at 2.7x"],
)
def test_retraced_paths_do_not_cross_themselves(path):
    t = times(1000.0, 10)
    m = trajectory_metrics(t, *path(t), clearance=C, rpm=RPM)
    assert m.self_crossings_per_cycle == 0.0


def test_crossing_count_does_not_grow_with_duration():
    short, long = times(1000.0, 10), times(1000.0, 40)
    m10 = trajectory_metrics(short, *figure_eight(short), clearance=C, rpm=RPM)
    m40 = trajectory_metrics(long, *figure_eight(long), clearance=C, rpm=RPM)
    # The whole-path count would be about 16 times larger for 4 times the record.
    assert_allclose(m40.self_crossings_per_rev, m10.self_crossings_per_rev, atol=0.15)


# --- transient and validation --------------------------------------------------------------


def test_mean_angle_of_the_centre_is_zero_not_180():
    t = times(200.0, 2)
    zeros = np.zeros(t.size)
    assert trajectory_metrics(t, zeros, zeros, clearance=C, rpm=RPM).mean_angle_deg == 0.0


def test_transient_is_discarded():
    t = times(500.0, 12)
    start = t < 2.0
    x, y = circle(t, radius=0.8 * C)
    x = np.where(start, x, 0.2 * C)
    y = np.where(start, y, -0.1 * C)
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM, transient=2.0)
    assert m.x_range_mm == 0.0 and m.y_range_mm == 0.0
    assert_allclose([m.x_mean_mm, m.y_mean_mm], [0.2 * C * 1e3, -0.1 * C * 1e3])
    assert m.samples == np.count_nonzero(~start)
    assert_allclose(m.revolutions, (t[-1] - 2.0) * F_ROT, rtol=1e-9)
    full = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert_allclose(full.x_range_mm, 1.6 * C * 1e3, rtol=1e-3)



# The ranges are the extremes of every sample in the window, the first and the last included:
# signals whose extremes sit exactly on those samples catch a window that loses either end
# (dropping the first sample, or the last 5 %, once passed the whole suite).
_T_EXACT = np.arange(400) * 0.0078125  # 2⁻⁷ s steps: t − t[0] and the transient are exact


@pytest.mark.parametrize("transient", [0.0, 0.5, 1.0])
def test_range_of_a_ramp_spans_the_first_and_last_samples_of_the_window(transient):
    t = _T_EXACT
    x = 1e-4 * t  # rises from the window's first sample to its last
    y = -2e-4 * t  # falls
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM, transient=transient)
    first = int(np.argmax(t - t[0] >= transient))  # the sample at exactly the transient is kept
    assert t[first] - t[0] == transient
    assert m.samples == t.size - first
    assert m.x_range_mm == (x[-1] - x[first]) * 1e3
    assert m.y_range_mm == (y[first] - y[-1]) * 1e3


@pytest.mark.parametrize("where", ["first", "last"])
def test_a_single_spike_on_an_end_sample_is_the_range(where):
    t = _T_EXACT
    transient = 0.5
    first = int(np.argmax(t - t[0] >= transient))
    x = np.zeros_like(t)
    y = np.full_like(t, -0.5 * C)
    x[first if where == "first" else -1] = 0.3 * C
    y[first if where == "first" else -1] = -0.9 * C
    m = trajectory_metrics(t, x, y, clearance=C, rpm=RPM, transient=transient)
    assert m.x_range_mm == 0.3 * C * 1e3
    assert m.y_range_mm == 0.4 * C * 1e3
    # a spike in the discarded transient is not in the range
    x[first - 1] = 0.9 * C
    assert trajectory_metrics(t, x, y, clearance=C, rpm=RPM, transient=transient).x_range_mm == (
        0.3 * C * 1e3
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(x=np.zeros(99)), "same shape"),
        (dict(x=np.zeros((10, 10))), "one-dimensional"),
        (dict(y=np.r_[np.zeros(50), np.nan, np.zeros(49)]), "non-finite"),
        (dict(t=np.r_[np.arange(50.0), np.arange(50.0)] * 0.01), "strictly increasing"),
        (dict(t=np.zeros(100)), "strictly increasing"),
        (dict(transient=0.95), "samples remain"),
        (dict(transient=-1.0), "transient"),
        (dict(clearance=0.0), "clearance"),
        (dict(clearance=float("nan")), "clearance"),
        (dict(rpm=-100.0), "rpm"),
        (dict(contact=np.zeros(10, dtype=bool)), "shape of t"),
        (dict(contact=np.full(100, 0.5)), "boolean"),
        (dict(contact_tol=1.0), "contact_tol"),
    ],
)
def test_invalid_input_raises_a_clear_error(kwargs, message):
    args = dict(t=np.arange(100) * 0.01, x=np.zeros(100), y=np.zeros(100), clearance=C, rpm=RPM)
    args.update(kwargs)
    t, x, y = args.pop("t"), args.pop("x"), args.pop("y")
    with pytest.raises(ValueError, match=message):
        trajectory_metrics(t, x, y, **args)


def test_to_dict_is_json_safe_and_complete():
    t = times(500.0, 5)
    m = trajectory_metrics(t, *figure_eight(t), clearance=C, rpm=RPM)
    d = m.to_dict()
    text = json.dumps(d, allow_nan=False)  # raises on NaN or inf
    assert json.loads(text) == d
    assert set(d) == set(TrajectoryMetrics.__dataclass_fields__)
    assert isinstance(d["samples"], int) and isinstance(d["whirl_direction"], str)
    assert all(isinstance(v, (float, int, str)) for v in d.values())


# --- CSV reading -------------------------------------------------------------------------


def write(tmp_path, text, name="run.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_csv_with_mm_header_is_converted_to_metres(tmp_path):
    path = write(tmp_path, "t_s,x_mm,y_mm\n0.0,0.5,-1.0\n0.01,0.6,-1.1\n0.02,0.7,-1.2\n")
    t, x, y = read_trajectory_csv(path)
    assert_allclose(t, [0.0, 0.01, 0.02])
    assert_allclose(x, [0.5e-3, 0.6e-3, 0.7e-3], rtol=1e-12)
    assert_allclose(y, [-1.0e-3, -1.1e-3, -1.2e-3], rtol=1e-12)


def test_csv_header_without_units_is_si(tmp_path):
    t, x, y = read_trajectory_csv(write(tmp_path, "time,x,y\n0,0.001,0\n1,0.002,0\n"))
    assert_allclose(x, [0.001, 0.002])
    assert_allclose(t, [0.0, 1.0])


def test_csv_without_header_is_si(tmp_path):
    t, x, y = read_trajectory_csv(write(tmp_path, "# laser run 3\n0,1e-4,2e-4\n\n0.5,3e-4,4e-4\n"))
    assert_allclose(np.c_[t, x, y], [[0.0, 1e-4, 2e-4], [0.5, 3e-4, 4e-4]])


def test_csv_bracketed_units_reordered_and_extra_columns(tmp_path):
    text = "y [mm];status;t [ms];x (um)\n1.0;ok;0;500\n2.0;ok;10;600\n"
    t, x, y = read_trajectory_csv(write(tmp_path, text))
    assert_allclose(t, [0.0, 0.01], rtol=1e-12)
    assert_allclose(x, [0.5e-3, 0.6e-3], rtol=1e-12)
    assert_allclose(y, [1e-3, 2e-3], rtol=1e-12)


def test_csv_whitespace_separated(tmp_path):
    t, x, y = read_trajectory_csv(write(tmp_path, "t x_mm y_mm\n0 1 2\n1 3 4\n"))
    assert_allclose(y, [2e-3, 4e-3])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no data"),
        ("# only a comment\n", "no data"),
        ("t,x,y\n0,1,2\n1,abc,3\n", "line 3: not a number"),
        ("t,x,y\n0,1,2\n1,2\n", "line 3: expected 3 fields"),
        ("t,x_furlong_per_s,y\n0,1,2\n1,2,3\n", "unit"),
        ("t,x_kg,y\n0,1,2\n1,2,3\n", "unit"),
        ("t,x,z\n0,1,2\n1,2,3\n", "no column for y"),
        ("0,1,2,3\n1,2,3,4\n", "expected 3 columns"),
        ("t,x,y\n0,1,2\n", "at least two data rows"),
        ("t,x,x\n0,1,2\n1,2,3\n", "twice"),
    ],
)
def test_bad_csv_files_raise_clear_errors(tmp_path, text, message):
    with pytest.raises(ValueError, match=message):
        read_trajectory_csv(write(tmp_path, text))


def test_missing_csv_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_trajectory_csv(tmp_path / "absent.csv")


def test_csv_round_trip_into_metrics(tmp_path):
    t = times(500.0, 4)
    x, y = arc_swing(t)
    rows = "\n".join(
        f"{a:.6f},{b * 1e3:.9f},{c * 1e3:.9f}" for a, b, c in zip(t, x, y, strict=True)
    )
    path = write(tmp_path, "t_s,x_mm,y_mm\n" + rows + "\n")
    from_file = trajectory_metrics(*read_trajectory_csv(path), clearance=C, rpm=RPM)
    direct = trajectory_metrics(t, x, y, clearance=C, rpm=RPM)
    assert_allclose(from_file.x_range_mm, direct.x_range_mm, rtol=1e-6)  # 9 decimals of mm
