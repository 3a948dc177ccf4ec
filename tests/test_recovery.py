"""Recovery judged on the cycle (issue 12, item 1): metrics.cycle_recovery_time on synthetic traces."""

import numpy as np
import pytest

from cpgctl.analysis import metrics

DT, T, T_SHIFT, TH = 0.01, 2.23, 10.0, 5.0
P = 223  # samples in one gait period: round(2.23 / 0.01)


def trace(duration=40.0):
    time = np.arange(int(round(duration / DT))) * DT
    return time, np.zeros_like(time)


def rec(error, time):
    return metrics.cycle_recovery_time(error, time, T_SHIFT, TH, T)


def test_zero_error_recovers_at_once():
    time, e = trace()
    assert rec(e, time) == 0.0


def test_never_below_is_nan():
    time, e = trace()
    e[time >= T_SHIFT] = 10.0
    assert np.isnan(rec(e, time))


def test_dip_in_the_last_samples_only_is_not_recovered():
    time, e = trace()
    e[time >= T_SHIFT] = 10.0
    e[-50:] = 0.0  # the per-step error is below 5 at the end: the old definition calls it recovered
    assert np.isfinite(metrics.recovery_time(e, time, T_SHIFT, TH))
    assert np.isnan(rec(e, time))
    e[-(P - 10):] = 0.0  # below on the cycle at the end, but for less than one period: not yet recovered
    assert np.isnan(rec(e, time))


def test_drop_at_a_known_sample_recovers_at_a_known_time():
    """Error 10 from the shift to sample k, then 0: the RMS over the last P samples is
    10 sqrt(m / P) with m of them still at 10; below 5 once m < P / 4, i.e. m <= 55, first at
    sample k + P - 1 - 55 = k + 167."""
    time, e = trace()
    k = 2000
    e[(time >= T_SHIFT) & (np.arange(len(time)) < k)] = 10.0
    expected = time[k + 167] - T_SHIFT
    assert rec(e, time) == pytest.approx(expected, abs=1e-9)
    # off by one sample either way, or another window length, gives another time
    for wrong in (time[k + 166] - T_SHIFT, time[k + 168] - T_SHIFT, time[k] - T_SHIFT):
        assert rec(e, time) != pytest.approx(wrong, abs=1e-9)
    assert metrics.cycle_recovery_time(e, time, T_SHIFT, TH, 2 * T) == pytest.approx(time[k + 2 * P - 1 - 111] - T_SHIFT)


def test_window_is_one_period_not_one_sample():
    """An oscillating error whose cycle RMS is below the threshold recovers, although half of its
    samples are above it (per-step: never)."""
    time, e = trace()
    after = time >= T_SHIFT
    e[after] = 6.0 * np.abs(np.sin(np.pi * (time[after] - T_SHIFT) / T))  # RMS 6 / sqrt(2) = 4.24
    e[after & (time < 20.0)] = 20.0
    assert np.isnan(metrics.recovery_time(e, time, T_SHIFT, TH))
    r = rec(e, time)
    assert 10.0 < r < 10.0 + T


def test_a_later_excursion_resets_recovery():
    time, e = trace()
    e[(time >= T_SHIFT) & (time < 15.0)] = 10.0
    first = rec(e, time)
    e[3000:3100] = 30.0  # t = 30.00 .. 30.99 s; over a period 30 sqrt(100 / 223) = 20 deg RMS
    # below again once at most 6 of those samples are in the window (30 sqrt(6 / 223) = 4.9): sample 3316
    assert rec(e, time) > first and rec(e, time) == pytest.approx(time[3316] - T_SHIFT, abs=1e-9)


def test_scenario_summary_uses_the_cycle_definition():
    from cpgctl.config import load, load_run
    from cpgctl.engine.evaluate import scenario_summary

    time, e = trace(150.0)
    sc = load("scenario", "phase-shift")
    e[time >= sc.t_shift] = 10.0
    e[-50:] = 0.0
    s = scenario_summary(e, time, sc, load_run(), "complete", [])
    assert np.isnan(s.recovery_time)
