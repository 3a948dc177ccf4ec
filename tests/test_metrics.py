"""Every metric of the report pinned by cases worked out on paper.

Each array here is short and hand-made; the expected number is written as its arithmetic, so that
an off-by-one, a missing wrap, a factor of 2 or a 1 % scale error in a metric fails one test.
"""

import json

import numpy as np
import pytest

from cpgctl.analysis import metrics
from cpgctl.neuro import matsuoka
from cpgctl.neuro.matsuoka import period, rising_crossings
from cpgctl.analysis.summary import sensory_targets

DT = 0.01


def times(n, dt=DT):
    return np.arange(n) * dt


def quat_z(deg):
    """Rotation about the world z axis, (w, x, y, z)."""
    h = np.radians(deg) / 2
    return np.array([np.cos(h), 0.0, 0.0, np.sin(h)])


def quat_y(deg):
    h = np.radians(deg) / 2
    return np.array([np.cos(h), 0.0, np.sin(h), 0.0])


def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def contact_train(n, downs, stance):
    """(n,) contact: on for ``stance`` samples from each touch-down index in ``downs``, off elsewhere."""
    c = np.zeros(n)
    for d in downs:
        c[d : d + stance] = 1.0
    return c


# --------------------------------------------------------------------------- overlap
def test_target_windows_leave_out_windows_cut_by_the_record_edges():
    d = np.array([1, 1, 0, 0, 1, 1, 1, 0, 1, 0, 1, 1])
    assert metrics.target_windows(d) == [(4, 7), (8, 9)]  # [0, 2) and [10, 12) touch the edges
    assert metrics.target_windows(np.zeros(5)) == []
    assert metrics.target_windows(np.ones(5)) == []


def test_overlap_is_the_peak_in_each_complete_window():
    time = times(10)
    d = np.zeros((10, 2))
    d[2:5, 0] = 1  # neuron 0: one window starting at row 2
    d[6:8, 1] = 1  # neuron 1: one window starting at row 6
    a = np.zeros((10, 2))
    a[:, 0] = [0.9, 0, 0.2, 0.7, 0.4, 0.95, 0, 0, 0, 0]  # peaks outside the window do not count
    a[:, 1] = [0, 0, 0, 0, 0, 0, 0.3, 0.6, 0.99, 0]
    t, neuron, peak = metrics.overlap(a, d, time)
    np.testing.assert_allclose(t, [0.02, 0.06])
    np.testing.assert_array_equal(neuron, [0, 1])
    np.testing.assert_allclose(peak, [0.7, 0.6])


def test_overlap_range_takes_windows_starting_in_the_last_seconds():
    # one neuron, windows of 2 rows starting every 10 rows (0.1 s), peaks 0.1, 0.2, ... 0.9
    time = times(100)
    d = np.zeros((100, 1))
    a = np.zeros((100, 1))
    for k in range(1, 10):
        d[10 * k : 10 * k + 2] = 1
        a[10 * k] = k / 10
    # time[-1] = 0.99: windows starting at t >= 0.99 - 0.35 = 0.64 are those at 0.7, 0.8, 0.9
    assert metrics.overlap_range(a, d, time, last=0.35) == pytest.approx((0.7, 0.9))
    assert metrics.overlap_range(a, d, time, last=10.0) == pytest.approx((0.1, 0.9))  # longer than the log


def test_overlap_range_edge_cases_are_nan():
    time = times(20)
    none = metrics.overlap_range(np.ones((20, 1)), np.zeros((20, 1)), time)
    assert np.isnan(none).all()  # no complete target window
    assert np.isnan(metrics.overlap_range(np.zeros((0, 1)), np.zeros((0, 1)), np.zeros(0))).all()  # empty log
    d = np.zeros((20, 1))
    d[5:8] = d[12:15] = 1
    a = np.full((20, 1), 0.5)
    a[6] = np.nan  # a diverged log: NaN must not read as a good overlap
    assert np.isnan(metrics.overlap_range(a, d, time)).all()


def test_sensory_targets_give_every_sensor_the_extensor_targets():
    d_e = np.arange(6.0).reshape(2, 3)
    s = sensory_targets(d_e)
    assert s.shape == (2, 18, 3)
    np.testing.assert_array_equal(s[:, 17], d_e)


# --------------------------------------------------------------------------- walking
def test_tail_holds_the_last_seconds_or_the_whole_short_log():
    time = times(10, 0.5)  # 0 .. 4.5 s
    np.testing.assert_array_equal(np.flatnonzero(metrics.tail(time, 1.0)), [7, 8, 9])
    assert metrics.tail(time, 100.0).all()
    assert len(metrics.tail(np.zeros(0), 1.0)) == 0


def test_net_speed_of_a_known_path():
    # 3-4-5 triangle in the last 10 s (at 0.1 s steps), after an earlier excursion that must not count
    time = times(201, 0.1)  # 0 .. 20 s
    pos = np.zeros((201, 3))
    pos[:100, 0] = np.linspace(0, 50, 100)  # fast, but before the window
    pos[100:, :2] = pos[99, :2] + np.linspace(0, 1, 101)[:, None] * [3.0, 4.0]
    assert metrics.net_speed(pos, time, last=10.0) == pytest.approx(5.0 / 10.0)
    out_and_back = np.c_[np.r_[np.linspace(0, 1, 101), np.linspace(1, 0, 100)], np.zeros((201, 2))]
    assert metrics.net_speed(out_and_back, time, last=20.0) == pytest.approx(0.0)


def test_forward_speed_is_signed_along_the_heading():
    time = times(101, 0.1)  # 10 s
    pos = np.zeros((101, 3))
    pos[:, 1] = -0.05 * time  # moving along -y
    north = np.full(101, 90.0)  # ... while facing +y: walking backward
    assert metrics.forward_speed(pos, north, time, last=100.0) == pytest.approx(-0.05)
    assert metrics.forward_speed(pos, -north, time, last=100.0) == pytest.approx(0.05)
    # a heading wobbling across 0/360 is 0 on average (a linear mean would say 180: backward)
    east = np.where(np.arange(101) % 2, 359.0, 1.0)
    pos = np.c_[0.05 * time, np.zeros((101, 2))]
    assert metrics.forward_speed(pos, east, time, last=100.0) == pytest.approx(0.05)


def test_rates_of_fewer_than_two_samples_are_nan():
    one = np.zeros((1, 3))
    assert np.isnan(metrics.net_speed(one, np.zeros(1)))
    assert np.isnan(metrics.forward_speed(one, np.zeros(1), np.zeros(1)))
    assert np.isnan(metrics.net_speed(np.zeros((0, 3)), np.zeros(0)))
    assert np.isnan(metrics.straightness(one, np.zeros(1), 1.0))
    assert np.isnan(metrics.turn(np.zeros(0), np.zeros(0)))


def test_yaw_from_known_quaternions():
    for deg in (0.0, 30.0, 170.0, -90.0):
        assert metrics.yaw_deg(quat_z(deg)) == pytest.approx(deg)
    assert metrics.yaw_deg(quat_z(180.0)) == pytest.approx(180.0)  # in (-180, 180]
    # pitched 25 deg nose-down after turning 60 deg: the x axis still points at 60 deg in the plane
    assert metrics.yaw_deg(quat_mul(quat_z(60.0), quat_y(25.0))) == pytest.approx(60.0)
    batch = np.stack([quat_z(10.0), quat_z(-20.0)])[None]  # (1, 2, 4)
    np.testing.assert_allclose(metrics.yaw_deg(batch), [[10.0, -20.0]])


def test_turn_unwraps_across_180():
    time = times(5, 1.0)
    yaw = np.array([170.0, 175.0, 180.0, -175.0, -170.0])  # +20 deg through the +-180 cut
    assert metrics.turn(yaw, time, last=10.0) == pytest.approx(20.0)
    assert metrics.turn(yaw, time, last=1.0) == pytest.approx(5.0)  # the last two samples


def test_straightness_of_a_known_zigzag():
    # sampled once a cycle (P = 1 s) the path zig-zags: (0,0) (1,1) (2,0) (3,1) (4,0), each leg sqrt(2)
    period_s = 1.0
    time = times(401)  # 4 s at 0.01
    x = time.copy()
    y = np.abs(((time + 1) % 2) - 1)  # triangle wave, 1 at odd seconds, 0 at even
    y += 0.3 * np.sin(2 * np.pi * time / period_s)  # sway inside a stride, 0 at the samples
    pos = np.c_[x, y, np.zeros_like(x)]
    assert metrics.straightness(pos, time, period_s, last=10.0) == pytest.approx(4.0 / (4 * np.sqrt(2)))
    line = np.c_[time, np.zeros((401, 2))]
    assert metrics.straightness(line, time, period_s, last=10.0) == pytest.approx(1.0)
    assert np.isnan(metrics.straightness(np.zeros((401, 3)), time, period_s))  # no path at all


# --------------------------------------------------------------------------- foot contacts
def test_touchdowns_need_min_swing_off_the_ground():
    n = 100
    c = np.ones(n)
    c[:20] = 0  # off from the start for 0.2 s: touch-down at row 20 (the first event)
    c[40:43] = 0  # 3 rows of chatter: no step
    c[60:70] = 0  # exactly min_swing = 0.1 s off: a step at row 70
    c[80:89] = 0  # 0.09 s: no step
    (downs,) = metrics.touchdowns(c[:, None], times(n), min_swing=0.1)
    np.testing.assert_allclose(downs, [0.20, 0.70])
    (all_downs,) = metrics.touchdowns(c[:, None], times(n), min_swing=0.0)
    np.testing.assert_allclose(all_downs, [0.20, 0.43, 0.70, 0.89])


def test_circular_mean_and_difference_wrap():
    assert metrics.circ_diff_deg(350.0, 10.0) == pytest.approx(20.0)
    assert metrics.circ_diff_deg(10.0, 350.0) == pytest.approx(20.0)
    assert metrics.circ_diff_deg(0.0, 180.0) == pytest.approx(180.0)
    assert metrics.circ_diff_deg(725.0, 0.0) == pytest.approx(5.0)
    assert metrics.circ_diff_deg(30.0, 100.0) == pytest.approx(70.0)
    assert metrics.circ_mean_deg(np.array([10.0, 20.0, 30.0])) == pytest.approx(20.0)
    assert metrics.circ_diff_deg(metrics.circ_mean_deg(np.array([350.0, 20.0])), 5.0) == pytest.approx(0.0, abs=1e-9)
    assert metrics.circ_mean_deg(np.array([-90.0])) == pytest.approx(270.0)  # in [0, 360)


def test_contact_phases_of_trains_a_known_angle_apart():
    # every leg steps once a second (stance 0.4 s, swing 0.6 s); leg 1 touches down at 0.5 + n s
    n = 1000  # 10 s
    offsets = [0.0, 0.25, 0.5, 0.75, -0.25, 0.1]  # seconds after leg 1 -> 0, 90, 180, 270, 270, 36 deg
    contact = np.stack([contact_train(n, [int(round(100 * (0.5 + o + k))) for k in range(-1, 11)], 40)
                        for o in offsets], axis=1)
    phases = metrics.contact_phases(contact, times(n), ref_leg=0, last=100.0)
    np.testing.assert_allclose(phases, [0.0, 90.0, 180.0, 270.0, 270.0, 36.0], atol=1e-6)
    # relative to leg 2 every phase moves back by 90 deg
    np.testing.assert_allclose(metrics.contact_phases(contact, times(n), ref_leg=1, last=100.0),
                               [270.0, 0.0, 90.0, 180.0, 180.0, 306.0], atol=1e-6)
    contact[:, 5] = 1.0  # leg 6 never lifts: no touch-down, NaN
    assert np.isnan(metrics.contact_phases(contact, times(n), last=100.0)[5])


def test_contact_phases_count_a_touchdown_whose_swing_began_before_the_window():
    # the window of the last 4 s starts at 5.99 - 4 = 1.99 s; leg 1 lifts at 1.5 s and touches down
    # at 2.0 s, so its swing began before the window, and again at 3, 4, 5 s: strides [2,3) [3,4) [4,5).
    # leg 2 touches down at 2.25 s (90 deg), 3.5 s and 4.5 s (180 deg).
    n = 600
    ref = contact_train(n, [100, 200, 300, 400, 500], 50)
    other = contact_train(n, [125, 225, 350, 450], 50)
    phases = metrics.contact_phases(np.stack([ref, other], axis=1), times(n), last=4.0)
    # circular mean of 90, 180, 180: the angle of (0, 1) + 2 (-1, 0); without the 2.0 s touch-down
    # the first stride is lost and the mean would read 180
    np.testing.assert_allclose(phases, [0.0, np.degrees(np.arctan2(1.0, -2.0))], atol=1e-6)


def test_resultant_length_of_known_angles():
    assert metrics.resultant_length(np.array([40.0, 40.0, 40.0])) == pytest.approx(1.0)
    assert metrics.resultant_length(np.array([0.0, 180.0])) == pytest.approx(0.0, abs=1e-12)  # they cancel
    assert metrics.resultant_length(np.array([0.0, 90.0])) == pytest.approx(np.sqrt(2) / 2)  # |(1, 1)| / 2
    assert metrics.resultant_length(np.array([350.0, 10.0])) == pytest.approx(np.cos(np.radians(10.0)))  # across 0
    assert metrics.resultant_length(np.array([0.0, 120.0, 240.0])) == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(metrics.resultant_length(np.zeros(0)))


def stepping_legs():
    """Six hand-made legs over 11 s (rows 0..1099), gait period T = 1 s (100 rows), leg 1 the reference.

    leg 1 touches down at rows 50 + 100 m (m = 0..10): 11 steps in 11 cycles, strides [50 + 100 m, 150 + 100 m)
    for m = 0..9 complete; leg 2 at 75 + 100 m: 90 deg; leg 3 twice a stride, at 50 + 100 m and 75 + 100 m
    (0 and 90 deg, stance 0.1 s): 22 steps; leg 4 never lifts; leg 5 at 90 + 100 m +- 5 rows (+ for even
    m): 144 +- 18 deg; leg 6 at 50 + 100 m +- 10 rows: 36 deg and (40 + 100 m, in stride m - 1) 324 deg.
    """
    n = 1100
    jitter5 = [90 + 100 * m + (5 if m % 2 == 0 else -5) for m in range(11)]
    jitter10 = [50 + 100 * m + (10 if m % 2 == 0 else -10) for m in range(11)]
    legs = [contact_train(n, [50 + 100 * m for m in range(11)], 40),
            contact_train(n, [75 + 100 * m for m in range(11)], 40),
            contact_train(n, [d + 100 * m for m in range(11) for d in (50, 75)], 10),
            np.ones(n), contact_train(n, jitter5, 40), contact_train(n, jitter10, 40)]
    return np.stack(legs, axis=1), times(n)


def test_steps_per_cycle_and_phase_concentration_of_hand_made_legs():
    contact, time = stepping_legs()
    steps = metrics.steps_per_cycle(contact, time, period=1.0, last=100.0)
    np.testing.assert_allclose(steps, [11 / 11, 11 / 11, 22 / 11, 0 / 11, 11 / 11, 11 / 11])
    r = metrics.phase_concentration(contact, time, last=100.0)
    # leg 3: 10 x 0 deg and 10 x 90 deg; leg 5: 5 x 144 + 18 and 5 x 144 - 18; leg 6: 5 x 36 and 5 x 324
    np.testing.assert_allclose(r[[0, 1, 2, 4, 5]], [1.0, 1.0, abs(10 + 10j) / 20, np.cos(np.radians(18.0)),
                                                    np.cos(np.radians(36.0))])
    assert np.isnan(r[3])  # no touch-down: no phase
    phases = metrics.contact_phases(contact, time, last=100.0)
    np.testing.assert_allclose(phases[[0, 1, 2, 4]], [0.0, 90.0, 45.0, 144.0], atol=1e-9)
    assert metrics.circ_diff_deg(phases[5], 0.0) == pytest.approx(0.0, abs=1e-9)  # 36 and 324 mean 0, not 180
    np.testing.assert_array_equal(metrics.clean_legs(steps, r), [True, True, False, False, True, False])


def test_the_gait_phase_error_is_over_the_clean_legs_only():
    contact, time = stepping_legs()
    steps = metrics.steps_per_cycle(contact, time, period=1.0, last=100.0)
    phases = metrics.contact_phases(contact, time, last=100.0)
    clean = metrics.clean_legs(steps, metrics.phase_concentration(contact, time, last=100.0))
    # the prescribed phases: legs 3 and 6 sit exactly on their mean phase (45, 0), yet double-step / jitter
    # (leg 1's target 350 deg is 10 deg from its 0 across the wrap)
    target = np.array([350.0, 100.0, 45.0, 0.0, 124.0, 0.0])
    assert metrics.gait_phase_error(phases, target, clean) == pytest.approx((10 + 10 + 20) / 3)  # legs 1, 2, 5
    keep = np.array([True, True, True, False, True, True])  # every leg that has a phase: 3 and 6 hide
    assert metrics.gait_phase_error(phases, target, keep) == pytest.approx((10 + 10 + 0 + 20 + 0) / 5)
    assert np.isnan(metrics.gait_phase_error(phases, target, np.zeros(6, bool)))  # no clean leg


def test_clean_legs_bounds():
    steps = np.array([0.9, 1.1, 0.89, 1.11, 1.0, np.nan, 1.0])
    r = np.array([0.9, 0.9, 1.0, 1.0, 0.89, 1.0, np.nan])
    np.testing.assert_array_equal(metrics.clean_legs(steps, r), [True, True, False, False, False, False, False])


def test_steps_per_cycle_count_whole_cycles_at_the_end():
    # 10 s (rows 0..999) and T = 1.5 s: 6 whole cycles, the last 900 rows [100, 1000)
    n = 1000
    a = contact_train(n, [100 + 150 * m for m in range(6)], 50)  # a step on the window's first row
    b = contact_train(n, [99 + 150 * m for m in range(7)], 50)  # one row before it, and one on the last row
    c = contact_train(n, [60 + 100 * m for m in range(10)], 50)  # once a second: 160 .. 960 in the window
    contact = np.stack([a, b, c], axis=1)
    np.testing.assert_allclose(metrics.steps_per_cycle(contact, times(n), 1.5, last=100.0), [6 / 6, 6 / 6, 9 / 6])
    # the last 4.005 s hold rows 599..999 (4.01 s): 2 whole cycles, rows [700, 1000)
    np.testing.assert_allclose(metrics.steps_per_cycle(contact, times(n), 1.5, last=4.005), [2 / 2, 2 / 2, 3 / 2])
    assert np.isnan(metrics.steps_per_cycle(contact[:140], times(140), 1.5)).all()  # 1.4 s: no whole cycle
    assert np.isnan(metrics.steps_per_cycle(np.zeros((0, 3)), np.zeros(0), 1.5)).all()


def test_group_spread_across_the_wrap():
    phases = np.array([355.0, 90.0, 10.0, 0.0, 270.0, 5.0])
    assert metrics.group_spread(phases, [0, 2, 5]) == pytest.approx(15.0)  # 355 vs 10, not 345
    assert metrics.group_spread(phases, [1, 4]) == pytest.approx(180.0)
    assert metrics.group_spread(phases, [3]) == 0.0


def test_target_phases_of_a_gait():
    tripod = {1: 0.0, 6: 0.0, 3: 0.0, 2: 0.5, 5: 0.5, 4: 0.5}
    np.testing.assert_allclose(metrics.target_phases(tripod), [0, 180, 0, 180, 180, 0])
    skew = {1: 0.8, 2: 0.05, 3: 0.8, 4: 0.3, 5: 0.55, 6: 0.8}  # leg 2 starts 0.25 of a cycle after leg 1
    np.testing.assert_allclose(metrics.target_phases(skew), [0, 90, 0, 180, 270, 0])
    np.testing.assert_allclose(metrics.target_phases(skew, ref_leg=2), [270, 0, 270, 90, 180, 270])


def test_gait_phase_error_is_the_mean_wrapped_difference():
    assert metrics.gait_phase_error(np.array([10.0, 350.0, 90.0]), np.array([0.0, 0.0, 0.0])) == pytest.approx(
        (10 + 10 + 90) / 3)
    assert metrics.gait_phase_error(np.array([10.0, 350.0, 90.0]), np.array([0.0, 0.0, 0.0]),
                                    np.array([False, True, False])) == pytest.approx(10.0)


def test_duty_factor():
    n = 1000
    c = np.stack([contact_train(n, range(0, n, 100), 60), np.r_[np.zeros(500), np.ones(500)]], axis=1)
    np.testing.assert_allclose(metrics.duty_factor(c, times(n), last=100.0), [0.6, 0.5])
    np.testing.assert_allclose(metrics.duty_factor(c, times(n), last=3.995), [0.6, 1.0])  # rows 600 .. 999
    assert np.isnan(metrics.duty_factor(np.zeros((0, 6)), np.zeros(0))).all()


# --------------------------------------------------------------------------- synchronisation
def test_shift_steps_rounds():
    assert metrics.shift_steps(0.5575, 0.01) == 56  # 55.75 steps
    assert metrics.shift_steps(0.03, 0.01) == 3


def test_shifted_reference_by_index_arithmetic():
    n = 12
    time = times(n)
    p_ref = np.c_[np.arange(n), 10 * np.arange(n)].astype(float)  # row i holds i
    out = metrics.shifted_reference(p_ref, time, t_shift=0.05, delta=0.03, dt=DT)
    np.testing.assert_array_equal(out[:, 0], [0, 1, 2, 3, 4, 2, 3, 4, 5, 6, 7, 8])  # from row 5: row i - 3
    np.testing.assert_array_equal(out[:, 1], 10 * out[:, 0])
    early = metrics.shifted_reference(p_ref, time, t_shift=0.01, delta=0.03, dt=DT)
    np.testing.assert_array_equal(early[:, 0], [0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8])  # held at row 0


def test_pose_error_is_rms_over_the_chosen_joints():
    p = np.zeros((2, 4))
    target = np.array([[3.0, 100.0, 4.0, 100.0], [0.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(metrics.pose_error(p, target, [0, 2]), [np.sqrt((9 + 16) / 2), 0.0])


def test_recovery_time_from_the_sample_the_error_drops():
    time = times(50, 0.1)  # 0 .. 4.9 s
    error = np.zeros(50)
    error[5:8] = 9.0  # before t_shift: does not count
    error[10:25] = 9.0  # from t_shift = 1.0 s to row 24
    error[25] = 4.999
    assert metrics.recovery_time(error, time, t_shift=1.0, threshold=5.0) == pytest.approx(2.5 - 1.0)
    error[25] = 5.0  # at the threshold is not below
    assert metrics.recovery_time(error, time, t_shift=1.0, threshold=5.0) == pytest.approx(2.6 - 1.0)
    assert metrics.recovery_time(np.zeros(50), time, t_shift=1.0, threshold=5.0) == 0.0
    error[-1] = 9.0  # above at the end: never recovers
    assert np.isnan(metrics.recovery_time(error, time, t_shift=1.0, threshold=5.0))


def test_recovery_time_edge_cases_are_nan():
    time = times(50, 0.1)
    error = np.zeros(50)
    error[30] = np.nan  # a diverged stretch is not "below the threshold"
    assert metrics.recovery_time(error, time, t_shift=1.0, threshold=5.0) == pytest.approx(3.1 - 1.0)
    assert np.isnan(metrics.recovery_time(np.zeros(50), time, t_shift=10.0, threshold=5.0))  # log too short


def test_mean_last():
    time = times(10, 1.0)
    values = np.arange(10.0)
    assert metrics.mean_last(values, time, last=2.0) == pytest.approx((7 + 8 + 9) / 3)
    assert metrics.mean_last(values, time, last=100.0) == pytest.approx(4.5)
    assert np.isnan(metrics.mean_last(np.zeros(0), np.zeros(0)))


# --------------------------------------------------------------------------- binding
def circle(p):
    """A sampled limit cycle of p points on the unit circle in (u1, u2), (p, 4)."""
    a = 2 * np.pi * np.arange(p) / p
    return np.c_[np.cos(a), np.sin(a), np.zeros(p), np.zeros(p)]


def test_cycle_of_is_the_last_period():
    y = np.arange(40.0).reshape(10, 4)
    np.testing.assert_array_equal(metrics.cycle_of(y, 3), y[7:])


def test_binding_phases_find_the_nearest_cycle_point():
    cycle = circle(8)
    weights = np.stack([1.1 * cycle[2], cycle[5] + [0.05, -0.05, 0.3, 0.0], cycle[0]])
    np.testing.assert_allclose(metrics.binding_phases(weights, cycle), [2 / 8, 5 / 8, 0.0])


def test_count_segments_joins_groups_across_the_wrap():
    assert metrics.count_segments(np.array([0.1, 0.12, 0.5, 0.52])) == 2
    assert metrics.count_segments(np.array([0.98, 0.01, 0.5])) == 2  # 0.98 and 0.01 are 0.03 apart
    assert metrics.count_segments(np.array([0.99, 0.02, 0.01, 0.98])) == 1
    assert metrics.count_segments(np.arange(6) / 6) == 6  # ripple: six segments
    assert metrics.count_segments(np.array([0.0, 1 / 3, 2 / 3, 1.0])) == 3  # 1.0 is 0.0
    assert metrics.count_segments(np.array([0.2, 0.3]), tolerance=0.05) == 2
    assert metrics.count_segments(np.array([0.2, 0.3]), tolerance=0.15) == 1
    assert metrics.count_segments(np.array([0.4])) == 1
    assert metrics.count_segments(np.zeros(0)) == 0


def test_cosine_similarity_and_groups():
    w = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 3.0], [1.0, 1.0]])
    sim = metrics.cosine_similarity(w)
    np.testing.assert_allclose(sim[0], [1.0, 1.0, 0.0, 1 / np.sqrt(2)])
    np.testing.assert_allclose(np.diag(sim), 1.0)
    within, between = metrics.group_similarity(sim, [[0, 1], [2, 3]])
    assert within == pytest.approx((1.0 + 1 / np.sqrt(2)) / 2)
    assert between == pytest.approx((0.0 + 1 / np.sqrt(2) + 0.0 + 1 / np.sqrt(2)) / 4)


# --------------------------------------------------------------------------- periods (matsuoka)
def test_rising_crossings_are_interpolated():
    np.testing.assert_allclose(rising_crossings(np.array([-1.0, 1.0, -1.0, 3.0]), 0.1), [0.05, 0.2 + 0.025])
    assert len(rising_crossings(np.array([1.0, -1.0, -2.0]), 0.1)) == 0


def test_period_of_a_square_wave_of_known_period_and_phase():
    t = times(1000)  # 10 s
    square = np.where(((t - 0.3) % 1.25) < 0.625, 1.0, -1.0)  # period 1.25 s, rising at 0.3 + 1.25 n
    np.testing.assert_allclose(rising_crossings(square, DT)[:3], [0.3 - DT / 2, 1.55 - DT / 2, 2.8 - DT / 2])
    assert period(square, DT) == pytest.approx(1.25)
    assert period(square + 7.0, DT) == pytest.approx(1.25)  # offset removed
    assert np.isnan(period(square[:150], DT))  # one crossing only
    uneven = np.full(600, -1.0)
    for rise in (50, 150, 300, 450):  # rising at 0.5, 1.5, 3.0, 4.5 s: periods 1.0, 1.5, 1.5
        uneven[rise : rise + 40] = 1.0
    assert period(uneven, DT) == pytest.approx(4.0 / 3.0)


def test_cpg_periods_from_u2_minus_u1():
    t = times(1000)
    y = np.zeros((1000, 2, 4))
    y[:, 0, 1] = np.sin(2 * np.pi * t / 2.0)  # U = u2 - u1 of period 2 s
    y[:, 1, 0] = -np.sin(2 * np.pi * t / 2.5)  # period 2.5 s, through u1
    np.testing.assert_allclose(matsuoka.cpg_periods(y, DT), [2.0, 2.5], rtol=1e-3)


# --------------------------------------------------------------------------- the training summary
def test_train_summary_of_a_hand_made_log_round_trips_json():
    from cpgctl.config import load_run
    from cpgctl.analysis.summary import TrainSummary, format_train_summary, train_summary

    n = 1000  # 10 s at 0.01
    time = times(n)
    d = np.zeros((n, 12))
    d[100:150] = 1  # one complete window per neuron, starting at 1.0 s
    a = np.zeros((n, 12))
    a[120] = np.linspace(0.5, 0.6, 12)  # peaks 0.5 .. 0.6
    tripod = [0.0, 0.5, 0.0, 0.5, 0.5, 0.0]  # swing starts: legs {1,6,3} and {2,5,4} half a stride apart
    # touch-downs at rows 30 + 100 k and 80 + 100 k (k = 0..9), after 0.3 s off the ground at the start
    contact = np.stack([contact_train(n, [30 + int(100 * (o + k)) for k in range(10)], 50) for o in tripod], axis=1)
    arrays = {
        "time": time, "sensory_rbf/a": np.repeat(a[:, None, :], 18, axis=1), "motor_rbf/a_e": a,
        "motor_rbf/a_f": 0.5 * a, "targets/d_e": d, "targets/d_f": d, "robot/contact": contact,
        "robot/base_pos": np.c_[0.1 * time, np.zeros(n), np.full(n, 0.1)],
        "robot/quat": np.tile(quat_z(0.0), (n, 1)),
    }
    config = json.loads(load_run(gait="tripod").to_json())
    config["gait"]["period"] = 1.0  # the period of the hand-made log
    s = train_summary(arrays, config, last=20.0)
    assert s.duration == pytest.approx(10.0)
    assert (s.overlap["sensory"].min, s.overlap["sensory"].max) == pytest.approx((0.5, 0.6))
    assert (s.overlap["flexor"].min, s.overlap["flexor"].max) == pytest.approx((0.25, 0.3))
    assert s.net_speed == pytest.approx(0.1) and s.forward_speed == pytest.approx(0.1)
    assert s.straightness == pytest.approx(1.0) and s.heading_change == pytest.approx(0.0)
    assert s.torso_height == pytest.approx(0.1)
    np.testing.assert_allclose(s.contact_phases, [0, 180, 0, 180, 180, 0], atol=1e-6)
    assert s.gait_phase_error == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(s.duty_factor, [0.5, 0.47, 0.5, 0.47, 0.47, 0.5])  # [980, 1000): 30 rows cut
    np.testing.assert_allclose(s.steps_per_cycle, 10 / 10)
    np.testing.assert_allclose(s.phase_concentration, 1.0)
    assert s.clean_legs == [True] * 6 and s.steps_cleanly
    assert s.gait_phase_error_all_legs == pytest.approx(0.0, abs=1e-6)
    assert s.tripod_spread == pytest.approx(0.0, abs=1e-6) and s.tripod_antiphase == pytest.approx(180.0)
    flat = json.loads(s.to_json())
    assert flat["overlap_extensor_min"] == pytest.approx(0.5) and flat["net_speed"] == pytest.approx(0.1)
    assert TrainSummary.from_json(s.to_json()) == s
    assert "steps cleanly (0.9..1.1 steps per cycle, R >= 0.9): yes" in format_train_summary(s, "tripod")

    # leg 3 double-steps around its tripod phase: at 15 + 100 k and 45 + 100 k (306 and 54 deg in leg 1's
    # strides [30 + 100 k, 130 + 100 k)), so its mean phase is right (0 deg) and the all-leg error 0
    arrays["robot/contact"] = contact.copy()
    arrays["robot/contact"][:, 2] = contact_train(n, [d + 100 * k for k in range(10) for d in (15, 45)], 15)
    s = train_summary(arrays, config, last=20.0)
    np.testing.assert_allclose(s.steps_per_cycle, [1, 1, 20 / 10, 1, 1, 1])
    assert s.phase_concentration[2] == pytest.approx(np.cos(np.radians(54.0)))
    assert s.clean_legs == [True, True, False, True, True, True] and not s.steps_cleanly
    assert s.contact_phases[2] == pytest.approx(0.0, abs=1e-6) and s.gait_phase_error_all_legs == pytest.approx(0.0, abs=1e-6)
    assert s.gait_phase_error == pytest.approx(0.0, abs=1e-6)  # over the five clean legs
    lines = format_train_summary(s, "tripod")
    assert "steps cleanly (0.9..1.1 steps per cycle, R >= 0.9): no (leg 3: 2.00 steps/cycle, R 0.59)" in lines


# --------------------------------------------------------------------------- the report's rows
def test_claims_over_seeds_and_their_table():
    from cpgctl.studies.reproduce import Claim, aggregate, claims_table

    seeds = [[Claim("walks", "walks", 8.0, "cm/s", True), Claim("poor", "poor", 2.0, "cm/s", None)],
             [Claim("walks", "walks", 4.0, "cm/s", False), Claim("poor", "poor", 3.0, "cm/s", None)]]
    walks, poor = aggregate(seeds)
    assert (walks.mean, walks.std, walks.rate) == (6.0, 2.0, "1/2")
    assert poor.rate is None and walks.first == seeds[0][0]
    assert claims_table([walks, poor], 2)[2:] == ["| walks | walks | 6 ± 2 cm/s | 1/2 |",
                                                  "| poor | poor | 2.5 ± 0.5 cm/s | n/a |"]
    assert claims_table(aggregate(seeds[1:]), 1)[2:] == ["| walks | walks | 4 cm/s | **no** |",
                                                         "| poor | poor | 3 cm/s | n/a |"]
