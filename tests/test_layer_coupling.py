"""Per-layer coupling and the per-activation threshold of the network config (issue 12, item 2)."""

from dataclasses import dataclass

import numpy as np
import pytest

from cpgctl.config import ConfigError, MatsuokaConfig, NetworkConfig, load, load_run, validate
from cpgctl.neuro.controller import PhaseController, layer_coupling
from cpgctl.neuro.matsuoka import euler_step


def _steps(run, n=300, seed=3):
    """n controller steps under fixed random sensors; the list of records and the final state."""
    ctl = PhaseController.from_run(run)
    rng = np.random.default_rng(seed)
    recs = []
    for t in range(n):
        x = (rng.random(18) < 0.5).astype(float)
        d = np.zeros(12)
        d[t % 12] = 1.0
        rec = ctl.step(x[None], d[None], 1 - d[None], 1.0)
        recs.append(StepRecordCopy(c=rec.c[0].copy()))
    return recs, ctl.member_state(0)


@dataclass
class StepRecordCopy:
    c: np.ndarray  # (12,) the motor CPG input of one step (the controller's record is overwritten each step)


def activations(ctl):
    """a^sens (18, 12) and c (12,) of the single member at its current state, all sensors 0."""
    rec = ctl.activate(np.zeros((1, 18)))
    return rec.a_sens[0].copy(), rec.c[0].copy()


def _network(**fields):
    return validate("network", {**load("network", "paper").model_dump(), **fields}, "test")


def test_default_is_the_shared_paper_set():
    net = load("network", "paper")
    assert layer_coupling(net) is None and net.activation_threshold == 0.0
    assert net == NetworkConfig()


def test_per_layer_equal_to_shared_is_bit_for_bit_the_default():
    """The per-row path with both layers at the shared values gives the default run exactly."""
    base = load_run()
    same = base.model_copy(update={"network": _network(sensory_coupling={"lambda1": 0.5, "lambda2": 0.05},
                                                       motor_coupling={"lambda1": 0.5, "lambda2": 0.05})})
    assert layer_coupling(same.network) is not None
    r0, s0 = _steps(base)
    r1, s1 = _steps(same)
    assert np.array_equal(s0.y_sens, s1.y_sens) and np.array_equal(s0.y_mot, s1.y_mot)
    assert np.array_equal(s0.m_sens, s1.m_sens) and np.array_equal(s0.p, s1.p)
    assert all(np.array_equal(a.c, b.c) for a, b in zip(r0, r1))


def test_motor_coupling_changes_only_the_motor_layer():
    net = _network(motor_coupling={"lambda1": 0.0, "lambda2": 0.2})
    lam1, lam2 = layer_coupling(net)
    assert (lam1[:18] == 0.5).all() and (lam2[:18] == 0.05).all()
    assert (lam1[18:] == 0.0).all() and (lam2[18:] == 0.2).all()
    rng = np.random.default_rng(0)
    y, c = rng.normal(size=(30, 4)), rng.random(30)
    new = euler_step(y, c, net.matsuoka, 0.01, (lam1, lam2))
    paper, motor = net.matsuoka, MatsuokaConfig(lambda1=0.0, lambda2=0.2)
    np.testing.assert_allclose(new[:18], euler_step(y[:18], c[:18], paper, 0.01), rtol=0, atol=1e-15)
    np.testing.assert_allclose(new[18:], euler_step(y[18:], c[18:], motor, 0.01), rtol=0, atol=1e-15)


def test_sensory_coupling_left_out_keeps_the_shared_value():
    net = _network(sensory_coupling={"lambda2": 0.2})
    lam1, lam2 = layer_coupling(net)
    assert (lam1 == 0.5).all() and (lam2[:18] == 0.2).all() and (lam2[18:] == 0.05).all()


def test_activation_threshold_is_applied_to_each_activation_before_the_sum():
    run = load_run(architecture="proposed")
    theta = 0.5
    thr = run.model_copy(update={"network": _network(activation_threshold=theta)})
    ctl = PhaseController.from_run(thr)
    rng = np.random.default_rng(1)
    ctl.state.y_sens[0] = ctl.state.m_sens[0, :, 0, :] + 0.1 * rng.normal(size=(18, 4))  # some activations high
    a_sens, c = activations(ctl)
    assert (a_sens > theta).any() and (a_sens < theta).any()
    expected = (np.maximum(a_sens - theta, 0) / (1 - theta)).mean(axis=0)  # W = 1/M
    np.testing.assert_allclose(c, expected, rtol=1e-12)
    assert not np.allclose(c, a_sens.mean(axis=0))
    # a full coincident peak still gives c = 1
    ctl.state.y_sens[0] = ctl.state.m_sens[0, :, 0, :]
    assert activations(ctl)[1][0] == pytest.approx(1.0)


def test_invalid_values_are_rejected():
    with pytest.raises(ConfigError):
        _network(activation_threshold=1.0)
    with pytest.raises(ConfigError):
        _network(motor_coupling={"lambda2": -0.1})
    with pytest.raises(ConfigError):
        _network(motor_coupling={"lambda3": 0.1})
