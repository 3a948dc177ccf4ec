"""What is guaranteed (README), checked as a user meets it: the command line in a subprocess, real
files, the exit code, a single line on stderr, no traceback, and the bytes of an old result."""

import hashlib
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "TQDM_DISABLE": "1"}  # no progress bars: stderr holds only what the run says


def cpgctl(*args, preexec_fn=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "cpgctl", *map(str, args)], capture_output=True, text=True,
                          env=ENV, cwd=ROOT, preexec_fn=preexec_fn, timeout=timeout)


def start(*args):
    return subprocess.Popen([sys.executable, "-m", "cpgctl", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV, cwd=ROOT)


def wait_for(path: Path, seconds: float = 60) -> None:
    deadline = time.time() + seconds
    while not path.exists() and time.time() < deadline:
        time.sleep(0.1)
    assert path.exists(), path


def one_line_error(result) -> str:
    """The single stderr line of a failed command (asserts it is one line and no traceback)."""
    assert result.returncode not in (0, -signal.SIGSEGV, 139), result.returncode
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


def digest(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.iterdir()) if p.is_file() and not p.name.startswith(".")}


# ---- results and logs

@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A complete 3 s training and a short phase-shift evaluation of it."""
    folder = tmp_path_factory.mktemp("g") / "tripod-proposed-seed0"
    assert cpgctl("train", "--duration", 3, "--out", folder).returncode == 0
    assert cpgctl("evaluate", "phase-shift", "--run", folder, "--duration", 4, "--t-shift", 2).returncode == 0
    return folder


@pytest.fixture
def result(trained, tmp_path):
    """A copy of the trained folder, with the hashes of its files."""
    folder = tmp_path / "run"
    shutil.copytree(trained, folder)
    return folder, digest(folder)


def test_interrupted_force_run_leaves_the_old_result_untouched(result):
    folder, before = result
    proc = start("train", "--duration", 300, "--seed", 1, "--out", folder, "--force")
    wait_for(folder / "train.running.h5")
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err
    after = digest(folder)
    assert {k: after[k] for k in before} == before  # train.h5, config.yaml, robot.xml byte for byte
    with h5py.File(folder / "train.interrupted.h5") as f:
        assert f.attrs["status"] == "interrupted" and f.attrs["seed"] == 1 and f["time"].shape[0] > 0


def test_diverged_force_run_leaves_the_old_result_untouched(result, tmp_path):
    folder, before = result
    robot = yaml.safe_load((ROOT / "configs/robot/phantomx.yaml").read_text())
    robot["flip_tilt"] = 1e-6  # any tilt counts as flipped: the run diverges at once
    (tmp_path / "flip.yaml").write_text(yaml.safe_dump(robot))
    res = cpgctl("train", "--duration", 5, "--robot", tmp_path / "flip.yaml", "--out", folder, "--force")
    assert "diverged" in one_line_error(res) and "train.diverged.h5" in res.stderr
    after = digest(folder)
    assert {k: after[k] for k in before} == before
    assert h5py.File(folder / "train.diverged.h5").attrs["status"] == "diverged"


@pytest.mark.parametrize("second", [["train", "--duration", 3, "--force", "--out"],
                                    ["evaluate", "phase-shift", "--duration", 4, "--t-shift", 2, "--force", "--run"]])
def test_a_second_writer_is_refused_and_names_the_holder(result, second):
    folder, before = result
    first = start("train", "--duration", 300, "--seed", 2, "--force", "--out", folder)
    try:
        wait_for(folder / "train.running.h5")
        res = cpgctl(*second, folder)
        line = one_line_error(res)
        assert res.returncode == 2 and str(folder.resolve()) in line and f"pid {first.pid}" in line
        assert "train" in line.split(f"pid {first.pid}")[1]  # the holder's command
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=60)
    after = digest(folder)
    assert {k: after[k] for k in before} == before


def _file_size_limit(limit: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_full_disk_is_one_line_and_a_failed_readable_log(tmp_path):
    folder = tmp_path / "run"
    res = cpgctl("train", "--duration", 60, "--out", folder, preexec_fn=_file_size_limit(2_000_000))
    line = one_line_error(res)
    assert "no room left" in line and "train.failed.h5" in line
    assert not (folder / "train.h5").exists() and not (folder / "config.yaml").exists()
    with h5py.File(folder / "train.failed.h5") as f:
        n = f["time"].shape[0]
        assert f.attrs["status"] == "failed" and 500 <= n < 6000
        assert f["control/p"].shape[0] == n and np.isfinite(f["control/p"][()]).all()


def test_a_scenario_named_train_never_replaces_the_training_log(result, tmp_path):
    folder, before = result
    scenario = yaml.safe_load((ROOT / "configs/scenario/phase-shift.yaml").read_text())
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**scenario, "name": "train"}))
    res = cpgctl("evaluate", "phase-shift", "--run", folder, "--scenario", tmp_path / "s.yaml",
                 "--duration", 4, "--t-shift", 2, "--force")
    assert res.returncode == 2 and "train" in one_line_error(res)
    assert digest(folder) == before


def test_out_that_is_a_file_or_under_a_file(tmp_path):
    (tmp_path / "f").write_text("mine\n")
    for out in (tmp_path / "f", tmp_path / "f" / "run"):
        res = cpgctl("train", "--duration", 3, "--out", out)
        assert res.returncode == 2 and str(tmp_path / "f") in one_line_error(res)
    assert (tmp_path / "f").read_text() == "mine\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_read_only(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    res = cpgctl("train", "--duration", 3, "--out", ro / "run")
    assert res.returncode == 2 and str(ro) in one_line_error(res)


def test_missing_model_file(tmp_path):
    robot = yaml.safe_load((ROOT / "configs/robot/phantomx.yaml").read_text())
    robot["mjcf"] = "no-such-model.xml"
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(robot))
    res = cpgctl("train", "--duration", 3, "--robot", tmp_path / "robot.yaml", "--out", tmp_path / "run")
    assert res.returncode == 2 and "no-such-model.xml" in one_line_error(res)
    assert not (tmp_path / "run" / "train.h5").exists()


def test_corrupted_final_state_is_a_clean_error(result):
    folder, _ = result
    with h5py.File(folder / "train.h5") as f:
        info = f["final_state/m_sens"].id.get_chunk_info(0)
    with open(folder / "train.h5", "r+b") as f:  # flip one byte inside the compressed chunk
        f.seek(info.byte_offset + info.size // 2)
        byte = f.read(1)
        f.seek(-1, os.SEEK_CUR)
        f.write(bytes([byte[0] ^ 0xFF]))
    res = cpgctl("evaluate", "sensory-cut", "--run", folder, "--duration", 4, "--t-shift", 2)
    line = one_line_error(res)
    assert "corrupted" in line and "final_state/m_sens" in line
    assert not (folder / "sensory-cut.h5").exists()


def test_logs_use_only_standard_filters_with_checksums(trained):
    chunked = []

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.chunks is not None:
            chunked.append(name)
            filters = set(obj._filters)
            assert filters <= {"gzip", "shuffle", "fletcher32"} and obj.fletcher32, (name, filters)

    for log in ("train.h5", "phase-shift.h5", "reference.h5"):
        chunked.clear()
        with h5py.File(trained / log) as f:
            f.visititems(visit)
        assert "control/p" in chunked and len(chunked) > 15, log
    if shutil.which("h5dump"):
        out = subprocess.run(["h5dump", "-d", "/control/p", "-s", "1,0", "-c", "1,3", str(trained / "train.h5")],
                             capture_output=True, text=True).stdout
        printed = [float(v) for v in out.split("(1,0):")[1].split("}")[0].split(",")]
        with h5py.File(trained / "train.h5") as f:
            np.testing.assert_allclose(printed, f["control/p"][1, :3], rtol=1e-5)  # a standard client reads the values


def test_compare_and_figure_8_refuse_a_log_of_another_training(result, tmp_path):
    folder, _ = result
    other = tmp_path / "other"
    assert cpgctl("train", "--duration", 3, "--gait", "ripple", "--out", other).returncode == 0
    shutil.copy(other / "train.h5", folder / "train.h5")  # the folder retrained: its phase-shift.h5 is stale
    for args in (["evaluate", "compare", folder, "--csv", tmp_path / "c.csv"], ["plot", folder, "--figure", "8"]):
        res = cpgctl(*args)
        line = one_line_error(res)
        assert res.returncode == 2 and str(folder / "phase-shift.h5") in line and "another training" in line
    assert not (tmp_path / "c.csv").exists()


def test_figure_8_refuses_a_ripple_run_in_a_panel(tmp_path):
    folder = tmp_path / "ripple-self-sense-seed0"
    assert cpgctl("train", "--duration", 3, "--gait", "ripple", "--architecture", "self-sense",
                  "--out", folder).returncode == 0
    assert cpgctl("evaluate", "phase-shift", "--run", folder, "--duration", 4, "--t-shift", 2).returncode == 0
    res = cpgctl("plot", folder, "--figure", "8")
    line = one_line_error(res)
    assert res.returncode == 2 and "ripple" in line and "figure 8" in line


def test_a_write_that_fails_anyway_is_one_line_never_a_segfault(tmp_path):
    """Without the room check (patched out), the write past RLIMIT_FSIZE fails inside HDF5."""
    code = "import cpgctl.log as log; log.room = lambda path: float('inf'); from cpgctl.cli import app; app()"
    res = subprocess.run([sys.executable, "-c", code, "train", "--duration", "60", "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, env=ENV, cwd=ROOT, preexec_fn=_file_size_limit(2_000_000),
                         timeout=120)
    assert res.returncode == 1 and "writing the log failed" in one_line_error(res)


def test_plot_refuses_an_output_folder_in_use(tmp_path):
    folder = tmp_path / "run"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from cpgctl.runfolder import FolderLock; "
         "lock = FolderLock(sys.argv[1]).__enter__(); print('held', flush=True); time.sleep(60)", str(folder / "figures")],
        stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert holder.stdout.readline().strip() == "held"
        res = cpgctl("plot", folder, "--figure", "3")
        assert res.returncode == 2 and f"pid {holder.pid}" in one_line_error(res)
        assert not (folder / "figures" / "fig3.png").exists()
    finally:
        holder.kill()
        holder.wait()
