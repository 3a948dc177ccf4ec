"""Where a training's network step goes: main-thread CPU time per step of each part of the loop.

    python research/controller-step/step_parts.py DURATION LOG [BATCH]

Trains BATCH runs (seeds 0..BATCH-1, default 1) for DURATION simulated seconds at log level LOG in a
temporary folder (``cpgctl.engine.train.train_many``), with each call the loop (``cpgctl.engine.loop.run_loop``)
makes wrapped in a timer of the calling thread's CPU time (``time.thread_time``: what the loop itself spends,
nearly independent of other processes' load; the log writer's background thread is not in it, the process CPU
line is). The controller is timed as the loop calls it: the step that ``PhaseController.stepper`` returns (the
compiled kernel where it is on, else numpy), called once per network step. Nested calls count once, in the
innermost part. Each wrapper costs about 1-2 us per call (two thread_time calls), booked under "loop glue";
small parts read high by as much. A part none of whose calls was made exits 1 (the loop no longer calls it:
this script must follow the loop).
"""

from __future__ import annotations

import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import cpgctl.engine.batch as batch_mod
import cpgctl.engine.loop as loop_mod
import cpgctl.engine.train as train_mod
import cpgctl.neuro.controller as controller_mod
import cpgctl.neuro.targets as targets_mod
import cpgctl.robot.hexapod as hexapod_mod
import cpgctl.store.log as log_mod
import cpgctl.store.runfolder as runfolder_mod
from cpgctl.config import load_run
from cpgctl.engine.train import train_many

spent: dict[str, float] = {}
calls: dict[str, int] = {}
stack: list[float] = []


def _timer(func, part: str):
    def wrapper(*args, **kwargs):
        start = time.thread_time()
        stack.append(0.0)
        try:
            return func(*args, **kwargs)
        finally:
            took, inner = time.thread_time() - start, stack.pop()
            spent[part] = spent.get(part, 0.0) + took - inner
            calls[part] = calls.get(part, 0) + 1
            if stack:
                stack[-1] += took

    return wrapper


def _timed_stepper(make, part: str):
    """PhaseController.stepper returns the loop's per-step call: time that call, not the one-off set-up."""

    def stepper(self, *args, **kwargs):
        return _timer(make(self, *args, **kwargs), part)

    return stepper


PARTS = [
    (hexapod_mod.HexapodBatch, "read", "sensor/pose read"), (hexapod_mod.HexapodBatch, "command", "physics"),
    (hexapod_mod.HexapodBatch, "step", "physics"), (hexapod_mod.HexapodBatch, "healthy", "checks"),
    (controller_mod.PhaseController, "is_finite", "checks"), (targets_mod.Drive, "at", "drive"),
    (loop_mod.Recorder, "record", "recording (rows)"), (loop_mod.Recorder, "flush_member", "recording (columns)"),
    (log_mod.LogWriter, "extend", "log writes"), (log_mod.LogWriter, "flush", "log writes"),
    (log_mod.LogWriter, "append", "weight rows"), (batch_mod, "run_loop", "loop glue"),
    (train_mod, "train_summary", "end: summary, close"), (train_mod, "write_state", "end: summary, close"),
    (runfolder_mod, "close_log", "end: summary, close"),
]
CONTROLLER = "controller (the loop's step)"


@contextmanager
def timers():
    """Every part's calls wrapped in its timer while inside (the originals put back after)."""
    wrapped = PARTS + [(controller_mod.PhaseController, "stepper", CONTROLLER)]
    originals = [(owner, name, owner.__dict__[name]) for owner, name, _ in wrapped]
    for owner, name, part in PARTS:
        setattr(owner, name, _timer(getattr(owner, name), part))
    controller_mod.PhaseController.stepper = _timed_stepper(controller_mod.PhaseController.stepper, CONTROLLER)
    try:
        yield
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)


def measure(duration: float, level: str, n: int = 1) -> dict:
    """Train n runs of ``duration`` s at log ``level`` with every part timed:
    {'parts': {part: seconds}, 'calls': {part: count}, 'thread', 'cpu', 'wall': seconds, 'steps': per run}."""
    spent.clear()
    calls.clear()
    with tempfile.TemporaryDirectory() as tmp, timers():
        items = [(load_run(duration=duration, seed=s), Path(tmp) / f"seed{s}") for s in range(n)]
        thread0, cpu0, wall0 = time.thread_time(), time.process_time(), time.perf_counter()
        train_many(items, force=True, log=level, batch=n)
        thread, cpu, wall = time.thread_time() - thread0, time.process_time() - cpu0, time.perf_counter() - wall0
    return {"parts": dict(spent), "calls": dict(calls), "thread": thread, "cpu": cpu, "wall": wall,
            "steps": round(duration / items[0][0].network.dt)}


def main(argv: list[str]) -> int:
    duration, level = float(argv[0]), argv[1]
    n = int(argv[2]) if len(argv) > 2 else 1
    m = measure(duration, level, n)
    us = 1e6 / m["steps"]
    print(f"{n} training(s) of {duration:g} s at --log {level}: main thread {m['thread'] * us:.1f} us/step, "
          f"process CPU {m['cpu'] * us:.1f} us/step, wall {m['wall']:.2f} s")
    for part, seconds in sorted(m["parts"].items(), key=lambda kv: -kv[1]):
        print(f"  {part:28s} {seconds * us:7.1f} us/step")
    print(f"  {'(train_many, not loop)':28s} {(m['thread'] - sum(m['parts'].values())) * us:7.1f} us/step")
    never = sorted({part for _, _, part in PARTS} - set(m["calls"]) - ({"weight rows"} if level != "full" else set()))
    never += [] if CONTROLLER in m["calls"] else [CONTROLLER]
    if never:
        print(f"never called (the loop changed; update this script): {', '.join(never)}")
    return 1 if never else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
