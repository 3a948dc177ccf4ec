"""The closed loop in isolation (protocol §4), with a fake robot, a recording controller, drive and log
(the way dm_control's control_test.py mocks Physics and Task): the step order, what is logged at
step t, the disturbance hooks, divergence, and members that stop on their own."""

import numpy as np
import pytest

from cpgctl.neuro.controller import RECORD_SIZE, ControllerState, record_field
from cpgctl.engine.loop import CHECK_EVERY, Member, run_loop
from cpgctl.store.schema import STEP_SERIES

DT = 0.01


class Calls(list):
    def names(self):
        return [c[0] for c in self]


class FakePhysics:
    """Sensors and pose read k at the start of step k (k = physics steps done); flips from ``flip_at``."""

    def __init__(self, calls, n=1, flip_at=None):
        self.calls, self.n, self.flip_at = calls, n, flip_at or {}
        self.x = np.zeros((n, 18))
        self.pose = np.zeros((n, 25))
        self.done = np.zeros(n, dtype=int)

    def read(self):
        self.calls.append(("read",))
        self.x[...] = (self.done % 2)[:, None]  # sensors alternate 0, 1 with the member's step count
        self.pose[...] = self.done[:, None]

    def command(self, p_deg):
        self.calls.append(("command", p_deg.copy()))

    def step(self, members):
        self.calls.append(("step", None if members is None else list(members)))
        self.done[slice(None) if members is None else members] += 1

    def healthy(self):
        return np.array([self.done[b] < self.flip_at.get(b, 10**9) for b in range(self.n)])


class RecordingController:
    """Every state moves by +1 per update: p[t] = t, weights m[t] = t; the record holds the state at t."""

    def __init__(self, calls, n=1):
        self.calls = calls
        self.dt = np.full(n, DT)
        self.rec = np.zeros((n, RECORD_SIZE))
        self.p = np.zeros((n, 12))
        z = np.zeros
        self.state = ControllerState(y_sens=z((n, 18, 4)), m_sens=z((n, 18, 12, 4)), y_mot=z((n, 12, 4)),
                                     m_mot=z((n, 12, 2, 4)), p=self.p)

    def activate(self, x):
        self.calls.append(("activate", x.copy()))
        record_field(self.rec, "x")[...] = x
        record_field(self.rec, "p")[...] = self.p
        record_field(self.rec, "y")[...] = self.p[:, :1, None]

    def advance(self, d_e, d_f, eta):
        self.calls.append(("advance", d_e.copy(), eta.copy()))
        self.p += 1.0
        for a in (self.state.y_sens, self.state.m_sens, self.state.m_mot):
            a += 1.0

    def step(self, x, d_e, d_f, eta):  # as PhaseController.step: the activations at t, then the update
        self.activate(x)
        self.advance(d_e, d_f, eta)

    def stepper(self, x, d_e, d_f, eta):
        return lambda: self.step(x, d_e, d_f, eta)

    def member_state(self, b):
        return self.state.member(b).copy()

    def is_finite(self):
        return np.ones(len(self.p), dtype=bool)


class FakeDrive:
    def __init__(self, calls, n=1):
        self.calls = calls
        self.d = np.zeros((n, 24))
        self.d_e, self.d_f = self.d[:, :12], self.d[:, 12:]
        self.eta = np.ones(n)

    def at(self, t):
        self.calls.append(("drive", t))
        self.d[...] = t % 2


class FakeWriter:
    def __init__(self):
        self.blocks, self.rows = {}, []

    def extend(self, blocks):
        for name, block in blocks.items():
            self.blocks.setdefault(name, []).append(block)

    def append(self, row):
        self.rows.append({k: np.array(v, copy=True) for k, v in row.items()})

    def series(self, name):
        return np.concatenate(self.blocks[name])


class Recorder:
    """A disturbance that records its calls: cuts sensor 0 to 5.0, forces p[t+1] of joint 0 to -t."""

    def __init__(self, calls):
        self.calls = calls

    def sense(self, t, x):
        self.calls.append(("sense", t, x.copy()))
        x = x.copy()
        x[0] = 5.0
        return x

    def force(self, t, p):
        self.calls.append(("force", t, p.copy()))
        p[0] = -t


def make(n_steps, n=1, log_every=None, disturbance=None, flip_at=None, lengths=None):
    calls = Calls()
    writers = [FakeWriter() for _ in range(n)]
    members = [Member(writers[b], dict(STEP_SERIES), (lengths or [n_steps] * n)[b], log_every=log_every,
                      disturbance=disturbance(calls) if disturbance else None) for b in range(n)]
    physics, controller, drive = FakePhysics(calls, n, flip_at), RecordingController(calls, n), FakeDrive(calls, n)
    outcomes = run_loop(physics=physics, controller=controller, drive=drive, members=members)
    return calls, writers, outcomes, physics


def test_step_order_follows_spec_4():
    calls, _, _, _ = make(3)
    step = ["read", "drive", "activate", "advance", "command", "step"]
    assert calls.names() == step * 3


def test_disturbance_senses_before_the_controller_and_forces_after_it():
    calls, _, _, _ = make(3, disturbance=Recorder)
    step = ["read", "sense", "drive", "activate", "advance", "force", "command", "step"]
    assert calls.names() == step * 3
    for t in range(3):
        sense, activate, force, command = (c for c in calls[8 * t:8 * t + 8] if c[0] in ("sense", "activate", "force", "command"))
        assert sense[1] == t and force[1] == t
        np.testing.assert_array_equal(sense[2], np.full(18, t % 2))  # the robot's sensors at t
        assert activate[1][0, 0] == 5.0 and activate[1][0, 1] == t % 2  # the controller sees the disturbed ones
        assert force[2][1] == t + 1  # force sees p[t+1], after the update
        assert command[1][0, 0] == -t and command[1][0, 1] == t + 1  # the forced p[t+1] is what is commanded


def test_row_t_holds_the_values_at_the_start_of_step_t():
    _, (w,), (out,), _ = make(7, log_every=3)
    t = np.arange(7)
    np.testing.assert_array_equal(w.series("time"), t * DT)
    np.testing.assert_array_equal(w.series("control/p")[:, 0], t)  # p[t] before its update
    np.testing.assert_array_equal(w.series("sensory_cpg/y")[:, 0, 0], t)  # states before their update
    np.testing.assert_array_equal(w.series("sensors/x")[:, 0], t % 2)  # sensors read at the start of t
    np.testing.assert_array_equal(w.series("robot/q")[:, 0], t)  # pose before the physics step of t
    np.testing.assert_array_equal(w.series("targets/d_e")[:, 0], t % 2)
    # weights m[t] at t = 0, 3, 6 and m[7] after the final update
    assert [int(r["weights/step"]) for r in w.rows] == [0, 3, 6, 7]
    assert [float(r["weights/sensory_m"][0, 0, 0]) for r in w.rows] == [0, 3, 6, 7]
    assert out.status == "complete" and out.steps == 7 and out.final_state.p[0] == 7


def test_divergence_stops_a_member_at_the_next_check_and_the_others_go_on():
    n = CHECK_EVERY + 50
    calls, (w0, w1), (o0, o1), physics = make(n, n=2, log_every=10, flip_at={0: 30})
    assert o0.status == "diverged" and o0.steps == CHECK_EVERY + 1  # found at the check of step 100
    assert len(w0.series("time")) == CHECK_EVERY + 1
    assert int(w0.rows[-1]["weights/step"]) == CHECK_EVERY  # no final weight row
    assert o1.status == "complete" and o1.steps == n and len(w1.series("time")) == n
    stepped = [c[1] for c in calls if c[0] == "step"]
    assert stepped[CHECK_EVERY] is None and stepped[CHECK_EVERY + 1] == [1]  # then its physics stops
    assert physics.done.tolist() == [CHECK_EVERY + 1, n]


def test_members_of_different_lengths_stop_on_their_own():
    _, (w0, w1, w2), outs, _ = make(0, n=3, lengths=[5, 12, 8])
    assert [o.steps for o in outs] == [5, 12, 8] and all(o.status == "complete" for o in outs)
    for w, n in zip((w0, w1, w2), (5, 12, 8)):
        np.testing.assert_array_equal(w.series("control/p")[:, 0], np.arange(n))
    assert [float(o.final_state.p[0]) for o in outs] == [5, 12, 8]  # the state when the member stopped


def test_interrupt_keeps_the_rows_recorded_so_far():
    calls = Calls()
    w = FakeWriter()
    physics, controller, drive = FakePhysics(calls), RecordingController(calls), FakeDrive(calls)

    def stop_at(t):
        if t == 2:
            raise KeyboardInterrupt

    drive.at = lambda t, at=drive.at: (stop_at(t), at(t))
    with pytest.raises(KeyboardInterrupt):
        run_loop(physics=physics, controller=controller, drive=drive, members=[Member(w, dict(STEP_SERIES), 10)])
    np.testing.assert_array_equal(w.series("time"), [0.0, DT])
