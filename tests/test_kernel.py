"""The compiled controller step (cpgctl.neuro.kernel) is the numpy path bit for bit, and the numpy path is taken
wherever the kernel does not cover a member (issue 10)."""

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pytest

from cpgctl.neuro import controller
from cpgctl.config import load_run
from cpgctl.neuro.controller import PhaseController, compiled_kernel, kernel_agrees, kernel_covers
from cpgctl.neuro.modulation import Modulation
from cpgctl.engine.train import train_many
from helpers import assert_logs_equal


def test_the_default_controller_is_compiled():
    assert compiled_kernel() is not None, "numba missing, or the kernel no longer repeats the numpy path"
    assert PhaseController.from_run(load_run()).compiled
    assert not PhaseController.from_run(load_run(), kernel=False).compiled


def test_kernel_agrees_with_options_on():
    """The self-check: the default member and one with kappa, search, theta2_coxa, the coxa stance reflex
    (stance_retract, protract_cut), an activation threshold and a motor coupling, 100 steps each, every
    record and state equal."""
    assert kernel_agrees(compiled_kernel())


def test_training_logs_of_both_paths_are_identical(tmp_path, monkeypatch):
    """Closed-loop trainings (3 s, 300 steps each, with learning) as a batch of two members: every dataset of
    the logs byte for byte, the kernel's and the numpy path's."""
    runs = [load_run(duration=3.0), load_run(gait="ripple", architecture="circ-sense", seed=2, duration=3.0),
            load_run(gait="ripple-short-retraction", robot="phantomx-coxa-stance", duration=3.0)]  # the stance reflex
    assert all(PhaseController.from_run(r).compiled for r in runs)
    def train_all(prefix):  # the two paper runs as one batch, the design (another robot) alone
        return [r.path for group in (runs[:2], runs[2:])
                for r in train_many([(r, tmp_path / f"{prefix}{runs.index(r)}") for r in group], log="full")]

    kernel = train_all("k")
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    assert not PhaseController.from_run(runs[0]).compiled
    numpy = train_all("n")
    for a, b in zip(kernel, numpy):
        assert len(assert_logs_equal(a, b)) > 20


def test_a_changed_step_is_caught():
    """The check can fail: a kernel whose Euler step differs in one bit of one CPG is rejected."""
    k = compiled_kernel()

    class Off:
        def __getattr__(self, name):
            return getattr(k, name)

        @staticmethod
        def phase_euler(*args):  # rec, p, w, theta, mod, options, y, ...
            k.phase_euler(*args)
            y = args[6]
            y[0, 0, 0] = np.nextafter(y[0, 0, 0], np.inf)

    assert not kernel_agrees(Off(), steps=5)


def test_fallback_to_numpy():
    run = load_run()
    adapt = run.model_copy(update={"network": run.network.model_copy(
        update={"adaptation": run.network.adaptation.model_copy(update={"enabled": True})})})
    assert not PhaseController.from_run(adapt).compiled  # frequency adaptation: numpy
    both = PhaseController.stack([PhaseController.from_run(run), PhaseController.from_run(run, kernel=False)])
    assert not both.compiled  # a member made numpy only keeps its batch on numpy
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
    mod = Modulation.from_robot(load_run().robot)
    assert kernel_covers(mod)
    base = {name: getattr(mod, name) for name in controller.KERNEL_MODULATION}
    assert kernel_covers(Wider(**base))  # at its default: the kernel still computes the same
    assert not kernel_covers(Wider(**base, tilt=np.full(12, 0.1)))
    run = load_run()
    state = controller.initial_state(run.network, mod, np.random.default_rng(0))
    stacked = {name: getattr(Modulation.stack([mod]), name) for name in controller.KERNEL_MODULATION}
    w = np.ones((18, 12))
    assert not PhaseController(run.network, w, Wider(**stacked, tilt=np.full((1, 12), 0.1)), state).compiled
    assert PhaseController(run.network, w, Wider(**stacked), state).compiled


def test_kernel_off_by_environment(monkeypatch):
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    assert compiled_kernel() is None
    monkeypatch.setenv("CPGCTL_KERNEL", "on")
    assert compiled_kernel() is not None


@pytest.mark.parametrize("name", ["rbf_exponent", "phase_velocity", "euler_step", "phase_euler"])
def test_kernel_is_cached(name):
    """cache=True: the compiled loops are written beside the module (and loaded by the next process)."""
    fn = getattr(compiled_kernel(), name)
    assert len(fn.signatures) == 1
    assert list(Path(fn.stats.cache_path).glob(f"kernel.{name}-*.nbi"))


def test_inputs_broadcast_as_on_the_numpy_path():
    """Sensors (18,), targets (12,) and a scalar eta for a batch of two: both paths give the same."""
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
