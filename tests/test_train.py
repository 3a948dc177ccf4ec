"""Closed-loop training on the MuJoCo hexapod (protocol §4, 6): the log, determinism, interruption."""

import json
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.config import load_run
from cpgctl.store.log import load_arrays, read_status
from cpgctl.store.schema import STEP_SERIES, TRAIN_TAIL, WEIGHT_SERIES
from cpgctl.analysis.summary import TRAIN_NAMES, train_summary
from cpgctl.engine.train import RunExists, train, train_many
from helpers import assert_logs_equal

DURATION, SEED = 4.0, 0  # the shared training's (tests/conftest.py)


@pytest.fixture(scope="module")
def short_run(trained_run):  # the shared 4 s training of the default run (tests/conftest.py); read-only
    return trained_run


def test_log_has_every_dataset_finite(short_run):
    assert short_run.status == "complete"
    steps = int(round(DURATION / 0.01))
    with h5py.File(short_run.path) as f:
        for name, (shape, _) in STEP_SERIES.items():
            assert f[name].shape == (steps, *shape), name
            assert np.isfinite(f[name][()]).all(), name
        k = len(range(0, steps, 10)) + 1
        for name, (shape, _) in WEIGHT_SERIES.items():
            assert f[name].shape == (k, *shape), name
            assert np.isfinite(f[name][()]).all(), name
        assert f["weights/step"][-1] == steps and f["weights/step"][1] == 10
        for key in ("kind", "status", "seed", "dt", "log_every", "config", "mjcf", "cpgctl_version",
                    "mujoco_version", "created"):
            assert key in f.attrs, key
        assert f.attrs["kind"] == "train" and f.attrs["status"] == "complete"
        assert f.attrs["seed"] == SEED and f.attrs["dt"] == 0.01 and f.attrs["log_every"] == 10
        assert json.loads(f.attrs["config"])["gait"]["name"] == "tripod"
        assert "<mujoco" in f.attrs["mjcf"]
        assert f["control/p"].attrs["units"] == "deg" and f["robot/q"].attrs["units"] == "rad"
        # time runs in network steps; the first row is the start state (p at the resting pose)
        np.testing.assert_allclose(f["time"][:3], [0.0, 0.01, 0.02])
        np.testing.assert_allclose(f["control/p"][0], f["initial_state/p"][()])
        # weights row 0 is m[0], the initial weights
        np.testing.assert_allclose(f["weights/sensory_m"][0], f["initial_state/m_sens"][()], atol=1e-6)
        summary = json.loads(f.attrs["summary"])
        assert "overlap_sensory_min" in summary and "net_speed" in summary
    assert (short_run.path.parent / "config.yaml").is_file()
    assert (short_run.path.parent / "robot.xml").is_file()


def test_training_is_deterministic_for_a_seed(short_run, tmp_path):
    again = train(load_run(duration=DURATION, seed=SEED), tmp_path / "again")
    other = train(load_run(duration=DURATION, seed=2), tmp_path / "other")
    assert len(assert_logs_equal(short_run.path, again.path)) > 20  # every dataset and attribute but ``created``
    with h5py.File(short_run.path) as a, h5py.File(other.path) as c:
        assert not np.array_equal(a["control/p"][()], c["control/p"][()])


def test_existing_result_is_not_replaced(short_run):
    before = short_run.path.stat().st_mtime_ns
    with pytest.raises(RunExists, match="--force"):
        train(load_run(duration=DURATION, seed=SEED), short_run.path.parent)
    assert short_run.path.stat().st_mtime_ns == before


def test_interrupted_run_leaves_readable_log(tmp_path):
    def interrupt(t):
        if t >= 200:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(load_run(duration=10.0), tmp_path / "run", progress=interrupt)
    assert not (tmp_path / "run" / "train.h5").exists()  # train.h5 only ever holds a complete log
    path = tmp_path / "run" / "train.interrupted.h5"
    assert read_status(path) == "interrupted"
    with h5py.File(path) as f:
        assert f.attrs["status"] == "interrupted"
        n = f["time"].shape[0]
        assert 200 <= n < 1000 and f.attrs["steps"] == n
        assert np.isfinite(f["control/p"][()]).all()


def test_diverged_run_is_marked(tmp_path):
    robot = yaml.safe_load(open("configs/robot/phantomx.yaml"))
    robot["flip_tilt"] = 1e-6  # any tilt counts as flipped
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(robot))
    result = train(load_run(robot=path, duration=5.0), tmp_path / "run")
    assert result.status == "diverged" and result.path.name == "train.diverged.h5"
    assert read_status(result.path) == "diverged"


def test_cli_sigterm_marks_log_interrupted(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cpgctl", "train", "--duration", "300", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.time() + 60
    while not (out / "train.running.h5").exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(1.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "Traceback" not in err and "interrupted" in err
    assert read_status(out / "train.interrupted.h5") == "interrupted"


runner = CliRunner()


def test_cli_bad_config_is_one_line(tmp_path):
    bad = tmp_path / "gait.yaml"
    bad.write_text("name: g\nswing_duration: 2\nswing_start: {1: 0, 2: 0, 3: 0, 4: 0, 5: 0, 6: 0}\n")
    result = runner.invoke(app, ["train", "--gait", str(bad), "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and "swing_duration" in lines[0]
    assert not (tmp_path / "x").exists()


def test_cli_unknown_gait_name(tmp_path):
    result = runner.invoke(app, ["train", "--gait", "gallop", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "gallop" in result.output and "tripod" in result.output


def test_cli_existing_result_needs_force(short_run):
    result = runner.invoke(app, ["train", "--duration", "4", "--seed", "0", "--out", str(short_run.path.parent)])
    assert result.exit_code == 2 and "--force" in result.output and "Traceback" not in result.output


def test_cli_impossible_value(tmp_path):
    result = runner.invoke(app, ["train", "--duration", "-5", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "--duration" in result.output


def help_rows(args):
    """Names in the first column of the help's command table (a word elsewhere in the text does not count)."""
    commands = runner.invoke(app, args).output.split("Commands", 1)[1]
    return set(re.findall(r"^(?:│ |  )([a-z][a-z-]*)\s{2,}\S", commands, re.MULTILINE))  # rich or plain click


def test_cli_help_lists_commands():
    assert help_rows(["--help"]) == {"train", "evaluate", "export", "plot", "reproduce", "bench", "sweep"}
    from cpgctl.config import ROBUSTNESS_KINDS

    assert help_rows(["evaluate", "--help"]) == {"phase-shift", "sensory-cut", "period-change", "compare",
                                                 *ROBUSTNESS_KINDS}


def test_killed_run_keeps_a_readable_log(tmp_path):
    """SIGKILL cannot be caught: the log keeps the rows and weights flushed so far and reads as interrupted."""
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "cpgctl", "train", "--duration", "300", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = out / "train.running.h5"
    deadline = time.time() + 60
    while not log.exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(3.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert read_status(log) == "interrupted"
    with h5py.File(log) as f:
        n = f["time"].shape[0]
        assert n >= 500 and n % 500 == 0  # whole chunks
        assert f["control/p"].shape[0] == n and np.isfinite(f["control/p"][()]).all()
        assert list(f["weights/step"][()]) == list(range(0, n, 10))  # the weights of those rows, flushed with them
    train(load_run(duration=3.0), out)  # the next run keeps the dead one's log as interrupted
    assert read_status(out / "train.interrupted.h5") == "interrupted" and not log.exists()


def test_the_summary_is_the_same_at_every_log_level(tmp_path):
    """A training's summary reads the last TRAIN_TAIL s (what a summary log keeps) at any level, and equals the
    summary of the whole full log (every metric looks at the last 50 s)."""
    run = load_run(duration=TRAIN_TAIL + 15.0, seed=1)
    levels = ("full", "compact", "summary")
    texts = [train_many([(run, tmp_path / level)], log=level)[0].summary.to_json() for level in levels]
    assert texts[0] == texts[1] == texts[2]
    arrays, attrs = load_arrays(tmp_path / "full" / "train.h5", TRAIN_NAMES)
    assert len(arrays["time"]) == int(round(run.training.duration / run.network.dt))  # every row, from step 0
    assert train_summary(arrays, json.loads(attrs["config"])).to_json() == texts[0]
