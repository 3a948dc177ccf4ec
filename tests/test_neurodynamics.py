"""The paper's facts about its building blocks: Matsuoka CPG (eq. 7-10), RBF and the periodic
Grossberg rule (eq. 1, Appendix Theorem 1)."""

import numpy as np
import pytest

from cpgctl.config import EtaConfig, MatsuokaConfig
from cpgctl.neuro.grossberg import eta_at, grossberg_step
from cpgctl.neuro.matsuoka import euler_step, matsuoka_derivative, period, rising_crossings, simulate, uv
from cpgctl.neuro.rbf import phi

P = MatsuokaConfig()
DT = 0.01


def limit_cycle(steps=20000, settle=5000):
    y = simulate(np.array([0.1, 0.0, 0.0, 0.0]), np.zeros(steps), P, DT)
    return y[settle:]


def test_intrinsic_period_is_2_22_s():
    y = limit_cycle()
    u, _ = uv(y)
    assert period(u, DT) == pytest.approx(2.22, abs=0.01)


def test_derivative_matches_equations_7_to_10():
    y = np.array([0.3, -0.2, 0.1, 0.05])
    c = 0.9
    u1, u2, v1, v2 = y
    h = lambda q: max(q, 0.0)
    expected = [
        (-u1 - h(u2) * P.alpha - v1 * P.beta + 1) / P.gamma,
        (-u2 - h(u1) * P.alpha - v2 * P.beta + 1 + h(c - P.lambda1) * P.lambda2) / P.gamma,
        (h(u1) - v1) / P.tau,
        (h(u2) - v2) / P.tau,
    ]
    np.testing.assert_allclose(matsuoka_derivative(y, c, P), expected, rtol=1e-12)


def phase_drift(input_period: float, cycles: int = 100) -> np.ndarray:
    """Phase (in cycles) of the CPG relative to a square wave input, at each input cycle."""
    settle = 40
    n = int(round((settle + cycles) * input_period / DT))
    t = np.arange(n) * DT
    c = ((t % input_period) < input_period / 2).astype(float)
    y = simulate(np.array([0.1, 0.0, 0.0, 0.0]), c, P, DT)
    u, _ = uv(y[:-1])
    crossings = rising_crossings(u, DT)
    crossings = crossings[crossings > settle * input_period]
    # the CPG's phase relative to the input cycle, unwrapped (in cycles)
    return np.unwrap(2 * np.pi * (crossings % input_period) / input_period) / (2 * np.pi)


def test_locks_to_square_wave_near_intrinsic_period():
    lag = phase_drift(2.23)
    assert len(lag) >= 99  # one CPG cycle per input cycle
    assert abs(lag[-1] - lag[0]) < 0.02  # phase drift ~0 over 100 cycles


def test_does_not_lock_far_from_intrinsic_period():
    """Arnold tongue (footnote 1): a 2.0 s input is outside it; the phase keeps slipping."""
    lag = phase_drift(2.0)
    assert abs(lag[-1] - lag[0]) > 1.0  # slips by whole cycles over 100 input cycles


def test_rbf_activation():
    m = np.array([0.1, 0.2, 0.3, 0.4])
    assert phi(m, m, 12.0) == pytest.approx(1.0)
    y = m + np.array([0.1, 0, 0, 0])
    assert phi(y, m, 4.0) == pytest.approx(np.exp(-4 * 0.01))
    # broadcasting: (18, 1, 4) against (18, 12, 4)
    assert phi(np.zeros((18, 1, 4)), np.zeros((18, 12, 4)), 12.0).shape == (18, 12)


def test_grossberg_converges_to_segment_centroid():
    """Theorem 1: with decaying eta, m converges to the centroid of the sampled segment y([a, b])."""
    # The theorem's setting: a CPG on its limit cycle, sampled commensurably with its period
    # (a finite sample set Y0): one sampled cycle of the settled oscillator, repeated.
    n_cycle = int(round(period(uv(limit_cycle())[0], DT) / DT))
    assert n_cycle == 222
    y = np.tile(limit_cycle()[-n_cycle:], (300, 1))
    a, b = 40, 77  # window of 1/6 cycle, in steps within each cycle
    k = np.arange(len(y)) % n_cycle
    d = ((k >= a) & (k < b)).astype(float)
    m = np.array([0.5, -0.5, 0.5, 0.5])
    schedule = EtaConfig(kind="decaying", eta0=1.0, tau=10.0)
    for t in range(len(y)):
        m = grossberg_step(m, y[t], d[t], eta_at(schedule, t * DT), DT)
    centroid = y[-n_cycle:][a:b].mean(axis=0)
    np.testing.assert_allclose(m, centroid, atol=0.01)
    # and the trained neuron peaks inside its window
    act = phi(y[-n_cycle:], m, 4.0)
    assert a <= int(np.argmax(act)) < b
    assert act.max() > 0.99


def test_grossberg_without_target_does_not_move():
    m = np.ones((12, 4))
    np.testing.assert_array_equal(grossberg_step(m, np.zeros((12, 4)), np.zeros(12), 1.0, DT), m)


def test_eta_schedules():
    assert eta_at(EtaConfig(), 123.0) == 1.0
    dec = EtaConfig(kind="decaying", eta0=2.0, tau=10.0)
    assert eta_at(dec, 0.0) == 2.0 and eta_at(dec, 10.0) == 1.0


def test_euler_step_is_explicit():
    y = np.array([0.2, 0.1, 0.05, 0.0])
    np.testing.assert_allclose(euler_step(y, 0.0, P, DT), y + DT * matsuoka_derivative(y, 0.0, P))
