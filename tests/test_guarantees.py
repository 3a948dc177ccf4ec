"""README "What is guaranteed", tried as a user would: `python -m cpgctl` in subprocesses, real files."""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import h5py
import pytest
import yaml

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
    ("inf-delta", {}, ["evaluate", "phase-shift", "--run", "r", "--delta", "inf"], ["delta", "finite"]),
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
def trained(tmp_path_factory):
    folder = tmp_path_factory.mktemp("trained")
    proc = cpgctl("train", "--duration", "3", "--out", "run", cwd=folder)
    assert proc.returncode == 0, proc.stderr
    return folder


@pytest.mark.parametrize("args, names", [
    (["--duration", "2"], ["duration", "one gait period (2.23 s)"]),
    (["--delta", "2.23"], ["delta", "less than one gait period"]),
], ids=["duration-under-a-period", "delta-a-whole-period"])
def test_scenario_checked_against_the_trained_gait_before_anything_runs(trained, args, names):
    before = snapshot(trained)
    proc = cpgctl("evaluate", "phase-shift", "--run", "run", "--t-shift", "1", *args, cwd=trained)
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
    assert (proc.returncode, proc.stdout.strip()) == (0, "cpgctl 0.1.0")


def test_shell_completion_offers_shipped_names():
    assert "--install-completion" in cpgctl("--help", cwd=ROOT).stdout
    env = {**os.environ, "_CPGCTL_COMPLETE": "complete_bash", "COMP_WORDS": "cpgctl train --gait ri", "COMP_CWORD": "3"}
    completion = subprocess.run([sys.executable, "-m", "cpgctl"], env=env, capture_output=True, text=True)
    assert completion.stdout.split() == ["ripple"]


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
    assert shipped | modules | {"cpgctl/robots/phantomx.xml"} <= names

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
    proc = cpgctl("plot", run, "--figure", "3", cwd=elsewhere, python=python)
    assert proc.returncode == 0, proc.stderr
    assert (run / "figures" / "fig3.png").is_file()
