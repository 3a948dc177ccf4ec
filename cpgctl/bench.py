"""Benchmark: a training run against the bare physics of the same model and substeps, in one run.

Ratios, not absolute times, because shared machines drift (STYLE 15). The bare physics replays
the commanded angles of the timed training through the same model (command + step only), so both
simulate the same motion and the same contacts.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from cpgctl.config import load_run
from cpgctl.controller import PhaseController
from cpgctl.hexapod import Hexapod
from cpgctl.train import train


def bare_replay_seconds(robot, p_deg: np.ndarray) -> float:
    """Wall seconds to command ``p_deg`` (T, 12) and step the physics, nothing else."""
    hexapod = Hexapod(robot)
    hexapod.reset()
    p = np.radians(p_deg)
    start = time.perf_counter()
    for t in range(len(p)):
        hexapod.command(p[t])
        hexapod.step()
    return time.perf_counter() - start


def controller_step_us(n: int = 5000) -> float:
    """Microseconds per controller step (SPEC 4 steps 2-4) on random binary sensors."""
    ctrl = PhaseController.from_run(load_run())
    rng = np.random.default_rng(0)
    x = (rng.random((n, 18)) < 0.5).astype(float)
    d = (rng.random((n, 12)) < 0.2).astype(float)
    start = time.perf_counter()
    for t in range(n):
        ctrl.step(x[t], d[t], d[t], 1.0)
    return (time.perf_counter() - start) / n * 1e6


def run_bench(duration: float = 20.0) -> list[str]:
    run = load_run(duration=duration)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = train(run, Path(tmp) / "bench", force=True)
        train_wall = time.perf_counter() - start
        with h5py.File(result.path) as f:
            p = f["control/p"][()]
    bare_wall = bare_replay_seconds(run.robot, p)
    steps = len(p)
    step_us = controller_step_us()
    return [
        f"simulated {duration:g} s = {steps} network steps of {run.robot.substeps} x {run.robot.timestep * 1e3:g} ms physics",
        f"training (controller + physics + HDF5 log): {train_wall:.2f} s wall, {duration / train_wall:.0f}x real time",
        f"bare physics of the same motion:            {bare_wall:.2f} s wall, {duration / bare_wall:.0f}x real time",
        f"ratio training / bare physics: {train_wall / bare_wall:.2f} (goal < 1.5)",
        f"controller step: {step_us:.1f} us; physics per network step: {bare_wall / steps * 1e6:.1f} us",
    ]
