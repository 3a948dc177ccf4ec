"""Logs and tables written by cpgctl 0.1.0 (tests/data/v0.1, its README says how they were made) open in 0.2:
their run config reads in this layout through the one upgrade function, and ``plot``, ``evaluate`` and
``sweep report`` work on them."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

from cpgctl.config import RunConfig, load_run
from cpgctl.store.runfolder import read_attrs, run_of

ROOT = Path(__file__).resolve().parents[1]
V01 = ROOT / "tests" / "data" / "v0.1"


@pytest.fixture()
def v01(tmp_path) -> Path:
    """A copy of the 0.1 data (nothing is ever written into tests/data)."""
    shutil.copytree(V01, tmp_path / "v0.1")
    return tmp_path / "v0.1"


def cli(*args, cwd):
    env = {**os.environ, "TQDM_DISABLE": "1"}
    return subprocess.run([sys.executable, "-m", "cpgctl", *map(str, args)], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=300)


def test_the_01_logs_are_01():
    for name in ("train", "reference", "phase-shift"):
        with h5py.File(V01 / "run" / f"{name}.h5") as f:
            assert f.attrs["cpgctl_version"] == "0.1.0" and "schema_version" not in f.attrs
            assert "kappa" in json.loads(f.attrs["config"])["robot"]  # the 0.1 layout: modulation inside robot


def test_a_01_config_reads_as_the_same_run_in_this_layout():
    """The 0.1 training (robot phantomx-femur-peak) is robot phantomx with modulation femur-peak: the run that
    0.2 resolves from those names, field for field."""
    config = run_of(read_attrs(V01 / "run" / "train.h5"))
    assert config["schema_version"] == "0.2" and "kappa" not in config["robot"]
    run = RunConfig.model_validate(config)
    assert run == load_run(robot="phantomx", modulation="femur-peak", duration=8.0)
    assert run.design() == "phantomx-femur-peak"
    assert load_run(config=V01 / "run" / "config.yaml") == run  # its config.yaml, as a run file


def test_a_01_training_summary_reads_whole():
    """0.1 wrote every field of the training summary (the stepping metrics included): no reader needs a branch."""
    from cpgctl.analysis.summary import TrainSummary

    text = read_attrs(V01 / "run" / "train.h5")["summary"]
    s = TrainSummary.from_json(text)
    assert len(s.steps_per_cycle) == 6 and s.roll_max >= 0 and json.loads(s.to_json()) == json.loads(text)


def test_plot_evaluate_and_sweep_report_open_01_data(v01):
    plot = cli("plot", v01 / "run", "--figure", "3", "--figure", "8", cwd=v01)
    assert plot.returncode == 0, plot.stderr
    assert (v01 / "run" / "figures" / "fig3.png").is_file() and (v01 / "run" / "figures" / "fig8.png").is_file()
    ev = cli("evaluate", "sensory-cut", "--run", v01 / "run", "--duration", "3", "--t-shift", "2", "--log",
             "summary", cwd=v01)
    assert ev.returncode == 0, ev.stderr
    with h5py.File(v01 / "run" / "sensory-cut.h5") as f:
        assert f.attrs["schema_version"] == "0.2" and f.attrs["train_cpgctl_version"] == "0.1.0"
    compare = cli("evaluate", "compare", v01 / "run", cwd=v01)  # the 0.1 phase shift beside the 0.2 sensory cut
    assert compare.returncode == 0, compare.stderr
    assert "phase-shift" in compare.stdout and "sensory-cut" in compare.stdout
    report = cli("sweep", "report", v01 / "sweep", cwd=v01)
    assert report.returncode == 0, report.stderr
    assert "1 points (1 complete), 1 rows in `results.parquet`" in (v01 / "sweep" / "report.md").read_text()


def test_a_newer_log_is_refused_with_one_line_naming_its_version(v01):
    with h5py.File(v01 / "run" / "train.h5", "r+") as f:
        f.attrs["schema_version"] = "0.9"
    for args in (("evaluate", "phase-shift", "--run", v01 / "run", "--duration", "3", "--t-shift", "2", "--force"),
                 ("plot", v01 / "run", "--figure", "3")):
        out = cli(*args, cwd=v01)
        assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
        assert "train.h5: log: schema version 0.9, written by a newer cpgctl" in out.stderr, out.stderr
