"""Scenarios start from a snapshot of the reference run (issue 25 item 6): the log of a scenario that shares the
reference's prefix equals, dataset for dataset and attribute for attribute (but its wall time), the log of the
same scenario run from t = 0."""

import shutil

import h5py
import numpy as np
import pytest

from cpgctl.engine import evaluate as ev
from cpgctl.engine import snapshot
from helpers import assert_logs_equal, copy_run, log_attrs

T_SHIFT, DURATION, DT = 2.0, 5.0, 0.01
N0 = int(round(T_SHIFT / DT))


@pytest.fixture(scope="module")
def trained(trained_run):  # the shared 4 s training, log full (tests/conftest.py); each test works on a copy
    return trained_run.folder


def scenarios():
    return [ev.resolve_scenario(kind, t_shift=T_SHIFT, duration=DURATION) for kind in ("phase-shift", "sensory-cut")]


def evaluate_both(folder, monkeypatch, log, nthread=None):
    """The scenarios from the reference's snapshot (the reference made in the same call), their logs moved aside,
    then the same scenarios from t = 0; returns the rows each shared run copied and the two logs of each."""
    copied = []
    copy = snapshot.copy_prefix
    monkeypatch.setattr(snapshot, "copy_prefix", lambda path, w, s, rows: copied.append(rows) or copy(path, w, s, rows))
    shared = ev.evaluate_many(folder, scenarios(), force=True, log=log, nthread=nthread)
    for r in shared:
        shutil.move(r.path, r.path.with_suffix(".shared"))
    with monkeypatch.context() as m:
        m.setattr(ev, "shared_start", lambda *args: None)
        alone = ev.evaluate_many(folder, scenarios(), force=True, log=log, nthread=nthread)
    return copied, [(r.path.with_suffix(".shared"), a.path) for r, a in zip(shared, alone)]


@pytest.mark.parametrize("log, nthread", [("full", 1), ("summary", 2)])
def test_a_scenario_from_the_snapshot_equals_its_run_from_the_start(trained, tmp_path, monkeypatch, log, nthread):
    folder = tmp_path / "run"
    copy_run(trained, folder)
    copied, pairs = evaluate_both(folder, monkeypatch, log, nthread)
    every = snapshot.every(DT)
    assert copied == [(N0 - 1) // every * every] * 2 and copied[0] > 0  # both started from the snapshot before the onset
    for shared, alone in pairs:
        assert "evaluation/error" in assert_logs_equal(shared, alone)  # every dataset and attribute but ``created``
        assert log_attrs(shared)["status"] == "complete"


def test_the_reference_keeps_its_snapshots(trained, tmp_path):
    folder = tmp_path / "run"
    copy_run(trained, folder)
    ev.evaluate(folder, "phase-shift", t_shift=T_SHIFT, duration=DURATION)
    with h5py.File(folder / ev.REFERENCE_LOG) as f:
        steps = f["snapshot/step"][()]
        assert f["snapshot/physics"].shape[0] == len(steps) and f["snapshot/physics"].attrs["state"] == "mjSTATE_INTEGRATION"
    every = snapshot.every(DT)
    np.testing.assert_array_equal(steps, np.arange(every, int(DURATION / DT), every))
    snap = snapshot.latest(folder / ev.REFERENCE_LOG, N0 - 1)
    assert snap.step == (N0 - 1) // every * every and snap.state.p.shape == (12,)
    assert snapshot.latest(folder / ev.REFERENCE_LOG, every - 1) is None


def test_a_reference_that_lacks_the_scenarios_rows_means_a_run_from_the_start(trained, tmp_path, monkeypatch):
    """A reference logged at ``summary`` holds too few series for a ``full`` scenario log: it runs from t = 0."""
    folder = tmp_path / "run"
    copy_run(trained, folder)
    ev.evaluate(folder, "phase-shift", t_shift=T_SHIFT, duration=DURATION, log="summary")
    copied = []
    monkeypatch.setattr(snapshot, "copy_prefix", lambda *args: copied.append(args))
    r = ev.evaluate(folder, "sensory-cut", t_shift=T_SHIFT, duration=DURATION, log="full")
    assert r.reference_reused and r.status == "complete" and not copied
    with h5py.File(r.path) as f:
        assert f["time"].shape[0] == int(DURATION / DT) and "sensors/x" in f
