"""The compiled controller step (cpgctl.neuro.kernel) against the paper's equations written plainly (within a
stated tolerance, on any CPU), bit for bit the numpy path where this platform gives it (skipped with the self-
check's first difference elsewhere), the numpy path wherever the kernel does not cover a member (issue 10), and
which path ran, with why, in every log (issue 24.5)."""

import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pytest

from cpgctl.neuro import controller
from cpgctl.config import load_run
from cpgctl.neuro.controller import PhaseController, compiled_kernel, kernel_agrees, kernel_covers, kernel_status
from cpgctl.neuro.modulation import Modulation
from cpgctl.neuro.routing import routing_matrix
from cpgctl.engine.train import train, train_many
from helpers import CONTROLLER_PATH, assert_logs_equal

TOLERANCE = 1e-9
"""Compiled (or numpy) step against the plain equations: |difference| <= TOLERANCE (1 + |value|) for every
record value and state over ORACLE_STEPS steps. Rounding alone differs by ~1e-15 per step (another sum order or
FMA); an error in an equation, or a state off by 1e-6, is far above it (test_the_oracle_catches_a_mutant)."""
ORACLE_STEPS = 60


def bit_identity_or_skip():
    """Skip a bit-identity test where this platform does not give it (the self-check's first difference as the
    reason); the kernel module where it does."""
    kernel, why = kernel_status()
    if kernel is None:
        pytest.skip(f"the compiled step is not bit for bit numpy here: {why}")
    return kernel


def kernel_module():
    """The compiled kernel, whether or not this CPU passes its bit-identity self-check (skip without numba)."""
    return pytest.importorskip("cpgctl.neuro.kernel", reason="numba missing: no compiled kernel to check")


# --------------------------------------------------------------------------- the plain oracle
def options_run():
    """A run with every option the kernel covers switched on (as the self-check's second member)."""
    base = load_run()
    mod = base.modulation.model_copy(update={
        "kappa": base.modulation.kappa.model_copy(update={"coxa": 0.3, "femur": 0.2}), "search": 0.1,
        "theta2_coxa": 0.02, "stance_retract": {1: 0.5, 4: 0.3}, "protract_cut": 0.7})
    net = base.network.model_copy(update={
        "activation_threshold": 0.1, "motor_coupling": base.network.motor_coupling.model_copy(update={"lambda1": 0.2})})
    return base.model_copy(update={"modulation": mod, "network": net})


def h(q):
    return q if q > 0.0 else 0.0


class Oracle:
    """One member's step of protocol §4 written equation by equation from the run config, in plain Python
    floats (one scalar at a time; no array operation, no code shared with the controller or the kernel)."""

    def __init__(self, run, state):
        self.net, self.rob, net = run.network, run.modulation, run.network  # rob: the eq. 4-6 constants
        self.w = routing_matrix(run.architecture)
        self.y = [[float(v) for v in row] for row in np.concatenate([state.y_sens, state.y_mot])]  # 30 x (u1, u2, v1, v2)
        self.m_sens = state.m_sens.tolist()  # [i][j][d]
        self.m_mot = state.m_mot.tolist()  # [j][e/f][d]
        self.p = [float(v) for v in state.p]
        shared = net.matsuoka
        self.lam = [(shared.lambda1 if c.lambda1 is None else c.lambda1, shared.lambda2 if c.lambda2 is None else c.lambda2)
                    for c, n in ((net.sensory_coupling, 18), (net.motor_coupling, 12)) for _ in range(n)]

    def joint(self, values, j):  # a per-joint config value: coxa for joints 0-5, femur for 6-11
        return values.coxa if j < 6 else values.femur

    def leg(self, value, j):  # a per-leg config value (float or {leg: value}) of coxa joint j
        return float(value.get(j + 1, 0.0)) if isinstance(value, dict) else float(value)

    def step(self, x, d_e, d_f, eta):
        net, rob, mp = self.net, self.rob, self.net.matsuoka
        phi = lambda y, m, eps: math.exp(-eps * sum((y[q] - m[q]) ** 2 for q in range(4)))  # RBF, Sec. IV
        a_sens = [[phi(self.y[i], self.m_sens[i][j], net.eps_sensory) for j in range(12)] for i in range(18)]
        a_e = [phi(self.y[18 + j], self.m_mot[j][0], net.eps_motor) for j in range(12)]
        a_f = [phi(self.y[18 + j], self.m_mot[j][1], net.eps_motor) for j in range(12)]
        th = net.activation_threshold  # eq. (2), each activation thresholded first (0: the paper's)
        c = [sum(self.w[i][j] * (h(a_sens[i][j] - th) / (1 - th) if th else a_sens[i][j]) for i in range(18))
             for j in range(12)]
        a, nu = [], []
        for j in range(12):
            ae, af = a_e[j], a_f[j]
            kappa = self.joint(rob.kappa, j)
            if kappa:  # peak threshold: h(a - kappa) / (1 - kappa)
                ae, af = h(ae - kappa) / (1 - kappa), h(af - kappa) / (1 - kappa)
            if j < 6:  # coxa of leg j + 1: the stance reflex max(a^e, rho_c touch), h(a^f - c touch)
                touch = x[j]
                ae = max(ae, self.leg(rob.stance_retract, j) * touch)
                af = h(af - self.leg(rob.protract_cut, j) * touch)
            else:  # femur: eq. (5), h(a^e - touch), with the search level h(max(a^e, rho) - touch)
                ae = h((max(ae, rob.search) if rob.search else ae) - x[j - 6])
            sigma_e, sigma_f = self.joint(rob.sigma_e, j), self.joint(rob.sigma_f, j)
            a.append(sigma_e * ae + sigma_f * af)  # eq. (4)
            rest = self.joint(rob.p_rest, j)
            theta2 = rob.theta2_coxa if (j < 6 and rob.theta2_coxa is not None) else rob.theta2
            nu.append(a[j] * (1 - min(rob.theta1 * abs(rest - self.p[j]), 1)) + theta2 * (rest - self.p[j]))  # eq. (6)
        record = dict(x=list(x), c=c, y=[v for row in self.y for v in row],
                      a_rbf=[v for row in a_sens for v in row] + [v for j in range(12) for v in (a_e[j], a_f[j])],
                      a=a, nu=nu, p=list(self.p))
        rate = net.dt * eta  # eq. (1): m += dt eta d (y - m)
        for i in range(18):
            for j in range(12):
                self.m_sens[i][j] = [m + rate * d_e[j] * (y - m) for m, y in zip(self.m_sens[i][j], self.y[i])]
        for j in range(12):
            for k, d in ((0, d_e[j]), (1, d_f[j])):
                self.m_mot[j][k] = [m + rate * d * (y - m) for m, y in zip(self.m_mot[j][k], self.y[18 + j])]
        inputs = list(x) + c  # the 18 sensory CPGs read x, the 12 motor CPGs c
        g, tau, alpha, beta = mp.gamma, mp.tau, mp.alpha, mp.beta
        for n in range(30):  # eq. (7)-(10), one Euler step
            u1, u2, v1, v2 = self.y[n]
            lam1, lam2 = self.lam[n]
            du1 = (-u1 - alpha * h(u2) - beta * v1 + 1) / g
            du2 = (-u2 - alpha * h(u1) - beta * v2 + 1 + lam2 * h(inputs[n] - lam1)) / g
            dv1, dv2 = (h(u1) - v1) / tau, (h(u2) - v2) / tau
            self.y[n] = [u1 + net.dt * du1, u2 + net.dt * du2, v1 + net.dt * dv1, v2 + net.dt * dv2]
        self.p = [self.p[j] + self.joint(rob.gain, j) * nu[j] for j in range(12)]
        return record


def oracle_error(ctrl: PhaseController, run, steps: int = ORACLE_STEPS) -> float:
    """Step ``ctrl`` (one member) and the oracle from the same state on the same random sensors and targets;
    AssertionError naming the first value beyond TOLERANCE, else the largest scaled difference seen."""
    oracle = Oracle(run, ctrl.member_state(0))
    rng = np.random.default_rng(1)
    worst = 0.0
    for t in range(steps):
        x = (rng.random(18) < 0.5) * rng.random(18)
        d = (rng.random(24) < 0.3).astype(float)
        want = oracle.step(x, d[:12], d[12:], 1.0)
        ctrl.step(x[None], d[None, :12], d[None, 12:], 1.0)
        got = {name: controller.record_field(ctrl.rec, name)[0].ravel() for name in want}
        state = ctrl.member_state(0)
        want |= {"next y": [v for row in oracle.y for v in row], "next p": oracle.p,
                 "next m": np.concatenate([np.ravel(oracle.m_sens), np.ravel(oracle.m_mot)])}
        got |= {"next y": np.concatenate([state.y_sens, state.y_mot]).ravel(), "next p": state.p,
                "next m": np.concatenate([state.m_sens.ravel(), state.m_mot.ravel()])}
        for name, value in want.items():
            value, mine = np.asarray(value, float), np.asarray(got[name], float)
            scaled = np.abs(mine - value) / (1 + np.abs(value))
            i = int(np.argmax(scaled))
            assert scaled[i] <= TOLERANCE, f"step {t}: {name}[{i}] = {mine[i]!r}, the equations give {value[i]!r}"
            worst = max(worst, float(scaled[i]))
    return worst


@pytest.mark.parametrize("path", ["compiled", "numpy"])
@pytest.mark.parametrize("which", ["default", "options on"])
def test_the_step_follows_the_equations_on_any_cpu(path, which):
    """The compiled step (forced on, whether or not this CPU passes the bit-identity self-check) and the numpy
    path, each against the plain oracle, within TOLERANCE over ORACLE_STEPS steps."""
    run = load_run() if which == "default" else options_run()
    ctrl = PhaseController.from_run(run, kernel=False)
    if path == "compiled":
        ctrl._compile(kernel_module())
    assert oracle_error(ctrl, run) <= TOLERANCE


def test_the_oracle_catches_a_mutant():
    """The oracle check steps and can fail: a kernel that moves one CPG state by 1e-6 per step is caught, and
    so is one whose Euler step drops the tonic input of eq. (7) from a single CPG."""
    k = kernel_module()
    run = options_run()

    class Nudged:
        def __getattr__(self, name):
            return getattr(k, name)

        @staticmethod
        def phase_euler(*args):  # rec, p, w, theta, mod, options, y, ...
            k.phase_euler(*args)
            args[6][0, 3, 1] += 1e-6

    class NoTonic(Nudged):
        @staticmethod
        def phase_euler(*args):
            k.phase_euler(*args)
            args[6][0, 20, 0] -= args[-1][0] / run.network.matsuoka.gamma

    for mutant in (Nudged(), NoTonic()):
        ctrl = PhaseController.from_run(run, kernel=False)
        ctrl._compile(mutant)
        with pytest.raises(AssertionError, match="the equations give"):
            oracle_error(ctrl, run, steps=5)


# --------------------------------------------------------------------------- bit identity, where the platform gives it


def test_the_default_controller_is_compiled():
    bit_identity_or_skip()
    assert PhaseController.from_run(load_run()).compiled
    assert PhaseController.from_run(load_run()).path == ("compiled", kernel_status()[1])
    assert not PhaseController.from_run(load_run(), kernel=False).compiled


def test_kernel_agrees_with_options_on():
    """The self-check: the default member and one with kappa, search, theta2_coxa, the coxa stance reflex
    (stance_retract, protract_cut), an activation threshold and a motor coupling, 100 steps each, every
    record and state equal."""
    assert kernel_agrees(bit_identity_or_skip())


def test_training_logs_of_both_paths_are_identical(tmp_path, monkeypatch):
    """Closed-loop trainings (3 s, 300 steps each, with learning) as a batch of two members: every dataset of
    the logs byte for byte, the kernel's and the numpy path's."""
    bit_identity_or_skip()
    runs = [load_run(duration=3.0), load_run(gait="ripple", architecture="circ-sense", seed=2, duration=3.0),
            load_run(gait="ripple-short-retraction", modulation="coxa-stance", duration=3.0)]  # the stance reflex
    assert all(PhaseController.from_run(r).compiled for r in runs)
    def train_all(prefix):  # the two paper runs as one batch, the design (another robot) alone
        return [r.path for group in (runs[:2], runs[2:])
                for r in train_many([(r, tmp_path / f"{prefix}{runs.index(r)}") for r in group], log="full")]

    kernel = train_all("k")
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    assert not PhaseController.from_run(runs[0]).compiled
    numpy = train_all("n")
    for a, b in zip(kernel, numpy):
        assert len(assert_logs_equal(a, b, skip_attrs=("created", *CONTROLLER_PATH))) > 20


def test_a_changed_step_is_caught():
    """The check can fail: a kernel whose Euler step differs in one bit of one CPG is rejected, and the first
    differing value is named."""
    k = bit_identity_or_skip()

    class Off:
        def __getattr__(self, name):
            return getattr(k, name)

        @staticmethod
        def phase_euler(*args):  # rec, p, w, theta, mod, options, y, ...
            k.phase_euler(*args)
            y = args[6]
            y[0, 0, 0] = np.nextafter(y[0, 0, 0], np.inf)

    assert not kernel_agrees(Off(), steps=5)
    assert controller.kernel_difference(Off(), steps=5).startswith("step 0 of the default member: y[0, 0, 0] = ")


def test_fallback_to_numpy():
    run = load_run()
    adapt = run.model_copy(update={"network": run.network.model_copy(
        update={"adaptation": run.network.adaptation.model_copy(update={"enabled": True})})})
    assert PhaseController.from_run(adapt).path == ("numpy", "frequency adaptation: the compiled kernel does not cover it")
    both = PhaseController.stack([PhaseController.from_run(run), PhaseController.from_run(run, kernel=False)])
    assert not both.compiled  # a member made numpy only keeps its batch on numpy
    assert both.path[1].startswith("numpy asked for (kernel=False")
    bit_identity_or_skip()
    assert PhaseController.stack([PhaseController.from_run(run), PhaseController.from_run(run, seed=1)]).compiled


@dataclass(frozen=True)
class Wider(Modulation):
    """A Modulation with an option added later (the kernel does not know it)."""

    tilt: np.ndarray | None = None

    def __post_init__(self):
        super().__post_init__()
        if self.tilt is None:
            object.__setattr__(self, "tilt", np.zeros(np.shape(self.gain)))


def test_an_unknown_modulation_option_sends_to_numpy():
    mod = Modulation.from_config(load_run().modulation)
    assert kernel_covers(mod)
    base = {name: getattr(mod, name) for name in controller.KERNEL_MODULATION}
    assert kernel_covers(Wider(**base))  # at its default: the kernel still computes the same
    assert not kernel_covers(Wider(**base, tilt=np.full(12, 0.1)))
    run = load_run()
    state = controller.initial_state(run.network, mod, np.random.default_rng(0))
    stacked = {name: getattr(Modulation.stack([mod]), name) for name in controller.KERNEL_MODULATION}
    w = np.ones((18, 12))
    wider = PhaseController(run.network, w, Wider(**stacked, tilt=np.full((1, 12), 0.1)), state)
    assert wider.path == ("numpy", "a modulation option the compiled kernel does not cover")
    bit_identity_or_skip()
    assert PhaseController(run.network, w, Wider(**stacked), state).compiled


def test_kernel_off_by_environment(monkeypatch):
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    assert kernel_status() == (None, "CPGCTL_KERNEL=off in the environment")
    assert PhaseController.from_run(load_run()).path == ("numpy", "CPGCTL_KERNEL=off in the environment")
    monkeypatch.setenv("CPGCTL_KERNEL", "on")
    assert kernel_status() == controller._checked_kernel()  # this CPU's self-check decides


@pytest.mark.parametrize("name", ["rbf_exponent", "phase_velocity", "euler_step", "phase_euler"])
def test_kernel_is_cached(name):
    """cache=True: the compiled loops are written beside the module (and loaded by the next process)."""
    fn = getattr(kernel_module(), name)  # explicit signatures: compiled (or loaded) on import
    assert len(fn.signatures) == 1
    assert list(Path(fn.stats.cache_path).glob(f"kernel.{name}-*.nbi"))


def test_inputs_broadcast_as_on_the_numpy_path():
    """Sensors (18,), targets (12,) and a scalar eta for a batch of two: both paths give the same."""
    bit_identity_or_skip()
    run = load_run()
    pair = [PhaseController.stack([PhaseController.from_run(run, seed=s, kernel=k) for s in (0, 1)]) for k in (None, False)]
    assert pair[0].compiled and not pair[1].compiled
    x, d = np.r_[np.ones(6), np.zeros(12)], np.r_[np.ones(3), np.zeros(9)]
    for c in pair:
        for _ in range(20):
            c.step(x, d, d[::-1], 1.0)
    for name in ("rec", "y", "m", "p"):
        assert np.array_equal(getattr(pair[0], name), getattr(pair[1], name)), name


def test_bench_times_both_paths():
    from cpgctl.studies.bench import controller_step_us
    assert controller_step_us(2, n=20) > 0 and controller_step_us(2, n=20, kernel=False) > 0


# --------------------------------------------------------------------------- which path ran, and why
ELSEWHERE = "step 7 of the default member: y[0, 3, 1] = 0.25 (numpy), 0.25000000000000006 (compiled)"


@pytest.fixture
def another_cpu(monkeypatch):
    """This process as on a CPU whose rounding the kernel does not repeat: the self-check finds a difference."""
    monkeypatch.setattr(controller, "kernel_difference", lambda kernel, steps=100: ELSEWHERE)
    controller._checked_kernel.cache_clear()
    yield
    monkeypatch.undo()
    controller._checked_kernel.cache_clear()


def test_on_another_cpu_the_numpy_path_runs_and_says_why(another_cpu, tmp_path, caplog):
    """A failed self-check: one warning naming the first differing value, every controller on numpy, the log
    says so, and the bit-identity tests skip with that reason instead of failing."""
    with caplog.at_level("WARNING", logger="cpgctl"):
        assert compiled_kernel() is None
        assert compiled_kernel() is None  # checked once per process: one warning
    (warning,) = caplog.messages
    assert warning.startswith("warning: the compiled controller step is off") and ELSEWHERE in warning
    assert "\n" not in warning
    reason = f"self-check failed on this CPU: {ELSEWHERE}"
    assert PhaseController.from_run(load_run()).path == ("numpy", reason)
    result = train(load_run(duration=3.0), tmp_path / "run", log="summary")
    with h5py.File(result.path) as f:
        assert (f.attrs["controller_path"], f.attrs["controller_path_reason"]) == ("numpy", reason)
    with pytest.raises(pytest.skip.Exception, match="not bit for bit numpy here: self-check failed on this CPU: step 7"):
        bit_identity_or_skip()
    ctrl = PhaseController.from_run(load_run(), kernel=False)  # the equations still hold the kernel to account
    ctrl._compile(kernel_module())
    assert oracle_error(ctrl, load_run(), steps=5) <= TOLERANCE


def test_the_warning_is_one_line_on_stderr():
    """What a user on such a CPU sees: one line on stderr, the run going on."""
    code = ("from cpgctl.config import load_run; from cpgctl.neuro import controller as c\n"
            f"c.kernel_difference = lambda k, steps=100: {ELSEWHERE!r}\n"
            "assert c.compiled_kernel() is None and not c.PhaseController.from_run(load_run()).compiled")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stderr.splitlines() == [f"warning: the compiled controller step is off (numpy, about 5x slower): its "
                                       f"self-check on this CPU differs from numpy at {ELSEWHERE}"]


def test_every_log_records_its_controller_path(shifted_run):
    """A training and a scenario (the shared ones, tests/conftest.py): controller_path and its reason, as this
    process decided them."""
    kernel, why = kernel_status()
    for path in (shifted_run.folder / "train.h5", shifted_run.path, shifted_run.folder / "reference.h5"):
        with h5py.File(path) as f:
            assert f.attrs["controller_path"] == ("numpy" if kernel is None else "compiled"), path
            assert f.attrs["controller_path_reason"] == why
