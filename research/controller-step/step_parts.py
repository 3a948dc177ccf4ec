"""Where a training's network step goes: main-thread CPU time per step of each part of the loop.

    python scripts/step_parts.py DURATION LOG [BATCH]

Trains BATCH runs (seeds 0..BATCH-1, default 1) for DURATION simulated seconds at log level LOG in a
temporary folder, with each part's methods wrapped in a timer of the calling thread's CPU time
(``time.thread_time``: what the loop itself spends, nearly independent of other processes' load; the log
writer's background thread is not in it, the process CPU line is). Nested calls count once, in the
innermost part. Each wrapper costs about 1-2 us per call (two thread_time calls), booked under "loop glue";
small parts read high by as much.
"""

import sys
import tempfile
import time
from pathlib import Path

import cpgctl.engine.batch as batch_mod
import cpgctl.neuro.controller as controller_mod
import cpgctl.robot.hexapod as hexapod_mod
import cpgctl.store.log as log_mod
import cpgctl.engine.loop as loop_mod
import cpgctl.store.runfolder as runfolder_mod
import cpgctl.neuro.targets as targets_mod
import cpgctl.engine.train as train_mod
from cpgctl.config import load_run
from cpgctl.engine.train import train_many

spent: dict[str, float] = {}
stack: list[float] = []


def timed(owner, name: str, part: str) -> None:
    func = getattr(owner, name)

    def wrapper(*args, **kwargs):
        start = time.thread_time()
        stack.append(0.0)
        try:
            return func(*args, **kwargs)
        finally:
            took, inner = time.thread_time() - start, stack.pop()
            spent[part] = spent.get(part, 0.0) + took - inner
            if stack:
                stack[-1] += took

    setattr(owner, name, wrapper)


for owner, name, part in [
    (hexapod_mod.HexapodBatch, "read", "sensor/pose read"), (hexapod_mod.HexapodBatch, "command", "physics"),
    (hexapod_mod.HexapodBatch, "step", "physics"), (hexapod_mod.HexapodBatch, "healthy", "checks"),
    (controller_mod.PhaseController, "activate", "controller"), (controller_mod.PhaseController, "advance", "controller"),
    (controller_mod.PhaseController, "is_finite", "checks"), (targets_mod.Drive, "at", "drive"),
    (loop_mod.Recorder, "record", "recording (rows)"), (loop_mod.Recorder, "flush_member", "recording (columns)"),
    (log_mod.LogWriter, "extend", "log writes"), (log_mod.LogWriter, "flush", "log writes"),
    (log_mod.LogWriter, "append", "weight rows"), (batch_mod, "run_loop", "loop glue"),
    (train_mod, "train_summary", "end: summary, close"), (train_mod, "write_state", "end: summary, close"),
    (runfolder_mod, "close_log", "end: summary, close"),
]:
    timed(owner, name, part)

if __name__ == "__main__":
    duration, level = float(sys.argv[1]), sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    with tempfile.TemporaryDirectory() as tmp:
        items = [(load_run(duration=duration, seed=s), Path(tmp) / f"seed{s}") for s in range(n)]
        thread0, cpu0, wall0 = time.thread_time(), time.process_time(), time.perf_counter()
        train_many(items, force=True, log=level, batch=n)
        thread, cpu, wall = time.thread_time() - thread0, time.process_time() - cpu0, time.perf_counter() - wall0
    steps = round(duration / items[0][0].network.dt)
    us = 1e6 / steps
    print(f"{n} training(s) of {duration:g} s at --log {level}: main thread {thread * us:.1f} us/step, "
          f"process CPU {cpu * us:.1f} us/step, wall {wall:.2f} s")
    for part, seconds in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"  {part:22s} {seconds * us:7.1f} us/step")
    print(f"  {'(train_many, not loop)':22s} {(thread - sum(spent.values())) * us:7.1f} us/step")
