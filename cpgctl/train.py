"""Closed-loop training (Sec. V-B, SPEC 6): the controller drives the robot from the first step and
learns for the whole run; everything is logged to ``<run folder>/train.h5``.

The run holds its folder's lock from before the first write to the end; the log is written as
``train.running.h5`` and becomes ``train.h5`` only when complete (then ``config.yaml`` and
``robot.xml`` are written beside it), else ``train.<status>.h5`` beside an older result, which is
left as it was (``cpgctl.runfolder``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import yaml

from cpgctl import runfolder
from cpgctl.config import RobotConfig, RunConfig
from cpgctl.controller import PhaseController
from cpgctl.grossberg import eta_at
from cpgctl.hexapod import Hexapod
from cpgctl.log import LogError, read_dataset
from cpgctl.loop import STEP_SERIES, UNITS, WEIGHT_SERIES, run_loop
from cpgctl.runfolder import RunExists, check_free, write_state  # noqa: F401  (RunExists: its home is runfolder)
from cpgctl.summary import TRAIN_NAMES, TrainSummary, train_summary
from cpgctl.targets import gait_events, targets

TRAIN_LOG = runfolder.TRAIN + runfolder.SUFFIX


def default_folder(run: RunConfig, root: Path = Path("results")) -> Path:
    return runfolder.default_folder(run.gait.name, run.architecture.name, run.training.seed, root)


def make_hexapod(robot: RobotConfig) -> Hexapod:
    """The simulated robot; LogError (one line) when its model file is missing or does not load."""
    try:
        return Hexapod(robot)
    except ValueError as err:
        raise LogError(f"robot model '{robot.mjcf}': {str(err).splitlines()[0]}") from None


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


@dataclass
class TrainResult:
    path: Path
    status: str
    steps: int
    summary: TrainSummary | None


def train(run: RunConfig, folder: Path, force: bool = False, progress: Callable[[int], None] | None = None) -> TrainResult:
    """Train one controller; returns where the log is, how it ended and its summary.

    LogError (one line) for a folder that cannot be written, a missing robot model, a folder in use
    by another run, or a disk that fills up (the log so far is then kept as ``train.failed.h5``)."""
    folder = Path(folder)
    with runfolder.FolderLock(folder):
        check_free(folder / TRAIN_LOG, force)
        hexapod = make_hexapod(run.robot)
        hexapod.reset()
        controller = PhaseController.from_run(run)
        dt = run.network.dt
        n_steps = int(round(run.training.duration / dt))
        time = np.arange(n_steps) * dt
        d_e, d_f = targets(gait_events(run.gait), time)
        eta = np.array([eta_at(run.network.eta, t) for t in time])
        writer = runfolder.new_log(
            folder, runfolder.TRAIN, "train", log_attrs(run, hexapod, {"log_every": run.training.log_every}),
            {**STEP_SERIES, **WEIGHT_SERIES}, units=UNITS,
            every={name: run.training.log_every for name in WEIGHT_SERIES},
        )
        status, steps, summary, fault = "interrupted", 0, None, None
        try:
            write_state(writer, "initial_state", controller.state)
            loop_status, steps = run_loop(
                hexapod, controller, d_e, d_f, eta, writer, run.training.log_every, progress=progress
            )
            if loop_status == "complete":
                write_state(writer, "final_state", controller.state)
                writer.flush()
                arrays = {n: read_dataset(writer.file, n) for n in TRAIN_NAMES}
                summary = train_summary(arrays, json.loads(run.to_json()))
            status = loop_status
        except LogError as err:
            status, fault = "failed", err
        except Exception:
            status = "failed"
            raise
        finally:
            extra = {"summary": summary.to_json()} if summary is not None else {}
            path, status = runfolder.close_log(writer, runfolder.TRAIN, status, **extra)
        if fault is not None or status == "failed":
            raise LogError(f"{fault or path}; the log so far is kept as {path} (status failed)")
        if status == "complete":
            runfolder.write_text(folder / runfolder.CONFIG_FILE, yaml.safe_dump(json.loads(run.to_json()), sort_keys=False))
            runfolder.write_text(folder / runfolder.ROBOT_FILE, hexapod.mjcf_xml)
    return TrainResult(path, status, steps, summary if status == "complete" else None)
