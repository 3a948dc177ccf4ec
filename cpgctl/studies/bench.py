"""Benchmark: trainings against the bare physics of the same model, motions and cores, in one run.

Ratios, not absolute times, because shared machines drift. The bare physics replays the
commanded angles of the timed trainings through the same model (command + step only), so both
simulate the same motion and the same contacts: one run on one MjData (``mj_step``), replayed block by
block between the blocks of the timed training itself (``interleaved_single``: this host's speed moves by
tens of percent within seconds), and a batch of runs on ``mujoco.batch`` over every core. The batch of
trainings runs once as one batch in one process (``batch.run_jobs``: one lane per core, each lane's physics
on its own thread) and once as one batch per core in as many processes (one thread each; what ``cpgctl
reproduce`` does).
"""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from cpgctl.config import load_run
from cpgctl.neuro.controller import PhaseController
from cpgctl.robot.hexapod import Hexapod, HexapodBatch
from cpgctl.engine.loop import CHECK_EVERY
from cpgctl.engine.train import train_many


def bare_batch_seconds(robot, p_deg: np.ndarray) -> float:
    """Wall seconds to command ``p_deg`` (T, B, 12) and step the B robots' physics together, nothing else."""
    physics = HexapodBatch(robot, p_deg.shape[1])
    start = time.perf_counter()
    for t in range(len(p_deg)):
        physics.command(p_deg[t])
        physics.step()
    return time.perf_counter() - start


def controller_step_us(batch: int = 1, n: int = 2000, kernel: bool | None = None) -> float:
    """Microseconds per controller step (protocol §4 steps 2-4) of ``batch`` members on random binary sensors;
    ``kernel=False``: the numpy path (else the compiled one where available, see ``PhaseController``)."""
    ctrl = PhaseController.stack([PhaseController.from_run(load_run(), seed=s, kernel=kernel) for s in range(batch)])
    rng = np.random.default_rng(0)
    x = (rng.random((n, batch, 18)) < 0.5).astype(float)
    d = (rng.random((n, batch, 12)) < 0.2).astype(float)
    eta = np.ones(batch)
    start = time.perf_counter()
    for t in range(n):
        ctrl.step(x[t], d[t], d[t], eta)
    return (time.perf_counter() - start) / n * 1e6


def kernel_load_seconds() -> float:
    """Wall seconds a fresh process spends making the compiled kernel ready (numba's import, the cached
    code's load, or its compile on a cold cache, and the self-check): paid once per process, inside the
    timed trainings' first. NaN when the kernel is unavailable or off."""
    code = ("import time; from cpgctl.neuro.controller import compiled_kernel; t = time.perf_counter(); "
            "k = compiled_kernel(); print(time.perf_counter() - t if k is not None else 'nan')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return float(out.stdout.strip() or "nan")


def read_us(robot, batch: int = 1, n: int = 2000) -> float:
    """Microseconds per sensor and pose read (``HexapodBatch.read``) of ``batch`` robots."""
    physics = HexapodBatch(robot, batch)
    physics.step()
    start = time.perf_counter()
    for _ in range(n):
        physics.read()
    return (time.perf_counter() - start) / n * 1e6


def _train_group(duration: float, seeds: list[int], tmp: Path, log: str, nthread: int | None,
                 physics: str = "mujoco") -> list[np.ndarray]:
    """The commanded angles (T, 12) of each training, kept by the loop (a log at compact or summary has not
    every step's)."""
    items = [(load_run(duration=duration, seed=s), tmp / f"seed{s}") for s in seeds]
    return [r.p for r in train_many(items, force=True, log=log, batch=len(items), nthread=nthread, keep_p=True,
                                    physics=physics)]


def _trainings(duration: float, n: int, tmp: Path, log: str, processes: int = 1,
               physics: str = "mujoco") -> tuple[float, np.ndarray]:
    """Wall seconds of n trainings (seeds 0..n-1) as ``processes`` batches run side by side (each on one
    thread when there are several), and their commanded angles (T, n, 12), every step's at any log level."""
    groups = [list(range(n))[i::processes] for i in range(processes)]
    start = time.perf_counter()
    if processes == 1:
        p = _train_group(duration, groups[0], tmp, log, None, physics)
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(processes, mp_context=ctx) as pool:
            parts = list(pool.map(_train_group, [duration] * processes, groups, [tmp] * processes, [log] * processes,
                                  [1] * processes))
        p = [parts[s % processes][s // processes] for s in range(n)]
    wall = time.perf_counter() - start
    return wall, np.stack(p, axis=1)


BLOCK = CHECK_EVERY
"""Network steps per block of the interleaved single-run measurement (the loop's progress interval)."""
REPEATS = 2
"""Interleaved single-run measurements; the bench reports the one with the least ratio and lists all."""


@dataclass
class Interleaved:
    """One training timed block by block against the bare physics of the same motion, run in between."""

    train: float  # wall seconds of the training (its set-up, loop and end), the replays taken out
    bare: float  # wall seconds of the bare physics of all its steps
    blocks: np.ndarray  # (K,) per block of BLOCK steps: training seconds / bare seconds
    fixed: float  # training seconds outside the timed blocks (set-up, first block, end-of-run summary)
    replayed: int  # steps of bare physics replayed (all of the training's)

    @property
    def ratio(self) -> float:
        return self.train / self.bare


def interleaved_single(run, p_deg: np.ndarray, folder: Path, log: str) -> Interleaved:
    """Train ``run`` once more while its bare physics (``p_deg`` (T, 12): the same training's commanded
    angles, known from an earlier run of it) replays, on its own MjData, the block of steps the training
    has just made, at each of the loop's progress reports (every BLOCK steps). Both then run on the same
    machine within milliseconds of each other: on a shared host whose speed drifts by tens of percent
    within seconds this compares them where whole runs timed one after the other do not."""
    hexapod = Hexapod(run.robot, p_rest=run.modulation.p_rest)
    hexapod.reset()
    p = np.radians(p_deg)
    done, marks = [0], []  # replayed steps; (start, end) of each replay

    def replay(upto: int) -> None:
        for t in range(done[0], min(upto, len(p))):
            hexapod.command(p[t])
            hexapod.step()
        done[0] = min(upto, len(p))

    def progress(t: int) -> None:
        start = time.perf_counter()
        replay(t)
        marks.append((start, time.perf_counter()))

    start = time.perf_counter()
    train_many([(run, folder)], force=True, log=log, batch=1, progress=progress)
    wall = time.perf_counter() - start
    tail = time.perf_counter()
    replay(len(p))
    tail = time.perf_counter() - tail
    m = np.array(marks)
    replays = m[:, 1] - m[:, 0]
    train_blocks = m[1:, 0] - m[:-1, 1]  # the training between two replays: BLOCK steps each
    return Interleaved(train=wall - replays.sum(), bare=replays.sum() + tail, blocks=train_blocks / replays[1:],
                       fixed=wall - replays.sum() - train_blocks.sum(), replayed=done[0])


def run_bench(duration: float = 20.0, batch: int = 16, log: str = "full", repeats: int = REPEATS,
              note: Callable[[str], None] = lambda _: None) -> list[str]:
    """The bench's lines; ``note`` hears what is being timed (progress)."""
    from cpgctl.neuro.controller import compiled_kernel

    run = load_run(duration=duration)
    cores = os.cpu_count() or 1
    kernel_s = kernel_load_seconds()  # in a fresh process, as each new process pays it once
    compiled_kernel()  # this process's load, before anything is timed (the line above states its cost)
    with tempfile.TemporaryDirectory() as tmp:
        note("timing 1 training: its commanded angles first")
        _, p1 = _trainings(duration, 1, Path(tmp) / "motion", log)
        runs = []
        for i in range(repeats):
            note(f"timing 1 training interleaved with its bare physics ({i + 1}/{repeats})")
            runs.append(interleaved_single(run, p1[:, 0], Path(tmp) / f"one{i}", log))
        note(f"timing {batch} trainings in 1 process")
        many_wall, pn = _trainings(duration, batch, Path(tmp) / "many", log)
        if cores > 1:
            note(f"timing {batch} trainings in {cores} processes")
        procs_wall, _ = _trainings(duration, batch, Path(tmp) / "procs", log, processes=cores) if cores > 1 else (None, None)
    one = min(runs, key=lambda r: r.ratio)
    one_wall, bare_one = one.train, one.bare
    note(f"timing the bare physics of the {batch} trainings")
    bare_many = bare_batch_seconds(run.robot, pn)
    steps = len(p1)
    load = os.getloadavg()[0]
    path = "compiled kernel" if PhaseController.from_run(run).compiled else "numpy"

    def row(what, wall, sim, bare=None, goal=None):
        ratio = f"{wall / bare:5.2f}x bare physics" + (f" (goal <= {goal})" if goal else "") if bare else ""
        return f"{what:32s} {wall:7.2f} s wall {sim / wall:6.0f}x real time   {ratio}"

    kernel_note = (f"; with the kernel's load in a new process ({kernel_s:.2f} s, as `cpgctl train` pays it): "
                   f"{(one_wall + kernel_s) / bare_one:.2f}x" if path == "compiled kernel" and np.isfinite(kernel_s) else "")
    return [
        f"simulated {duration:g} s per run = {steps} network steps of {run.robot.substeps} x "
        f"{run.robot.timestep * 1e3:g} ms physics; log level {log}; {os.cpu_count()} cores, load average {load:.1f}",
        row("bare physics, 1 run", bare_one, duration),
        row("training, 1 run", one_wall, duration, bare_one, 1.3),
        f"  (1 run: its bare physics replayed between its blocks of {BLOCK} steps, on its own MjData; least of "
        f"{repeats}: {', '.join(f'{r.ratio:.2f}x' for r in runs)}; blocks alone {np.median(one.blocks):.2f}x (median; "
        f"10-90 % {np.percentile(one.blocks, 10):.2f}-{np.percentile(one.blocks, 90):.2f}x), set-up, first block and "
        f"end {one.fixed:.2f} s{kernel_note})",
        row(f"bare physics, {batch} runs (batch)", bare_many, batch * duration),
        row(f"training, {batch} runs (1 process)", many_wall, batch * duration, bare_many, 1.15),
        *([row(f"training, {batch} runs ({cores} procs)", procs_wall, batch * duration, bare_many, 1.15)]
          if procs_wall else []),
        f"controller step ({path}): {controller_step_us(1):.1f} us (1 run), {controller_step_us(batch) / batch:.1f} us "
        f"per run ({batch} runs); numpy path: {controller_step_us(1, kernel=False):.1f} us (1 run), "
        f"{controller_step_us(batch, kernel=False) / batch:.1f} us per run; sensor and pose read: {read_us(run.robot):.1f} us (1 run), "
        f"{read_us(run.robot, batch) / batch:.2f} us per run ({batch} runs); physics per network step: "
        f"{bare_one / steps * 1e6:.1f} us; making the kernel ready in a new process: {kernel_s:.2f} s",
    ]


# --------------------------------------------------------------------------- MuJoCo Warp (--physics warp)
TRAINING = 400.0
"""Seconds of the paper's training: throughput is stated in trainings of this length per hour."""


def batch_sizes(largest: int) -> list[int]:
    """16, 32, 64, ... up to ``largest`` (and ``largest`` itself); ``largest`` alone when it is below 16."""
    sizes = [n for n in (16 * 2 ** k for k in range(20)) if n < largest]
    return sizes + [largest]


@dataclass
class WarpShare:
    """Where one network step of a Warp batch goes (seconds per network step, the whole batch)."""

    read: float  # sensors and pose: the gather kernel and its copy to the host
    command: float  # commanded angles to ctrl: the copy to the device and the scatter kernel
    physics: float  # robot.substeps ``mujoco_warp.step`` calls (and the overflow check)


SHARE_STEPS = 100
"""Network steps of the replay that times Warp's read, command and physics (the first of the trainings')."""


def warp_share(robot, p_deg: np.ndarray) -> WarpShare:
    """Time read, command and step of a Warp batch replaying ``p_deg`` (T, B, 12) (its first SHARE_STEPS steps),
    nothing else."""
    p_deg = p_deg[:SHARE_STEPS]
    from cpgctl.robot.physics import make_physics

    physics = make_physics("warp", robot, p_deg.shape[1])
    physics.step()  # the first step loads the kernels
    t = np.zeros(3)
    for k in range(len(p_deg)):
        a = time.perf_counter()
        physics.read()
        b = time.perf_counter()
        physics.command(p_deg[k])
        c = time.perf_counter()
        physics.step()
        t += (b - a, c - b, time.perf_counter() - c)
    return WarpShare(*(t / len(p_deg)))


def run_warp_bench(duration: float = 3.0, batch: int = 64, log: str = "summary",
                   note: Callable[[str], None] = lambda _: None) -> Iterator[str]:
    """Trainings per hour on MuJoCo Warp against MuJoCo C in the same run, for batches of 16 up to ``batch``
    trainings of ``duration`` s (seeds 0..N-1): each batch timed on Warp (one Warp batch) and on MuJoCo C
    (``batch.run_jobs``' lanes on every core), then Warp's own read, command and physics replaying the same
    motions, so that the controller's and logs' share is what is left of the training's wall time. Yields each
    line as soon as it is measured (a large batch on a CPU takes minutes)."""
    from cpgctl.robot.physics import label

    run = load_run(duration=duration)
    steps = int(round(duration / run.network.dt))
    yield (f"--physics warp on {label('warp')} against {label('mujoco')} on {os.cpu_count()} cores; {duration:g} s "
             f"per training = {steps} network steps; log level {log}; trainings/h counts trainings of {TRAINING:g} s "
             f"(load average {os.getloadavg()[0]:.1f})")
    with tempfile.TemporaryDirectory() as tmp:
        note("loading MuJoCo Warp's kernels (compiled once into Warp's cache)")
        _trainings(min(duration, 2.5), 1, Path(tmp) / "warm", log, physics="warp")
        for n in batch_sizes(batch):
            note(f"timing {n} trainings on MuJoCo Warp")
            wall_w, p = _trainings(duration, n, Path(tmp) / f"warp{n}", log, physics="warp")
            note(f"timing {n} trainings on MuJoCo C")
            wall_c, _ = _trainings(duration, n, Path(tmp) / f"c{n}", log)
            note(f"timing MuJoCo Warp's read, command and physics of the {n} trainings")
            share = warp_share(run.robot, p)
            per_hour = lambda wall: n * duration / TRAINING * 3600 / wall  # noqa: E731
            step = wall_w / steps
            rest = step - share.read - share.command - share.physics
            yield (
                f"batch {n:5d}: warp {per_hour(wall_w):8.1f} trainings/h, mujoco C {per_hour(wall_c):8.1f} trainings/h, "
                f"ratio {wall_c / wall_w:5.2f}x; warp per network step {step * 1e3:7.1f} ms = physics "
                f"{share.physics / step:4.0%}, read {share.read / step:4.0%}, command {share.command / step:4.0%}, "
                f"controller, logs and loop {max(rest, 0.0) / step:4.0%} (load average {os.getloadavg()[0]:.1f})")
