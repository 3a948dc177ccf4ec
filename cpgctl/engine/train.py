"""Closed-loop training (Sec. V-B, protocol §6): the controller drives the robot from the first step and
learns for the whole run; everything is logged to ``<run folder>/train.h5``.

The run holds its folder's lock from before the first write to the end; the log is written as
``train.running.h5`` and becomes ``train.h5`` only when complete (then ``config.yaml`` and
``robot.xml`` are written beside it), else ``train.<status>.h5`` beside an older result, which is
left as it was (``cpgctl.store.runfolder``).
"""

from __future__ import annotations

import json
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from cpgctl.store import runfolder
from cpgctl.neuro import adaptation
from cpgctl.engine.batch import BATCH, Job, chunks, run_jobs
from cpgctl.config import RunConfig
from cpgctl.neuro.controller import PhaseController
from cpgctl.robot.hexapod import Hexapod
from cpgctl.robot.physics import label as physics_label
from cpgctl.store.log import LogError, read_dataset
from cpgctl.engine.loop import Member, Outcome
from cpgctl.engine.stop import Stop
from cpgctl.store.runfolder import RunExists, check_free, write_state  # noqa: F401  (RunExists: its home is runfolder)
from cpgctl.store.schema import UNITS, WEIGHT_SERIES, first_logged_step, step_series, weight_every
from cpgctl.analysis.summary import TRAIN_NAMES, TrainSummary, train_summary

TRAIN_LOG = runfolder.TRAIN + runfolder.SUFFIX


def default_folder(run: RunConfig, root: Path = Path("results")) -> Path:
    return runfolder.default_folder(run.gait.name, run.architecture.name, run.training.seed, root)


def make_hexapod(run: RunConfig) -> Hexapod:
    """The run's simulated robot, standing at its ``modulation.p_rest``; LogError (one line) when its model file
    is missing or does not load."""
    try:
        return Hexapod(run.robot, p_rest=run.modulation.p_rest)
    except ValueError as err:
        raise LogError(f"robot model '{run.robot.mjcf}': {str(err).splitlines()[0]}") from None


def log_attrs(run: RunConfig, hexapod: Hexapod, kind_attrs: dict, physics: str = "mujoco") -> dict:
    """The attributes every log of a run carries; ``physics`` (``physics.KINDS``) is recorded with its version and
    device as the attribute ``physics`` (e.g. ``mujoco-warp 4.0.0 (cpu)``)."""
    return {
        "seed": run.training.seed,
        "dt": run.network.dt,
        "config": run.to_json(),
        "mjcf": hexapod.mjcf_xml,
        "mujoco_version": mujoco.__version__,
        "physics": physics_label(physics),
        "gait": run.gait.name,
        "architecture": run.architecture.name,
        **kind_attrs,
    }


@dataclass
class TrainResult:
    path: Path
    status: str
    steps: int
    summary: TrainSummary | None
    p: np.ndarray | None = None  # (steps, 12) commanded angles, degrees, float64, when asked for (keep_p)


def train(run: RunConfig, folder: Path, force: bool = False, progress: Callable[[int], None] | None = None,
          log: str = "full", physics: str = "mujoco") -> TrainResult:
    """Train one controller; returns where the log is, how it ended and its summary.

    LogError (one line) for a folder that cannot be written, a missing robot model, a folder in use
    by another run, or a disk that fills up (the log so far is then kept as ``train.failed.h5``)."""
    return train_many([(run, folder)], force=force, progress=progress, log=log, physics=physics)[0]


def train_many(items: list[tuple[RunConfig, Path]], *, force: bool = False,
               progress: Callable[[int], None] | None = None, log: str = "full", batch: int = BATCH,
               nthread: int | None = None, keep_p: bool = False, physics: str = "mujoco",
               stop: Stop | None = None) -> list[TrainResult]:
    """Train several controllers (one run folder each), ``batch`` at a time on one physics batch (same robot
    config each) of ``nthread`` threads (default: one per core) on ``physics`` (``physics.KINDS``); every folder's
    lock is held while its batch runs. ``keep_p``: each result holds the run's commanded angles at every step (at
    any log level). The run folder's ``config.yaml`` names the physics in its first line (a comment). ``stop``
    (cpgctl.engine.stop) stops them, each log closed as interrupted."""
    results: dict[int, TrainResult] = {}
    for group in chunks(list(enumerate(items)), batch):
        with ExitStack() as locks:
            jobs, closers, faults = [], [], []
            try:
                for key, (run, folder) in group:  # a refusal here (folder busy, result there) is raised as it is
                    locks.enter_context(runfolder.FolderLock(Path(folder)))
                    job, closer = _train_job(run, Path(folder), force, log, results, key, faults, keep_p, physics)
                    jobs.append(job)
                    closers.append(closer)
                try:
                    run_jobs(jobs, progress=progress, nthread=nthread, physics=physics, stop=stop)
                except LogError as err:  # a full disk: the logs so far are kept as failed
                    faults.append([err, None])
            finally:
                for closer in closers:  # members that did not stop (Ctrl-C, an error): kept, marked interrupted
                    closer("interrupted" if not faults else "failed")
            if faults:
                err, path = faults[0]
                raise LogError(f"{err or path}; the log so far is kept as {path} (status failed)")
    return [results[k] for k in range(len(items))]


def _failed(faults: list, path: Path) -> None:
    """Note where a failed log is kept: beside the first fault without a path, else as a fault of its own."""
    for fault in faults:
        if fault[1] is None:
            fault[1] = path
            return
    faults.append([None, path])


def _train_job(run: RunConfig, folder: Path, force: bool, log: str, results: dict, key: int, faults: list,
               keep_p: bool = False, physics: str = "mujoco"):
    """One training as a batch job, and a function that closes its log if the member did not stop."""
    check_free(folder / TRAIN_LOG, force)
    hexapod = make_hexapod(run)
    controller = PhaseController.from_run(run)
    n_steps = int(round(run.training.duration / run.network.dt))
    series = step_series(log, "train")
    every = weight_every(log, run.training.log_every, n_steps)
    writer = runfolder.new_log(
        folder, runfolder.TRAIN, "train",
        log_attrs(run, hexapod, {"log_every": run.training.log_every, "log_level": log}, physics),
        {**series, **WEIGHT_SERIES}, units=UNITS, every={name: every for name in WEIGHT_SERIES},
    )
    write_state(writer, "initial_state", controller.member_state(0))
    open_ = [True]

    def finish(outcome: Outcome) -> None:
        summary, status, omega_attrs = None, outcome.status, {}
        try:
            if outcome.omega is not None:  # frequency adaptation (beyond the paper)
                writer.flush()
                omega_attrs = adaptation.write_omega(writer, outcome.omega, run.network)
            if status == "complete":
                write_state(writer, "final_state", outcome.final_state)
                writer.flush()
                # the rows a summary log keeps (its last TRAIN_TAIL s): the summary is the same at every level
                n = writer.file["time"].shape[0]
                rows = slice(first_logged_step("summary", "train", n, run.network.dt), n)
                arrays = {name: read_dataset(writer.file, name, rows) for name in TRAIN_NAMES}
                summary = train_summary(arrays, json.loads(run.to_json()))
        except LogError as err:
            status = "failed"
            faults.append([err, None])
        extra = ({"summary": summary.to_json()} if summary is not None else {}) | omega_attrs
        open_[0] = False
        path, status = runfolder.close_log(writer, runfolder.TRAIN, status, **extra)
        if status == "complete":
            runfolder.write_text(folder / runfolder.CONFIG_FILE, f"# physics: {physics_label(physics)}\n"
                                 + runfolder.config_text(run))
            runfolder.write_text(folder / runfolder.ROBOT_FILE, hexapod.mjcf_xml)
        elif status == "failed":
            _failed(faults, path)
        results[key] = TrainResult(path, status, outcome.steps, summary if status == "complete" else None, outcome.p)

    def close(status: str) -> None:
        if open_[0]:
            open_[0] = False
            path, status = runfolder.close_log(writer, runfolder.TRAIN, status)
            if status == "failed":
                _failed(faults, path)

    member = Member(writer, series, n_steps, every, finish=finish, keep_p=keep_p,
                    log_from=first_logged_step(log, "train", n_steps, run.network.dt))
    return Job(run, controller, member, eta=run.network.eta), close
