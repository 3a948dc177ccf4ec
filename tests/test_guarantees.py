"""README "What is guaranteed", tried as a user would: `python -m cpgctl` in subprocesses, real files."""

import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import sysconfig
import time
import zipfile
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from cpgctl import api
from helpers import copy_run

ROOT = Path(__file__).resolve().parents[1]


def cpgctl(*args, cwd, python=sys.executable, timeout=120):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run([str(python), "-m", "cpgctl", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` with its bytes: what 'nothing written' compares."""
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ---- inputs and installation
SWING = {1: 0.0, 6: 0.0, 3: 0.0, 2: 0.5, 5: 0.5, 4: 0.5}


def gait(**changes):
    return {"name": "g", "period": 2.23, "swing_duration": 0.5, "swing_start": SWING, **changes}


def scenario(**changes):
    return {"name": "s", "kind": "phase-shift", "duration": 10.0, "t_shift": 2.0, **changes}


# (id, files to write: name -> YAML text or bytes, arguments, what the one line must name)
BAD_INPUTS = [
    ("duplicate-key", {"g.yaml": "name: g\nperiod: 2.0\nperiod: 3.0\n"}, ["train", "--gait", "g.yaml"],
     ["g.yaml", "duplicate key 'period'"]),
    ("binary", {"r.yaml": b"\x89HDF\r\n\x1a\n\xff\xfe\x00\x00"}, ["train", "--config", "r.yaml"], ["r.yaml", "UTF-8"]),
    ("utf-16", {"r.yaml": "gait: tripod\n".encode("utf-16")}, ["train", "--config", "r.yaml"], ["r.yaml", "UTF-8"]),
    ("device", {}, ["train", "--config", "/dev/null"], ["/dev/null", "not a regular file"]),
    ("yaml-list", {"r.yaml": "- gait\n- tripod\n"}, ["train", "--config", "r.yaml"], ["r.yaml", "mapping"]),
    ("bool-period", {"g.yaml": yaml.safe_dump(gait(period=True))}, ["train", "--gait", "g.yaml"],
     ["g.yaml", "period", "valid number"]),
    ("tiny-period", {"g.yaml": yaml.safe_dump(gait(period=1e-300))}, ["train", "--gait", "g.yaml"],
     ["g.yaml", "period", ">= 0.1 and <= 100"]),
    ("huge-alpha", {"n.yaml": "matsuoka: {alpha: 1e300}\n"}, ["train", "--network", "n.yaml"],
     ["n.yaml", "matsuoka.alpha", "<= 100"]),
    ("inf-eps", {"n.yaml": "eps_sensory: .inf\n"}, ["train", "--network", "n.yaml"], ["n.yaml", "eps_sensory", "finite"]),
    ("nan-tibia", {"b.yaml": "tibia_stance: .nan\n"}, ["train", "--robot", "b.yaml"], ["b.yaml", "tibia_stance", "finite"]),
    ("path-name", {"g.yaml": yaml.safe_dump(gait(name="../../x"))}, ["train", "--gait", "g.yaml"], ["g.yaml", "name"]),
    ("inf-duration", {}, ["train", "--duration", "inf"], ["--duration", "finite"]),
    ("huge-duration", {}, ["train", "--duration", "1e9"], ["--duration", "100000 s"]),
    ("short-duration", {}, ["train", "--duration", "0.004"], ["--duration", "one gait period (2.23 s)", "100000 s"]),
    ("huge-seed", {}, ["train", "--seed", str(10**30)], ["--seed", "4294967295"]),
    ("inf-delta", {}, ["evaluate", "phase-shift", "--run", "r", "--delta", "inf"], ["--delta", "finite"]),
    ("scenario-named-train", {"s.yaml": yaml.safe_dump(scenario(name="train"))},
     ["evaluate", "phase-shift", "--run", "r", "--scenario", "s.yaml"], ["s.yaml", "name", "train or reference"]),
    ("scenario-named-a-partial", {"s.yaml": yaml.safe_dump(scenario(name="Reference.interrupted"))},
     ["evaluate", "phase-shift", "--run", "r", "--scenario", "s.yaml"], ["s.yaml", "name", "train or reference"]),
    ("no-error-legs", {"s.yaml": yaml.safe_dump(scenario(error_legs=[]))},
     ["evaluate", "phase-shift", "--run", "r", "--scenario", "s.yaml"], ["s.yaml", "error_legs"]),
    ("inf-threshold", {"s.yaml": "name: s\nkind: phase-shift\nrecovery_threshold: .inf\n"},
     ["evaluate", "phase-shift", "--run", "r", "--scenario", "s.yaml"], ["s.yaml", "recovery_threshold"]),
    ("csv-folder", {"r/x.txt": "x"}, ["evaluate", "compare", "r", "--csv", "r"], ["--csv", "folder"]),
    ("reproduce-inf", {}, ["reproduce", "--eval-duration", "inf", "--out", "rp"], ["duration", "finite"]),
    ("reproduce-extra-seeds", {}, ["reproduce", "--seeds", "3", "--extra-seeds", "4", "--out", "rp"],
     ["--extra-seeds", "between 1 and --seeds (3)", "4"]),
    ("seed-not-an-int", {}, ["train", "--seed", "1.5"], ["'--seed'", "cpgctl train --help"]),
    ("unknown-option", {}, ["train", "--bogus"], ["--bogus"]),
]


@pytest.mark.parametrize("files, args, names", [case[1:] for case in BAD_INPUTS], ids=[case[0] for case in BAD_INPUTS])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, files, args, names):
    for name, content in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        getattr(tmp_path / name, "write_bytes" if isinstance(content, bytes) else "write_text")(content)
    before = snapshot(tmp_path)
    proc = cpgctl(*args, cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    assert (proc.returncode, len(lines)) == (2, 1), proc.stderr
    assert "Traceback" not in proc.stderr and all(n in lines[0] for n in names), lines[0]
    assert snapshot(tmp_path) == before


@pytest.fixture(scope="module")
def trained(trained_run):  # the shared training (tests/conftest.py): a folder with train.h5 alone, read-only
    return trained_run.folder


@pytest.mark.parametrize("args, names", [
    (["--duration", "2"], ["duration", "one gait period (2.23 s)"]),
    (["--delta", "2.23"], ["delta", "less than one gait period"]),
], ids=["duration-under-a-period", "delta-a-whole-period"])
def test_scenario_checked_against_the_trained_gait_before_anything_runs(trained, args, names):
    before = snapshot(trained)
    proc = cpgctl("evaluate", "phase-shift", "--run", trained.name, "--t-shift", "1", *args, cwd=trained.parent)
    lines = proc.stderr.strip().splitlines()
    assert (proc.returncode, len(lines)) == (2, 1) and all(n in lines[0] for n in names), proc.stderr
    assert snapshot(trained) == before  # no reference.h5 either


def test_command_line_beats_run_file_beats_defaults(tmp_path):
    """--gait and --seed beat the run file's; the run file's duration beats the default 400 s; the log records that."""
    (tmp_path / "run.yaml").write_text("gait: ripple\narchitecture: self-sense\ntraining: {seed: 5, duration: 3.0}\n")
    proc = cpgctl("train", "--config", "run.yaml", "--gait", "caterpillar", "--seed", "2", "--out", "x", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(tmp_path / "x" / "train.h5") as f:
        logged = json.loads(f.attrs["config"])
    written = yaml.safe_load((tmp_path / "x" / "config.yaml").read_text())
    for run in (logged, written):
        assert (run["gait"]["name"], run["architecture"]["name"]) == ("caterpillar", "self-sense")
        assert (run["training"]["seed"], run["training"]["duration"]) == (2, 3.0)


def test_version():
    proc = cpgctl("--version", cwd=ROOT)
    assert (proc.returncode, proc.stdout.strip()) == (0, "cpgctl 0.2.0")


def test_shell_completion_offers_shipped_names():
    assert "--install-completion" in cpgctl("--help", cwd=ROOT).stdout
    env = {**os.environ, "_CPGCTL_COMPLETE": "complete_bash", "COMP_WORDS": "cpgctl train --gait ri", "COMP_CWORD": "3"}
    completion = subprocess.run([sys.executable, "-m", "cpgctl"], env=env, capture_output=True, text=True)
    assert completion.stdout.split() == ["ripple", "ripple-short-retraction"]


def test_flags_show_as_flags():
    train_help = cpgctl("train", "--help", cwd=ROOT).stdout
    assert "--force " in train_help and "<bool>" not in train_help


def test_wheel_installs_and_runs_from_any_folder(tmp_path):
    """Build the wheel offline, install it (no deps, no index) into a fresh venv whose dependencies
    come from this one, then train and plot from an unrelated folder."""
    src = tmp_path / "src"
    for name in ("cpgctl", "configs"):
        shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run([*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", tmp_path / "dist", src],
                   check=True, capture_output=True)
    (wheel,) = (tmp_path / "dist").glob("cpgctl-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {f"cpgctl/configs/{p.relative_to(ROOT / 'configs')}" for p in (ROOT / "configs").rglob("*.yaml")}
    modules = {str(p.relative_to(ROOT)) for p in (ROOT / "cpgctl").rglob("*.py")}
    assert shipped | modules | {"cpgctl/robot/models/phantomx.xml"} <= names
    studies_only = {"modulation/femur-peak-search.yaml", "modulation/coxa-stance-ends.yaml",
                    "gait/caterpillar-middle-brake.yaml", "sweep/synchronisation.yaml", "sweep/robustness.yaml",
                    "sweep/frequency.yaml"}  # research/<study>/ holds them; the wheel ships what a user needs
    assert not {f"cpgctl/configs/{n}" for n in studies_only} & names and not any(n.startswith("research/") for n in names)

    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", env], check=True)
    python = env / "bin" / "python"
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    (Path(purelib) / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([*pip, "--python", python, "install", "--no-deps", "--no-index", "--ignore-installed", wheel],
                   check=True, capture_output=True)

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = subprocess.run([python, "-c", "import cpgctl; print(cpgctl.__file__)"], cwd=elsewhere,
                           check=True, capture_output=True, text=True).stdout.strip()
    assert Path(where).is_relative_to(env)
    script = env / "bin" / "cpgctl"
    proc = subprocess.run([script, "train", "--gait", "ripple", "--duration", "3"], cwd=elsewhere,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    run = elsewhere / "results" / "ripple-proposed-seed0"
    assert (run / "train.h5").is_file()
    # the training compiled the controller kernel into the installed package's cache; a new process loads it
    # (the module itself, not compiled_kernel(): the cache is there whether or not this CPU passes the self-check)
    hits = subprocess.run([python, "-c", "from cpgctl.neuro import kernel as k; print(sum("
                           "sum(f.stats.cache_hits.values()) - 10 * sum(f.stats.cache_misses.values()) for f in "
                           "(k.rbf_exponent, k.phase_velocity, k.euler_step)))"], cwd=elsewhere, check=True,
                          capture_output=True, text=True).stdout.strip()
    assert hits == "3"
    proc = cpgctl("plot", run, "--figure", "3", cwd=elsewhere, python=python)
    assert proc.returncode == 0, proc.stderr
    assert (run / "figures" / "fig3.png").is_file()


# ---- results and logs
ENV = {**os.environ, "TQDM_DISABLE": "1"}  # no progress bars: stderr holds only what the run says


def run_cli(*args, preexec_fn=None, timeout=120):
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


@pytest.fixture(scope="module")
def evaluated(shifted_run):
    """A complete 4 s training and a short phase-shift evaluation of it, shared (tests/conftest.py): read-only. The
    API made them; what is tried here is what the command line then does to such a folder."""
    return shifted_run.folder


@pytest.fixture
def result(evaluated, tmp_path):
    """A copy of the trained folder, with the hashes of its files."""
    folder = copy_run(evaluated, tmp_path / "run")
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
    res = run_cli("train", "--duration", 5, "--robot", tmp_path / "flip.yaml", "--out", folder, "--force")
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
        res = run_cli(*second, folder)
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
    res = run_cli("train", "--duration", 60, "--out", folder, preexec_fn=_file_size_limit(2_000_000))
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
    res = run_cli("evaluate", "phase-shift", "--run", folder, "--scenario", tmp_path / "s.yaml",
                 "--duration", 4, "--t-shift", 2, "--force")
    assert res.returncode == 2 and "train" in one_line_error(res)
    assert digest(folder) == before


def test_out_that_is_a_file_or_under_a_file(tmp_path):
    (tmp_path / "f").write_text("mine\n")
    for out in (tmp_path / "f", tmp_path / "f" / "run"):
        res = run_cli("train", "--duration", 3, "--out", out)
        assert res.returncode == 2 and str(tmp_path / "f") in one_line_error(res)
    assert (tmp_path / "f").read_text() == "mine\n"


def read_only_cli(ro: Path, *args):
    """cpgctl with the folder ``ro`` read-only to it: by its mode, or for root (to which modes mean
    nothing) by a read-only bind mount in a private mount namespace."""
    if os.geteuid() != 0:
        ro.chmod(0o555)
        return run_cli(*args)
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-m", "true"]).returncode != 0:
        pytest.skip("root without mount namespaces: no way to make a folder read-only to it")
    script = 'mount --bind "$0" "$0" && mount -o remount,bind,ro "$0" && shift && exec "$@"'
    return subprocess.run(["unshare", "-m", "sh", "-c", script, str(ro), "--", sys.executable, "-m", "cpgctl",
                           *map(str, args)], capture_output=True, text=True, env=ENV, cwd=ROOT, timeout=120)


def test_out_read_only(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    res = read_only_cli(ro, "train", "--duration", 3, "--out", ro / "run")
    assert res.returncode == 2 and str(ro) in one_line_error(res)
    assert not any(ro.iterdir())


def test_missing_model_file(tmp_path):
    robot = yaml.safe_load((ROOT / "configs/robot/phantomx.yaml").read_text())
    robot["mjcf"] = "no-such-model.xml"
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(robot))
    res = run_cli("train", "--duration", 3, "--robot", tmp_path / "robot.yaml", "--out", tmp_path / "run")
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
    res = run_cli("evaluate", "sensory-cut", "--run", folder, "--duration", 4, "--t-shift", 2)
    line = one_line_error(res)
    assert "corrupted" in line and "final_state/m_sens" in line
    assert not (folder / "sensory-cut.h5").exists()


def test_logs_use_only_standard_filters_with_checksums(evaluated):
    chunked = []

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.chunks is not None:
            chunked.append(name)
            filters = set(obj._filters)
            assert filters <= {"gzip", "shuffle", "fletcher32"} and obj.fletcher32, (name, filters)

    for log in ("train.h5", "phase-shift.h5", "reference.h5"):
        chunked.clear()
        with h5py.File(evaluated / log) as f:
            f.visititems(visit)
        assert "control/p" in chunked and len(chunked) > 15, log
    if shutil.which("h5dump"):
        out = subprocess.run(["h5dump", "-d", "/control/p", "-s", "1,0", "-c", "1,3", str(evaluated / "train.h5")],
                             capture_output=True, text=True).stdout
        printed = [float(v) for v in out.split("(1,0):")[1].split("}")[0].split(",")]
        with h5py.File(evaluated / "train.h5") as f:
            np.testing.assert_allclose(printed, f["control/p"][1, :3], rtol=1e-5)  # a standard client reads the values


def test_compare_and_figure_8_refuse_a_log_of_another_training(result, tmp_path):
    folder, _ = result
    other = tmp_path / "other"
    assert api.train(gait="ripple", duration=3, out=other, progress=False).status == "complete"
    shutil.copy(other / "train.h5", folder / "train.h5")  # the folder retrained: its phase-shift.h5 is stale
    for args in (["evaluate", "compare", folder, "--csv", tmp_path / "c.csv"], ["plot", folder, "--figure", "8"]):
        res = run_cli(*args)
        line = one_line_error(res)
        assert res.returncode == 2 and str(folder / "phase-shift.h5") in line and "another training" in line
    assert not (tmp_path / "c.csv").exists()


def test_figure_8_refuses_a_ripple_run_in_a_panel(tmp_path):
    folder = tmp_path / "ripple-self-sense-seed0"
    assert api.train("ripple", "self-sense", duration=3, out=folder, progress=False).status == "complete"
    assert api.evaluate(folder, "phase-shift", duration=4, t_shift=2, progress=False).status == "complete"
    res = run_cli("plot", folder, "--figure", "8")
    line = one_line_error(res)
    assert res.returncode == 2 and "ripple" in line and "figure 8" in line


def test_a_write_that_fails_anyway_is_one_line_never_a_segfault(tmp_path):
    """Without the room check (patched out), the write past RLIMIT_FSIZE fails inside HDF5."""
    code = "import cpgctl.store.log as log; log.room = lambda path: float('inf'); from cpgctl.cli.app import app; app()"
    res = subprocess.run([sys.executable, "-c", code, "train", "--duration", "60", "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, env=ENV, cwd=ROOT, preexec_fn=_file_size_limit(2_000_000),
                         timeout=120)
    assert res.returncode == 1 and "writing the log failed" in one_line_error(res)


def test_plot_refuses_an_output_folder_in_use(tmp_path):
    folder = tmp_path / "run"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from cpgctl.store.runfolder import FolderLock; "
         "lock = FolderLock(sys.argv[1]).__enter__(); print('held', flush=True); time.sleep(60)", str(folder / "figures")],
        stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert holder.stdout.readline().strip() == "held"
        res = run_cli("plot", folder, "--figure", "3")
        assert res.returncode == 2 and f"pid {holder.pid}" in one_line_error(res)
        assert not (folder / "figures" / "fig3.png").exists()
    finally:
        holder.kill()
        holder.wait()


def test_an_interrupt_python_would_ignore_is_raised_again(capsys, monkeypatch):
    """A Ctrl-C landing in a __del__ or a weakref callback reaches sys.unraisablehook: the commands' hook raises
    it again in the main thread (an interruption, exit 130) instead of printing an ignored traceback and going
    on (a rare failure of test_interrupted_reproduce_marks_logs_and_stops_workers)."""
    import sys
    import time

    from cpgctl.cli.errors import redeliver_interrupt

    class Raises:
        def __init__(self, error):
            self.error = error

        def __del__(self):
            raise self.error

    monkeypatch.setattr(sys, "unraisablehook", redeliver_interrupt)
    with pytest.raises(KeyboardInterrupt):
        Raises(KeyboardInterrupt())  # dropped at once: its __del__ raises where Python ignores exceptions
        time.sleep(1.0)  # the interrupt arrives at the main thread's next check
    assert "Traceback" not in capsys.readouterr().err
    Raises(ValueError("not an interrupt"))
    assert "ValueError: not an interrupt" in capsys.readouterr().err  # anything else: Python's own hook, as before
