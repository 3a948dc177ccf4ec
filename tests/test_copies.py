"""The loop's compiled copies (cpgctl.compiled.rows) give numpy's values exactly: the physics' read and command, the
drive's row, and whole logs against CPGCTL_KERNEL=off (numpy everywhere)."""

from pathlib import Path

import numpy as np
import pytest

from cpgctl import compiled
from cpgctl.config import load_run
from cpgctl.robot.hexapod import HexapodBatch
from cpgctl.neuro.targets import Drive, gait_events
from cpgctl.engine.train import train_many
from helpers import CONTROLLER_PATH, assert_logs_equal


def test_copies_are_used_unless_turned_off(monkeypatch):
    assert compiled.copies() is not None
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    assert compiled.copies() is None
    assert HexapodBatch(load_run().robot, 1)._copies is None


def test_read_and_command_equal_numpy():
    robot = load_run().robot
    fast, ref = HexapodBatch(robot, 3), HexapodBatch(robot, 3)
    ref._copies = None
    rng = np.random.default_rng(0)
    for t in range(60):
        p = rng.normal(0.0, 25.0, (3, 12))
        for b in (fast, ref):
            b.command(p)
        assert np.array_equal(fast.sims.state, ref.sims.state)
        for b in (fast, ref):
            b.step()
            b.read()
        assert np.array_equal(fast.x, ref.x) and np.array_equal(fast.pose, ref.pose) and fast.x.any()
    p[0, :3] = [np.nan, np.inf, -1e300]  # what numpy's radians does with them (not stepped: MuJoCo would warn)
    for b in (fast, ref):
        b.command(p)
    assert np.array_equal(fast.sims.state, ref.sims.state, equal_nan=True)
    fast.sims.state[1, :] = np.nan  # a diverged member: comparisons with NaN are False on both paths
    ref.sims.state[1, :] = np.nan
    fast.read(), ref.read()
    assert np.array_equal(fast.x, ref.x) and np.array_equal(fast.pose, ref.pose, equal_nan=True)


def test_command_of_other_shapes_takes_numpy():
    b = HexapodBatch(load_run().robot, 2)
    b.command(np.full(12, 10.0))  # (12,) broadcast to every member, as numpy does
    np.testing.assert_array_equal(b._ctrl[:, b._act], np.radians(np.full((2, 12), 10.0)))


def test_drive_row_equals_numpy():
    run = load_run()
    kw = dict(dt=[0.01, 0.02], offset=[0, 7], eta0=[1.0, 0.0], tau=[50.0, np.inf], n_steps=300)
    fast, ref = (Drive([gait_events(run.gait)] * 2, **kw) for _ in range(2))
    ref._copy = None
    for t in (0, 1, 150, 299):
        fast.at(t), ref.at(t)
        assert np.array_equal(fast.d, ref.d) and np.array_equal(fast.eta, ref.eta)


@pytest.mark.parametrize("name", ["read", "command", "drive", "record"])
def test_copies_are_cached(name):
    fn = getattr(compiled.copies(), name)
    assert len(fn.signatures) == 1
    assert list(Path(fn.stats.cache_path).glob(f"rows.{name}-*.nbi"))


def test_logs_equal_numpy_everywhere(trained_run, tmp_path, monkeypatch):
    """A training with the compiled step and copies (the shared one, tests/conftest.py) writes the log numpy alone
    writes (CPGCTL_KERNEL=off)."""
    monkeypatch.setenv("CPGCTL_KERNEL", "off")
    (numpy,) = train_many([(trained_run.config, tmp_path / "numpy")], log="full")
    assert len(assert_logs_equal(trained_run.path, numpy.path, skip_attrs=("created", *CONTROLLER_PATH))) > 20
