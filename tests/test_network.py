"""Routing (eq. 2, Fig. 7), gait targets (Fig. 3) and one controller step (protocol §4)."""

import numpy as np
import pytest

from cpgctl.config import ARCHITECTURES, load, load_run
from cpgctl.neuro.controller import PhaseController
from cpgctl.neuro.matsuoka import matsuoka_derivative
from cpgctl.neuro.modulation import Modulation
from cpgctl.neuro.routing import joint_index, leg_sensors, routing_matrix, sensor_index, unbound_joints
from cpgctl.neuro.targets import gait_events, targets

# ----------------------------------------------------------------------------- routing


def test_proposed_routes_every_sensor_equally():
    w = routing_matrix(load("architecture", "proposed"))
    assert w.shape == (18, 12)
    np.testing.assert_allclose(w, 1 / 18)


def selected(w):
    return {j: int(np.flatnonzero(w[:, j])[0]) for j in range(12)}


def test_self_sense_selects_own_leg():
    sel = selected(routing_matrix(load("architecture", "self-sense")))
    for k in range(1, 7):
        assert sel[joint_index("coxa", k)] == sensor_index("back", k)
        assert sel[joint_index("femur", k)] == sensor_index("touch", k)


def test_circ_sense_selects_neighbour():
    neighbour = {1: 5, 2: 1, 3: 4, 4: 6, 5: 3, 6: 2}
    w = routing_matrix(load("architecture", "circ-sense"))
    assert (w.sum(axis=0) == 1).all() and ((w == 0) | (w == 1)).all()
    sel = selected(w)
    for k, s in neighbour.items():
        assert sel[joint_index("coxa", k)] == sensor_index("back", s)
        assert sel[joint_index("femur", k)] == sensor_index("touch", s)


@pytest.mark.parametrize("arch, legs", [("proposed", []), ("self-sense", [6]), ("circ-sense", [4])])
def test_cutting_leg_6_unbinds(arch, legs):
    unbound = unbound_joints(routing_matrix(load("architecture", arch)), leg_sensors(6))
    expected = sorted(joint_index(kind, k) for k in legs for kind in ("coxa", "femur"))
    assert list(unbound) == expected


# ----------------------------------------------------------------------------- gaits


def swing_onsets(gait_name):
    """Cycle fraction at which each leg's femur lift event starts (its swing onset)."""
    ev = gait_events(load("gait", gait_name))
    return {k: ev.start_f[joint_index("femur", k)] for k in range(1, 7)}


def test_tripod_groups_in_antiphase():
    on = swing_onsets("tripod")
    assert on[1] == on[6] == on[3]
    assert on[2] == on[5] == on[4]
    assert (on[2] - on[1]) % 1 == pytest.approx(0.5)
    t = np.arange(223) * 0.01
    d_e, d_f = targets(gait_events(load("gait", "tripod")), t)
    for j in range(12):  # every event lasts 1/6 of the cycle (protocol §2)
        assert d_e[:, j].sum() == pytest.approx(223 / 6, abs=1.5)
        assert d_f[:, j].sum() == pytest.approx(223 / 6, abs=1.5)
    # groups share targets exactly, and the two groups are shifted by half a cycle
    ev = gait_events(load("gait", "tripod"))
    t = (np.arange(600) + 0.5) / 600 * ev.period  # sample mid-bins, away from event edges
    d_e, d_f = targets(ev, t)
    d_e_half, d_f_half = targets(ev, t + ev.period / 2)
    for group in ([1, 6, 3], [2, 5, 4]):
        for kind in ("coxa", "femur"):
            cols = [joint_index(kind, k) for k in group]
            assert (d_e[:, cols] == d_e[:, cols[:1]]).all() and (d_f[:, cols] == d_f[:, cols[:1]]).all()
    for kind in ("coxa", "femur"):
        a, b = joint_index(kind, 1), joint_index(kind, 2)
        np.testing.assert_array_equal(d_e_half[:, a], d_e[:, b])
        np.testing.assert_array_equal(d_f_half[:, a], d_f[:, b])


def test_ripple_one_leg_at_a_time_in_order():
    on = swing_onsets("ripple")
    order = sorted(on, key=lambda k: on[k])
    assert order == [3, 2, 6, 4, 1, 5]
    assert np.allclose(np.diff(sorted(on.values())), 1 / 6)
    ev = gait_events(load("gait", "ripple"))
    phase = np.linspace(0, 1, 600, endpoint=False)
    lifting = ((phase[:, None] - ev.start_f[6:]) % 1) < ((ev.end_f[6:] - ev.start_f[6:]) % 1)
    assert lifting.sum(axis=1).max() == 1  # never two legs lifting at once


def test_caterpillar_one_contralateral_pair_at_a_time():
    on = swing_onsets("caterpillar")
    assert on[3] == on[4] and on[1] == on[2] and on[5] == on[6]
    assert sorted({on[3], on[1], on[5]}) == [on[3], on[1], on[5]]  # order {3,4}, {1,2}, {5,6}
    assert (on[1] - on[3]) % 1 == pytest.approx(1 / 3) and (on[5] - on[1]) % 1 == pytest.approx(1 / 3)


def test_events_follow_spec_windows():
    ev = gait_events(load("gait", "tripod"))
    # leg 1 swings over [0, 1/2): lift, protract, descend; retract in the middle third of stance
    assert ev.start_f[6] == 0 and ev.end_f[6] == pytest.approx(1 / 6)
    assert ev.start_f[0] == pytest.approx(1 / 6) and ev.end_f[0] == pytest.approx(2 / 6)
    assert ev.start_e[6] == pytest.approx(2 / 6) and ev.end_e[6] == pytest.approx(3 / 6)
    assert ev.start_e[0] == pytest.approx(4 / 6) and ev.end_e[0] == pytest.approx(5 / 6)


def test_gait_event_override(tmp_path):
    import yaml

    data = load("gait", "tripod").model_dump()
    data["events"] = [{"joint": "coxa(2)", "direction": "e", "start": 0.1, "end": 0.2}]
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data))
    ev = gait_events(load("gait", path))
    assert (ev.start_e[1], ev.end_e[1]) == (0.1, 0.2)


# ----------------------------------------------------------------------------- controller step


def reference_step(ctrl, x, d_e, d_f, eta):
    """A plain per-neuron loop of protocol §4 steps 2-4, written independently of the vectorised code."""
    s, net, dt, w = ctrl.state.member(0), ctrl.net, ctrl.net.dt, ctrl.w[0]
    mod = Modulation.from_config(load("modulation", "phantomx"))
    a_sens = np.zeros((18, 12))
    for i in range(18):
        for j in range(12):
            a_sens[i, j] = np.exp(-net.eps_sensory * np.sum((s.y_sens[i] - s.m_sens[i, j]) ** 2))
    c = np.array([sum(w[i, j] * a_sens[i, j] for i in range(18)) for j in range(12)])
    a_e = np.array([np.exp(-net.eps_motor * np.sum((s.y_mot[j] - s.m_e[j]) ** 2)) for j in range(12)])
    a_f = np.array([np.exp(-net.eps_motor * np.sum((s.y_mot[j] - s.m_f[j]) ** 2)) for j in range(12)])
    a = np.zeros(12)
    for j in range(12):
        ext = a_e[j] if j < 6 else max(a_e[j] - x[j - 6], 0.0)  # eq. (5): touch(k) inhibits femur(k)
        a[j] = ext * mod.sigma_e[j] + a_f[j] * mod.sigma_f[j]
    nu = np.array([
        a[j] * (1 - min(mod.theta1 * abs(mod.p_rest[j] - s.p[j]), 1)) + mod.theta2 * (mod.p_rest[j] - s.p[j])
        for j in range(12)
    ])
    y_sens = np.array([s.y_sens[i] + dt * matsuoka_derivative(s.y_sens[i], x[i], net.matsuoka) for i in range(18)])
    y_mot = np.array([s.y_mot[j] + dt * matsuoka_derivative(s.y_mot[j], c[j], net.matsuoka) for j in range(12)])
    m_sens = s.m_sens.copy()
    for i in range(18):
        for j in range(12):
            m_sens[i, j] += dt * eta * d_e[j] * (s.y_sens[i] - s.m_sens[i, j])
    m_e = np.array([s.m_e[j] + dt * eta * d_e[j] * (s.y_mot[j] - s.m_e[j]) for j in range(12)])
    m_f = np.array([s.m_f[j] + dt * eta * d_f[j] * (s.y_mot[j] - s.m_f[j]) for j in range(12)])
    p = s.p + mod.gain * nu
    return dict(a_sens=a_sens, c=c, a_e=a_e, a_f=a_f, a=a, nu=nu,
                y_sens=y_sens, y_mot=y_mot, m_sens=m_sens, m_e=m_e, m_f=m_f, p=p)


@pytest.mark.parametrize("arch", ARCHITECTURES)
def test_vectorised_step_equals_reference_loop(arch):
    run = load_run(architecture=arch)
    ctrl = PhaseController.from_run(run, seed=4)
    rng = np.random.default_rng(1)
    ctrl.state.y_sens[0] = rng.normal(0, 0.3, (18, 4))
    ctrl.state.y_mot[0] = rng.normal(0, 0.3, (12, 4))
    ctrl.state.p[0] = rng.normal(0, 30, 12)
    for _ in range(5):
        x = rng.integers(0, 2, 18).astype(float)
        d_e, d_f = rng.integers(0, 2, 12).astype(float), rng.integers(0, 2, 12).astype(float)
        ref = reference_step(ctrl, x, d_e, d_f, 1.0)
        rec = ctrl.step(x, d_e, d_f, 1.0)
        for name in ("a_sens", "c", "a_e", "a_f", "a", "nu"):
            np.testing.assert_allclose(getattr(rec, name)[0], ref[name], rtol=1e-12, atol=1e-14, err_msg=name)
        for name in ("y_sens", "y_mot", "m_sens", "m_e", "m_f", "p"):
            np.testing.assert_allclose(getattr(ctrl.state, name)[0], ref[name], rtol=1e-12, atol=1e-14, err_msg=name)


def run_steps(seed, n=300):
    run = load_run()
    ctrl = PhaseController.from_run(run, seed=seed)
    rng = np.random.default_rng(99)
    out = []
    for t in range(n):
        x = (rng.random(18) < 0.5).astype(float)
        d_e, d_f = targets(gait_events(run.gait), t * 0.01)
        rec = ctrl.step(x, d_e, d_f, 1.0)
        out.append(rec.p[0].copy())  # the record is overwritten by the next step
    return np.array(out), ctrl


def test_step_is_deterministic_and_finite():
    p1, c1 = run_steps(seed=3)
    p2, c2 = run_steps(seed=3)
    p3, _ = run_steps(seed=4)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(c1.state.m_sens, c2.state.m_sens)
    assert not np.array_equal(p1, p3)
    assert np.isfinite(p1).all() and c1.is_finite().all()


WEIGHTS = ("m_sens", "m_e", "m_f")


@pytest.mark.parametrize("eta", [0.0, 1.0])
def test_weights_move_only_while_learning(eta):
    ctrl = PhaseController.from_run(load_run())
    before = {name: getattr(ctrl.state, name).copy() for name in WEIGHTS}
    for _ in range(3):  # every target on: with eta > 0 each weight is pulled towards its CPG state
        ctrl.step(np.ones(18), np.ones(12), np.ones(12), eta)
    for name in WEIGHTS:
        moved = not np.array_equal(getattr(ctrl.state, name), before[name])
        assert moved == (eta > 0), name


def test_touch_inhibits_femur_extension_only():
    mod = Modulation.from_config(load("modulation", "phantomx"))
    from cpgctl.neuro.modulation import phase_control

    a_e, a_f = np.full(12, 0.8), np.zeros(12)
    free = phase_control(a_e, a_f, np.zeros(6), mod)
    touching = phase_control(a_e, a_f, np.ones(6), mod)
    np.testing.assert_allclose(touching[:6], free[:6])  # coxa unaffected
    np.testing.assert_allclose(touching[6:], 0.0)  # femur descent stopped at touch-down
    lifted = phase_control(np.zeros(12), np.full(12, 0.8), np.ones(6), mod)
    assert (lifted[6:] < 0).all()  # the flexor (lift) is never inhibited
