"""Distributed faults (issue 24.3) on a real Dask scheduler and worker processes, with tiny trainings: a worker
SIGKILLed during a training and during a scenario, the scheduler killed mid-sweep, two sweeps on one folder at
once, the output folder deleted or made read-only under a running sweep."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import stat
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pandas as pd
import pytest

from cpgctl.store.runfolder import LOCK_FILE

SWEEP = """\
training: {{duration: {train}}}
scenarios: [phase-shift]
axes:
  architecture: [proposed, self-sense]
  scenario.duration: [{scenario}]
  scenario.t_shift: [3]
seeds: [0]
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """``dask scheduler`` and ``dask worker`` processes (each worker one thread, under its nanny)."""

    def __init__(self, root: Path, workers: int = 2, death_timeout: int = 20):
        self.address = f"tcp://127.0.0.1:{_free_port()}"
        dask = [sys.executable, "-m", "dask"]
        quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.scheduler = subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port",
                                           self.address.rsplit(":", 1)[1], "--no-dashboard"], **quiet)
        self.workers = [subprocess.Popen([*dask, "worker", self.address, "--nthreads", "1", "--no-dashboard",
                                          "--death-timeout", str(death_timeout), "--local-directory", str(root / f"worker{i}")],
                                         **quiet) for i in range(workers)]
        from distributed import Client

        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(workers, timeout=120)  # a loaded machine starts them slowly

    def close(self) -> None:
        for proc in [*self.workers, self.scheduler]:
            if proc.poll() is None:
                proc.terminate()
        for proc in [*self.workers, self.scheduler]:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    yield c
    c.close()


def sweep_file(tmp_path: Path, train: float = 30, scenario: float = 20) -> Path:
    """Two trainings (two architectures), one scenario each; long enough (3000 and 2000 steps) to be caught
    running on a fast machine."""
    path = tmp_path / "faults.yaml"
    path.write_text(SWEEP.format(train=train, scenario=scenario))
    return path


def start(path: Path, out: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cpgctl", "sweep", "run", str(path), "--out", str(out), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(pattern: str, out: Path, timeout: float = 90) -> Path:
    deadline = time.time() + timeout
    while time.time() < deadline:
        found = sorted(out.glob(pattern))
        if found:
            return found[0]
        time.sleep(0.05)
    raise AssertionError(f"no {pattern} under {out} within {timeout} s")


def holder(log: Path) -> int:
    """The pid of the process that holds the run folder of ``log`` (its lock file names it)."""
    deadline = time.time() + 10
    while time.time() < deadline:
        text = (log.parent / LOCK_FILE).read_text().split()
        if text[:1] == ["pid"]:
            return int(text[1])
        time.sleep(0.05)
    raise AssertionError(f"no holder named in {log.parent / LOCK_FILE}")


def statuses(out: Path) -> dict[str, str]:
    result = {}
    for log in out.glob("runs/*/*.h5"):
        with h5py.File(log) as f:
            result[str(log.relative_to(out))] = str(f.attrs["status"])
    return result


def assert_every_row_once(out: Path, points: int = 2) -> pd.DataFrame:
    table = pd.read_parquet(out / "results.parquet")
    assert sorted(table["point"]) == list(range(points)), table[["point", "status"]]
    return table


def finish(proc: subprocess.Popen, timeout: float = 120) -> tuple[int, str]:
    _, err = proc.communicate(timeout=timeout)
    assert "Traceback" not in err, err
    return proc.returncode, err


def break_folder(out: Path, fault: str) -> None:
    """The fault under a running study: OUT deleted, or OUT and everything in it made read-only."""
    if fault == "deleted":
        shutil.rmtree(out)
    else:
        for p in [out, *out.rglob("*")]:
            p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def mend_folder(out: Path) -> None:
    """Writable again, so that pytest can remove it."""
    for p in [out, *out.rglob("*")] if out.exists() else []:
        p.chmod(p.stat().st_mode | stat.S_IWUSR)


# --------------------------------------------------------------------------- a worker SIGKILLed
@pytest.mark.parametrize("during", ["train", "phase-shift"])
def test_a_worker_killed_mid_run_leaves_every_row_once(cluster, tmp_path, during):
    """SIGKILL of the worker process running a training (or a scenario): Dask runs its task again elsewhere,
    the sweep finishes, every point once, every log complete, the killed one kept as interrupted."""
    out = tmp_path / "out"
    # the run killed lasts seconds (a 30 s training or a 20 s scenario took 0.25-0.5 s and a fast machine ended
    # it before the kill): 300 s of training, or 200 s of scenario
    path = sweep_file(tmp_path, train=300) if during == "train" else sweep_file(tmp_path, scenario=200)
    proc = start(path, out, "--scheduler", cluster.address)
    log = wait_for(f"runs/*/{during}*.running.h5", out)
    pid = holder(log)
    assert log.exists(), f"{log} ended before the kill: the test needs a longer run"
    os.kill(pid, signal.SIGKILL)
    code, err = finish(proc)
    assert code == 0, err
    table = assert_every_row_once(out)
    assert (table["status"] == "complete").all(), table[["status", "reason"]]
    logs = statuses(out)
    assert not [p for p in logs if ".running." in p], logs
    assert any(".interrupted." in p and during in p for p in logs), logs  # the killed run, kept beside the new one
    assert all(s == "complete" for p, s in logs.items() if ".interrupted." not in p), logs


# --------------------------------------------------------------------------- the scheduler killed
def test_the_scheduler_killed_stops_the_client_and_a_rerun_resumes(cluster, tmp_path):
    """The client exits 2 with one line within a minute, the workers close their logs as interrupted (none left
    running) and stop; the same command on another scheduler resumes and completes."""
    doomed = Cluster(tmp_path, workers=1, death_timeout=5)
    try:
        path, out = sweep_file(tmp_path, train=200), tmp_path / "out"  # a training of seconds, still running
        proc = start(path, out, "--scheduler", doomed.address)
        log = wait_for("runs/*/train.running.h5", out)
        time.sleep(0.2)
        assert log.exists(), f"{log} ended before the kill: the test needs a longer run"
        doomed.scheduler.kill()
        killed = time.time()
        code, err = finish(proc, timeout=90)
        assert time.time() - killed < 60 and code == 2
        (line,) = [line for line in err.splitlines() if line.startswith("error")]
        assert line.startswith(f"error: --scheduler {doomed.address}: the scheduler was lost mid-sweep"), err
        assert set(pd.read_parquet(out / "results.parquet")["status"]) == {"interrupted"}
        for w in doomed.workers:  # their tasks see the scheduler gone (StopCheck): logs marked, none running
            w.wait(timeout=60)
        logs = statuses(out)
        assert logs and not [p for p in logs if ".running." in p], logs
    finally:
        doomed.close()
    code, err = finish(start(path, out, "--scheduler", cluster.address), timeout=180)
    assert code == 0, err
    assert (assert_every_row_once(out)["status"] == "complete").all()


# --------------------------------------------------------------------------- two sweeps on one folder
def test_a_second_sweep_on_the_same_folder_is_refused(cluster, tmp_path):
    """While one sweep runs into DIR (a long training), a second is refused in one line; the first then stops on
    Ctrl-C as ever, its log marked."""
    path, out = sweep_file(tmp_path, train=200), tmp_path / "out"
    first = start(path, out, "--scheduler", cluster.address)
    wait_for("runs/*/train.running.h5", out)
    second = start(path, out, "--scheduler", cluster.address)
    code, err = finish(second, timeout=60)
    assert first.poll() is None  # refused while the first still runs
    assert code == 2 and len(err.strip().splitlines()) == 1 and "in use by" in err, err
    first.send_signal(signal.SIGINT)
    code, err = finish(first)
    assert code == 130, err
    assert set(assert_every_row_once(out)["status"]) == {"interrupted"}
    logs = statuses(out)
    assert logs and not [p for p in logs if ".running." in p], logs


# --------------------------------------------------------------------------- the folder gone or read-only
@pytest.mark.parametrize("fault", ["deleted", "read-only"])
def test_the_folder_deleted_or_read_only_stops_every_worker(cluster, tmp_path, fault):
    """Every worker stops within a minute (the cluster is free again), the client says so in one line."""
    path, out = sweep_file(tmp_path, train=200), tmp_path / "out"
    proc = start(path, out, "--scheduler", cluster.address)
    wait_for("runs/*/train.running.h5", out)
    time.sleep(0.5)
    break_folder(out, fault)
    hit = time.time()
    try:
        code, err = finish(proc, timeout=90)
        assert time.time() - hit < 60 and code == 2
        (line,) = [line for line in err.splitlines() if line.startswith("error")]
        assert line == f"error: {out}: deleted or made read-only under the running sweep; stopped (the table was " \
                       f"not written)", err
        from distributed import Client

        with Client(cluster.address, timeout="20s") as client:  # nothing left running or queued on the workers
            deadline = time.time() + 60 - (time.time() - hit)
            while any(client.processing().values()) and time.time() < deadline:
                time.sleep(0.2)
            assert not any(client.processing().values()), client.processing()
        assert fault == "read-only" or not out.exists()  # nothing made again under the deleted folder
    finally:
        mend_folder(out)


# --------------------------------------------------------------------------- the folder gone under reproduce
@pytest.mark.parametrize("fault", ["deleted", "read-only"])
def test_the_folder_deleted_or_read_only_under_reproduce_stops_it(tmp_path, fault):
    """`cpgctl reproduce` on its own local cluster: the output folder deleted (or made read-only) while its
    trainings run stops it within a minute with one line and exit 2, no traceback, and none of its worker
    processes is left running (nothing made again under the deleted folder)."""
    import psutil

    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "cpgctl", "reproduce", "--out", str(out), "--duration", "200",
                             "--eval-duration", "100", "--jobs", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = wait_for("*/train.running.h5", out, timeout=120)
    workers = psutil.Process(proc.pid).children(recursive=True)
    assert workers and log.exists(), "the training ended before the fault: the test needs a longer run"
    break_folder(out, fault)
    hit = time.time()
    try:
        code, err = finish(proc, timeout=90)
        assert time.time() - hit < 60 and code == 2, err
        (line,) = [line for line in err.splitlines() if line.startswith("error")]
        assert line == f"error: {out}: deleted or made read-only under the running study; stopped (the report " \
                       f"was not written)", err
        _, alive = psutil.wait_procs(workers, timeout=max(1.0, 60 - (time.time() - hit)))
        assert not alive, [p.cmdline() for p in alive]
        assert fault == "read-only" or not out.exists()  # nothing made again under the deleted folder
    finally:
        mend_folder(out)


def test_a_study_task_never_makes_its_deleted_study_folder_again(tmp_path):
    """Within a study's task (runfolder.study_root) a run folder is made only below the existing study folder: a
    training that starts just after the folder was deleted fails in one line instead of making it again."""
    from cpgctl.store.log import LogError
    from cpgctl.store.runfolder import ensure_folder, study_root

    root = tmp_path / "study"
    with study_root(root):
        root.mkdir()
        assert ensure_folder(root / "runs" / "a").is_dir()  # below it: made
        root.joinpath("runs", "a").rmdir(), root.joinpath("runs").rmdir(), root.rmdir()
        with pytest.raises(LogError, match="deleted under the running study"):
            ensure_folder(root / "runs" / "b")
        assert not root.exists()
        assert ensure_folder(tmp_path / "elsewhere" / "c").is_dir()  # outside the study: as ever
    assert ensure_folder(root / "runs" / "b").is_dir()  # outside a task: parents made as ever
