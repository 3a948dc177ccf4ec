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

from cpgctl.config import RunConfig
from cpgctl.controller import ControllerState, PhaseController
from cpgctl.grossberg import eta_at
from cpgctl.hexapod import Hexapod
from cpgctl.log import LogError, LogWriter, load_arrays, read_status
from cpgctl.loop import STEP_SERIES, UNITS, WEIGHT_SERIES, run_loop
from cpgctl.summary import TRAIN_NAMES, TrainSummary, train_summary
from cpgctl.targets import gait_events, targets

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


def train(run: RunConfig, folder: Path, force: bool = False, progress: Callable[[int], None] | None = None) -> TrainResult:
    """Train one controller; returns where the log is, how it ended and its summary."""
    folder = Path(folder)
    path = folder / TRAIN_LOG
    check_free(path, force)
    hexapod = Hexapod(run.robot)
    hexapod.reset()
    controller = PhaseController.from_run(run)
    dt = run.network.dt
    n_steps = int(round(run.training.duration / dt))
    time = np.arange(n_steps) * dt
    d_e, d_f = targets(gait_events(run.gait), time)
    eta = np.array([eta_at(run.network.eta, t) for t in time])
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(json.loads(run.to_json()), sort_keys=False))
    (folder / "robot.xml").write_text(hexapod.mjcf_xml)
    writer = LogWriter(
        path, "train", log_attrs(run, hexapod, {"log_every": run.training.log_every}), {**STEP_SERIES, **WEIGHT_SERIES},
        units=UNITS,
    )
    write_state(writer, "initial_state", controller.state)
    status = "interrupted"
    try:
        status, steps = run_loop(
            hexapod, controller, d_e, d_f, eta, writer, run.training.log_every, progress=progress
        )
    finally:
        if status == "complete":
            write_state(writer, "final_state", controller.state)
        writer.close(status)
    summary = summarise(path) if status == "complete" else None
    return TrainResult(path, status, steps, summary)


def summarise(path: Path) -> TrainSummary:
    """Compute the training summary of a log and store it in its ``summary`` attribute."""
    arrays, attrs = load_arrays(path, TRAIN_NAMES, kind="train")
    summary = train_summary(arrays, json.loads(attrs["config"]))
    with h5py.File(path, "a") as f:
        f.attrs["summary"] = summary.to_json()
    return summary
