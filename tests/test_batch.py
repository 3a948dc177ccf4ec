"""Batched runs: a member's log is byte for byte the log of the same run made alone (issue 10)."""

import h5py
import numpy as np
import pytest

from cpgctl.config import load_run
from cpgctl.engine.evaluate import ScenarioDisturbance
from cpgctl.engine.batch import Job, run_jobs
from cpgctl.neuro.controller import PhaseController
from cpgctl.store.log import LogWriter
from cpgctl.engine.loop import Member
from cpgctl.store.schema import step_series
from cpgctl.engine.train import train_many
from helpers import assert_logs_equal


def members():
    """Three runs that differ in seed, gait, architecture, a network parameter and length."""
    a = load_run(seed=3, duration=2.5)
    b = load_run(gait="ripple", architecture="circ-sense", seed=1, duration=4.0)
    c = load_run(architecture="self-sense", seed=0, duration=3.0)
    c = c.model_copy(update={"network": c.network.model_copy(
        update={"matsuoka": c.network.matsuoka.model_copy(update={"lambda2": 0.2}), "eps_sensory": 6.0})})
    return [a, b, c]


@pytest.mark.parametrize("log, nthread", [("full", 1), ("full", 3), ("summary", 2)])
def test_batched_trainings_equal_the_runs_alone(tmp_path, log, nthread):
    """One lane of three members (nthread 1), three lanes of one, or two lanes (2 + 1 members)."""
    runs = members()
    alone = [train_many([(r, tmp_path / f"alone{i}")], log=log)[0] for i, r in enumerate(runs)]
    together = train_many([(r, tmp_path / f"batch{i}") for i, r in enumerate(runs)], log=log, nthread=nthread)
    for one, member in zip(alone, together):
        assert one.status == member.status == "complete"
        assert len(assert_logs_equal(one.path, member.path)) > 5  # every dataset and attribute but ``created``
        assert one.summary.to_json() == member.summary.to_json()  # NaN-safe


def test_a_disturbed_member_equals_its_run_alone(tmp_path):
    """A frozen-weight member with a sensory cut and forced joints beside an undisturbed training."""
    train_run, eval_run = load_run(seed=2, duration=2.5), load_run(seed=5, duration=2.3)
    n_eval = 150
    p_target = np.full((n_eval, 12), 5.0)

    def jobs(tag, which):
        out = []
        for k in which:
            run = (train_run, eval_run)[k]
            series = step_series("full", "train" if k == 0 else "sensory-cut")
            writer = LogWriter(tmp_path / f"{tag}{k}.h5", "test", {}, series)
            dist = ScenarioDisturbance(p_target, [0, 6], [5, 11, 17], 50) if k == 1 else None
            n = int(round(run.training.duration / run.network.dt)) if k == 0 else n_eval
            out.append(Job(run, PhaseController.from_run(run), Member(writer, series, n, disturbance=dist, keep_p=True),
                           eta=run.network.eta if k == 0 else None, offset=0 if k == 0 else 4000))
        return out

    alone = [run_jobs(jobs("alone", [k]))[0] for k in (0, 1)]
    batch = jobs("batch", [0, 1])
    together = run_jobs(batch)
    for job in batch:
        job.member.writer.close("complete")
    for k in (0, 1):
        np.testing.assert_array_equal(alone[k].p, together[k].p)
        assert_logs_equal(tmp_path / f"alone{k}.h5", tmp_path / f"batch{k}.h5", attrs=False)  # alone: never closed
    x = h5py.File(tmp_path / "batch1.h5")["sensors/x"][()]
    assert (x[50:, [5, 11, 17]] == 0).all() and x[:50, [5, 11, 17]].any()  # the cut reached the member's log
    assert (together[1].p[1:, [0, 6]] == 5.0).all()  # and so did the forced joints


def test_lanes_balance_the_steps():
    from types import SimpleNamespace

    from cpgctl.engine.batch import lanes, split

    jobs = [SimpleNamespace(member=SimpleNamespace(n_steps=n)) for n in (60, 15, 15, 60, 15, 6)]
    groups = split(jobs, 2)
    assert sorted(i for g in groups for i in g) == list(range(6)) and all(g == sorted(g) for g in groups)
    assert sorted(sum(jobs[i].member.n_steps for i in g) for g in groups) == [81, 90]
    assert split(jobs[:1], 2) == [[0]] and lanes(1, None) == 1 and lanes(5, 3) == 3 and lanes(5, 1) == 1


class Fault:
    """A disturbance that raises ``error`` when its run reaches step ``at``."""

    def __init__(self, error, at):
        self.error, self.at = error, at

    def sense(self, t, x):
        if t == self.at:
            raise self.error
        return x

    def force(self, t, p):
        pass


@pytest.mark.parametrize("error", [KeyboardInterrupt(), ValueError("lane fault")], ids=["interrupt", "error"])
def test_a_lane_that_stops_stops_the_others(tmp_path, error):
    """An interrupt or an error in one lane's thread stops every lane at its next check, each writing the
    rows it recorded, and reaches the caller as itself."""
    run = load_run(seed=0, duration=3.0)
    series = step_series("full", "train")
    writers = [LogWriter(tmp_path / f"m{k}.h5", "test", {}, series) for k in (0, 1)]
    jobs = [Job(run, PhaseController.from_run(run), Member(writers[0], series, 2000), eta=run.network.eta),
            Job(run, PhaseController.from_run(run), Member(writers[1], series, 200, disturbance=Fault(error, 120)),
                eta=run.network.eta)]  # the longer run is lane 0, the caller's thread; the fault is in the other
    with pytest.raises(type(error)):
        run_jobs(jobs, nthread=2)
    for w in writers:
        w.close("interrupted")
    with h5py.File(tmp_path / "m1.h5") as f:
        assert f["time"].shape[0] == 120  # the rows before the fault
    with h5py.File(tmp_path / "m0.h5") as f:
        assert 0 < f["time"].shape[0] < 2000  # stopped at a check, its rows written
