"""`cpgctl bench`: the bare physics replays every step of the timed trainings, at every log level."""

import h5py
import numpy as np


def test_bench_replays_every_step_at_a_lean_log_level(tmp_path):
    """A summary log keeps only the last 60 s of a training; the bench's replay must still get all of its
    commanded angles (it once replayed the tail only and compared 60 s of physics with the whole run)."""
    from cpgctl.studies.bench import _trainings

    duration = 61.0  # just past the summary log's tail
    _, p = _trainings(duration, 1, tmp_path / "summary", "summary")
    assert p.shape == (6100, 1, 12)
    with h5py.File(tmp_path / "summary" / "seed0" / "train.h5") as f:
        tail = f["control/p"][()]
    assert len(tail) < len(p)
    np.testing.assert_array_equal(p[-len(tail):, 0].astype(np.float32), tail)  # the log's rows are the last ones
    _, full = _trainings(duration, 1, tmp_path / "full", "full")
    np.testing.assert_array_equal(p, full)


def test_single_run_is_timed_interleaved_with_its_bare_physics(tmp_path):
    """The bare physics replays every step of the training, block by block between the training's blocks."""
    from cpgctl.studies.bench import BLOCK, _trainings, interleaved_single
    from cpgctl.config import load_run

    duration = 5.0
    _, p = _trainings(duration, 1, tmp_path / "motion", "summary")
    run = load_run(duration=duration)
    r = interleaved_single(run, p[:, 0], tmp_path / "one", "summary")
    steps = len(p)
    assert r.replayed == steps == 500
    assert len(r.blocks) == steps // BLOCK and (r.blocks > 0).all()  # between the reports at 0, 100, ..., 400, 499
    assert 0 < r.fixed < r.train and r.bare > 0 and r.ratio == r.train / r.bare
    assert (tmp_path / "one" / "train.h5").is_file()
