"""Runs made together: B jobs (trainings, references, scenarios) of one robot on one physics batch,
one controller batch and one loop. A single run is a batch of one.

A job is one member's controller (built as for a run alone), its clock and learning rate, and its
loop ``Member`` (log, length, disturbance). Members may differ in seed, gait, architecture, network
parameters, scenario and length; each member's log is the one it would have alone (tests/test_batch.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from cpgctl.config import EtaConfig, RunConfig
from cpgctl.controller import PhaseController
from cpgctl.hexapod import HexapodBatch
from cpgctl.loop import Member, Outcome, run_loop
from cpgctl.targets import Drive, gait_events

BATCH = 16
"""Members per batch by default: enough to keep every core busy, few enough to keep logs flowing."""


@dataclass
class Job:
    run: RunConfig
    controller: PhaseController  # one member, at its start state
    member: Member
    eta: EtaConfig | None = None  # None: frozen weights (eta = 0)
    offset: int = 0  # the member's clock starts at offset * dt (an evaluation continues the training clock)


def run_jobs(jobs: list[Job], *, progress: Callable[[int], None] | None = None,
             nthread: int | None = None, physics: Callable | None = None) -> list[Outcome]:
    """Run the jobs together (they must share the robot config); returns their outcomes in order.
    ``physics(robot, n, nthread)`` makes the loop's physics (default ``HexapodBatch``: the plain robot)."""
    robot = jobs[0].run.robot
    if any(j.run.robot != robot for j in jobs):
        raise ValueError("the jobs of one batch must share the robot config")
    drive = Drive(
        [gait_events(j.run.gait) for j in jobs],
        dt=[j.run.network.dt for j in jobs],
        offset=[j.offset for j in jobs],
        eta0=[0.0 if j.eta is None else j.eta.eta0 for j in jobs],
        tau=[math.inf if j.eta is None or j.eta.kind == "constant" else j.eta.tau for j in jobs],
        n_steps=max(j.member.n_steps for j in jobs),
    )
    physics = HexapodBatch if physics is None else physics
    return run_loop(physics=physics(robot, len(jobs), nthread), drive=drive,
                    controller=PhaseController.stack([j.controller for j in jobs]),
                    members=[j.member for j in jobs], progress=progress)


def chunks(items: list, size: int = BATCH) -> list[list]:
    """Consecutive groups of at most ``size`` items."""
    return [items[i:i + size] for i in range(0, len(items), size)]
