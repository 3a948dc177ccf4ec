"""Smoke test of the recommended controllers (issue 23): the shipped run files load, the command line beats
them, a sweep takes one as its base, and a short training from one writes a self-describing run folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cpgctl.config import ConfigError, load_run, shipped
from cpgctl.studies.sweep import load_sweep

NAMES = ["recommended-caterpillar", "recommended-ripple", "recommended-tripod"]
HERE = Path(__file__).parent


def test_run_files_are_shipped_and_load():
    assert set(NAMES) <= set(shipped("run"))
    gaits = {name: load_run(config=name).gait.name for name in NAMES}
    assert gaits["recommended-tripod"] == "tripod"
    assert gaits["recommended-ripple"].startswith("ripple")
    assert gaits["recommended-caterpillar"].startswith("caterpillar")
    for name in ("recommended-tripod", "recommended-ripple"):  # the recommended network: a threshold per activation
        assert load_run(config=name).network.activation_threshold == 0.5


def test_command_line_beats_the_run_file():
    base = load_run(config="recommended-tripod")
    run = load_run(config="recommended-tripod", architecture="self-sense", gait="tripod-2p8", seed=7)
    assert (run.architecture.name, run.gait.name, run.training.seed) == ("self-sense", "tripod-2p8", 7)
    assert run.robot == base.robot and run.modulation == base.modulation and run.network == base.network


def test_unknown_run_file_is_one_line():
    with pytest.raises(ConfigError, match="recommended-quadruped.*not a shipped run.*recommended-tripod"):
        load_run(config="recommended-quadruped")


def test_sweep_takes_a_run_file_as_base(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"run": "recommended-tripod", "architecture": "circ-sense",
                                    "axes": {"modulation.p_rest.femur": [20.0]}, "seeds": [3]}))
    (point,) = load_sweep(path).points
    base = load_run(config="recommended-tripod")
    assert point.run.architecture.name == "circ-sense"  # the sweep file's own part beats its run file's
    assert point.run.network == base.network and point.run.modulation.kappa == base.modulation.kappa
    assert point.run.modulation.p_rest.femur == 20.0 and point.run.training.seed == 3
    path.write_text(yaml.safe_dump({"run": "no-such-run"}))
    with pytest.raises(ConfigError, match=r"s\.yaml: run: .*no-such-run"):
        load_sweep(path)


@pytest.mark.parametrize("name", sorted(p.name for p in (HERE / "sweeps").glob("*.yaml")))
def test_committed_sweep_files_resolve(name):
    assert load_sweep(HERE / "sweeps" / name).points


def test_train_from_a_run_file(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "cpgctl", "train", "--config", "recommended-tripod", "--duration",
                           "3", "--seed", "5", "--log", "summary", "--out", "r"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    saved = yaml.safe_load((tmp_path / "r" / "config.yaml").read_text())
    network = load_run(config="recommended-tripod").network
    assert saved["network"]["activation_threshold"] == network.activation_threshold
    assert saved["network"]["motor_coupling"] == network.motor_coupling.model_dump(mode="json")
    assert saved["training"]["seed"] == 5 and saved["training"]["duration"] == 3
    proc = subprocess.run([sys.executable, "-m", "cpgctl", "train", "--config", "recommended-tripd"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "recommended-tripd" in proc.stderr


def test_reproduce_trains_the_run_files():
    from cpgctl.studies import reproduce

    for (gait, modulation, network), name in zip(reproduce.GAIT_DESIGNS, reproduce.RECOMMENDED_RUNS):
        run = load_run(config=name)
        assert (gait, modulation) == (run.gait.name, run.modulation.name)
        assert load_run(network=network).network == run.network
    batches = reproduce.studies(Path("out"), 1, 1, 3.0, 3.0, "summary", 1)
    recommended = [t for b in batches for t in b if t.folder.parent.name == "recommended"]
    assert len(recommended) == 3 and reproduce.RECOMMENDED_RUN in NAMES
    assert all(t.run.modulation == load_run(config=reproduce.RECOMMENDED_RUN).modulation for t in recommended)


def test_robustness_verdicts_from_the_committed_table(tmp_path, capsys):
    """check.py on the committed check-robustness table gives README section 6's verdicts: recommended-tripod no
    worse than the paper's proposed controller on the slope and under sensor noise, worse on rough terrain, under
    the payload and on a limp leg (where 4 of its 5 held-out seeds fall)."""
    sys.path.insert(0, str(HERE))
    try:
        import check
    finally:
        sys.path.remove(str(HERE))
    lines = {line.split(":")[0].split()[1]: line for line in
             check.robustness(__import__("pandas").read_csv(HERE / "results" / "check-robustness.csv"))}
    assert set(lines) == {"rough-terrain", "slope", "leg-damage", "sensor-noise", "payload"}
    for kind in ("slope", "sensor-noise"):
        assert lines[kind].endswith(": no worse"), lines[kind]
    for kind in ("rough-terrain", "payload", "leg-damage"):
        assert lines[kind].endswith(": worse"), lines[kind]
    assert "recommended-tripod 0.04 [0.00, 0.11] (4/5 fell)" in lines["leg-damage"]


def test_roll_and_pitch_of_known_orientations():
    import numpy as np

    sys.path.insert(0, str(HERE))
    try:
        from limp import roll_pitch
    finally:
        sys.path.remove(str(HERE))
    a = np.radians(30.0)
    about_x = np.array([[np.cos(a / 2), np.sin(a / 2), 0, 0]])  # 30 deg about the forward axis
    about_y = np.array([[np.cos(a / 2), 0, np.sin(a / 2), 0]])
    assert np.allclose(roll_pitch(about_x), [[30.0], [0.0]]) and np.allclose(roll_pitch(about_y), [[0.0], [30.0]])
