"""Closed-loop training (Sec. V-B, SPEC 6): the controller drives the robot from the first step and
learns for the whole run; everything is logged to ``<run folder>/train.h5``."""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable

import h5py
import mujoco
import numpy as np
import yaml

from cpgctl.batch import BATCH, Job, chunks, run_jobs
from cpgctl.config import RunConfig
from cpgctl.controller import ControllerState, PhaseController
from cpgctl.hexapod import Hexapod
from cpgctl.log import LogError, LogWriter, load_arrays, read_status
from cpgctl.loop import Member, Outcome
from cpgctl.schema import UNITS, WEIGHT_SERIES, first_logged_step, step_series, weight_every
from cpgctl.summary import TRAIN_NAMES, TrainSummary, train_summary

TRAIN_LOG = "train.h5"


class RunExists(RuntimeError):
    """A result is already there and --force was not given."""


def default_folder(run: RunConfig, root: Path = Path("results")) -> Path:
    return root / f"{run.gait.name}-{run.architecture.name}-seed{run.training.seed}"


def check_free(path: Path, force: bool) -> None:
    """Refuse to replace an existing log unless ``force``."""
    status = read_status(path)
    if path.exists() and not force:
        what = f"status {status}" if status else "not a readable log"
        raise RunExists(f"{path} exists ({what}); use --force to replace it")


def log_attrs(run: RunConfig, hexapod: Hexapod, kind_attrs: dict) -> dict:
    return {
        "seed": run.training.seed,
        "dt": run.network.dt,
        "config": run.to_json(),
        "mjcf": hexapod.mjcf_xml,
        "mujoco_version": mujoco.__version__,
        "gait": run.gait.name,
        "architecture": run.architecture.name,
        **kind_attrs,
    }


def write_state(writer: LogWriter, group: str, state: ControllerState) -> None:
    """A controller state in full precision (what evaluation starts from)."""
    for f in fields(state):
        writer.write(f"{group}/{f.name}", getattr(state, f.name))


def read_state(path: Path, group: str = "final_state") -> ControllerState:
    arrays, _ = load_arrays(path, [f"{group}/{f.name}" for f in fields(ControllerState)])
    missing = [f.name for f in fields(ControllerState) if f"{group}/{f.name}" not in arrays]
    if missing:
        raise LogError(f"{path}: has no {group} (the run did not finish writing it)")
    return ControllerState(**{f.name: arrays[f"{group}/{f.name}"] for f in fields(ControllerState)})


@dataclass
class TrainResult:
    path: Path
    status: str
    steps: int
    summary: TrainSummary | None


def train(run: RunConfig, folder: Path, force: bool = False, progress: Callable[[int], None] | None = None,
          log: str = "full") -> TrainResult:
    """Train one controller; returns where the log is, how it ended and its summary."""
    return train_many([(run, folder)], force=force, progress=progress, log=log)[0]


def _train_job(run: RunConfig, folder: Path, force: bool, log: str, results: dict, key: int) -> Job:
    folder = Path(folder)
    path = folder / TRAIN_LOG
    check_free(path, force)
    hexapod = Hexapod(run.robot)
    controller = PhaseController.from_run(run)
    n_steps = int(round(run.training.duration / run.network.dt))
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(json.loads(run.to_json()), sort_keys=False))
    (folder / "robot.xml").write_text(hexapod.mjcf_xml)
    series = step_series(log, "train")
    writer = LogWriter(
        path, "train", log_attrs(run, hexapod, {"log_every": run.training.log_every, "log_level": log}),
        {**series, **WEIGHT_SERIES}, units=UNITS,
    )
    write_state(writer, "initial_state", controller.member_state(0))

    def finish(outcome: Outcome) -> None:
        if outcome.status == "complete":
            write_state(writer, "final_state", outcome.final_state)
        writer.close(outcome.status)
        summary = summarise(path) if outcome.status == "complete" else None
        results[key] = TrainResult(path, outcome.status, outcome.steps, summary)

    member = Member(writer, series, n_steps, weight_every(log, run.training.log_every, n_steps), finish=finish,
                    log_from=first_logged_step(log, "train", n_steps, run.network.dt))
    return Job(run, controller, member, eta=run.network.eta)


def train_many(items: list[tuple[RunConfig, Path]], *, force: bool = False,
               progress: Callable[[int], None] | None = None, log: str = "full", batch: int = BATCH,
               nthread: int | None = None) -> list[TrainResult]:
    """Train several controllers, ``batch`` at a time on one physics batch (same robot config each) of
    ``nthread`` threads (default: one per core)."""
    results: dict[int, TrainResult] = {}
    for group in chunks(list(enumerate(items)), batch):
        jobs = []
        try:
            for key, (run, folder) in group:
                jobs.append(_train_job(run, folder, force, log, results, key))
            run_jobs(jobs, progress=progress, nthread=nthread)
        finally:
            for job in jobs:  # members that did not finish (Ctrl-C, an error): readable, marked interrupted
                job.member.writer.close("interrupted")
    return [results[k] for k in range(len(items))]


def summarise(path: Path) -> TrainSummary:
    """Compute the training summary of a log and store it in its ``summary`` attribute."""
    arrays, attrs = load_arrays(path, TRAIN_NAMES, kind="train")
    summary = train_summary(arrays, json.loads(attrs["config"]))
    with h5py.File(path, "a") as f:
        f.attrs["summary"] = summary.to_json()
    return summary
