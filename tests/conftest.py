"""The runs the test files share, made once per pytest session: a short tripod training and its two synchronisation
scenarios (protocol §7), each in a folder of its own.

They are read-only: a test that changes a run folder (a forced retraining, an added log, a flipped byte) works on
a copy, ``copy_run(run.folder, tmp_path / "run")`` (tests/helpers.py). At the end of the session each shared folder
is checked against its contents when made, so a test that changed one fails instead of changing what the tests
after it see."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

import cpgctl
from helpers import copy_run

TRAIN_SECONDS = 4.0  # the shared training: tripod, proposed, seed 0, the full log
T_SHIFT, SCENARIO_SECONDS = 2.0, 5.0  # its scenarios: the onset at 2 s of 5 s
FOLDER = "tripod-proposed-seed0"


def contents(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (but hidden ones: the folder lock) with the hash of its bytes; a folder as such."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "folder"
            for p in sorted(Path(folder).rglob("*")) if not p.name.startswith(".")}


def _read_only(result):
    """Yield ``result`` to the session, then fail if its folder changed meanwhile."""
    before = contents(result.folder)
    yield result
    assert contents(result.folder) == before, (
        f"a test changed the shared run folder {result.folder}; change a copy of it (copy_run) instead")


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory) -> cpgctl.TrainResult:
    """A complete 4 s training (tripod, proposed, seed 0, log full): ``folder`` holds ``train.h5`` only."""
    result = cpgctl.train(seed=0, duration=TRAIN_SECONDS, out=tmp_path_factory.mktemp("trained") / FOLDER,
                          progress=False)
    assert result.status == "complete"
    yield from _read_only(result)


@pytest.fixture(scope="session")
def shifted_run(trained_run, tmp_path_factory) -> cpgctl.ScenarioResult:
    """The phase shift (t_shift 2 s, 5 s) of a copy of ``trained_run``: ``folder`` holds train.h5, reference.h5 and
    phase-shift.h5."""
    folder = copy_run(trained_run.folder, tmp_path_factory.mktemp("shifted") / FOLDER)
    result = cpgctl.evaluate(folder, "phase-shift", t_shift=T_SHIFT, duration=SCENARIO_SECONDS, progress=False)
    assert result.status == "complete" and not result.reference_reused
    yield from _read_only(result)


@pytest.fixture(scope="session")
def evaluated_run(shifted_run, tmp_path_factory) -> cpgctl.ScenarioResult:
    """The sensory cut (t_shift 2 s, 5 s) of a copy of ``shifted_run``, its reference reused: ``folder`` holds
    train.h5, reference.h5, phase-shift.h5 and sensory-cut.h5."""
    folder = copy_run(shifted_run.folder, tmp_path_factory.mktemp("evaluated") / FOLDER)
    result = cpgctl.evaluate(folder, "sensory-cut", t_shift=T_SHIFT, duration=SCENARIO_SECONDS, progress=False)
    assert result.status == "complete" and result.reference_reused
    yield from _read_only(result)
