"""Runs made together: B jobs (trainings, references, scenarios) of one robot on one physics batch,
one controller batch and one loop. A single run is a batch of one.

A job is one member's controller (built as for a run alone), its clock and learning rate, and its
loop ``Member`` (log, length, disturbance). Members may differ in seed, gait, architecture, network
parameters, scenario and length; each member's log is the one it would have alone (tests/test_batch.py).
"""

from __future__ import annotations

import math
import os
import threading
from dataclasses import dataclass
from typing import Callable

from cpgctl.config import EtaConfig, RunConfig
from cpgctl.neuro.controller import PhaseController
from cpgctl.robot.physics import PhysicsError, make_physics
from cpgctl.engine.loop import Member, Outcome, run_loop
from cpgctl.engine.stop import Stop, Stopped
from cpgctl.store.log import LogError
from cpgctl.neuro.targets import Drive, gait_events

BATCH = 16
"""Members per batch by default: enough to keep every core busy, few enough to keep logs flowing."""


@dataclass
class Job:
    run: RunConfig
    controller: PhaseController  # one member, at its start state
    member: Member
    eta: EtaConfig | None = None  # None: frozen weights (eta = 0)
    offset: int = 0  # the member's clock starts at offset * dt (an evaluation continues the training clock)


def lanes(n_jobs: int, nthread: int | None) -> int:
    """Lanes a batch of ``n_jobs`` runs on ``nthread`` cores (default: every core) splits into: one per core,
    at most one per job."""
    threads = (os.cpu_count() or 1) if nthread is None else nthread
    return max(1, min(threads, n_jobs))


def split(jobs: list[Job], k: int) -> list[list[int]]:
    """The job indices of k lanes, balanced by steps: longest job first onto the lane with the fewest steps so far
    (indices in job order within a lane)."""
    load, out = [0] * k, [[] for _ in range(k)]
    for i in sorted(range(len(jobs)), key=lambda i: -jobs[i].member.n_steps):
        lane = load.index(min(load))
        out[lane].append(i)
        load[lane] += jobs[i].member.n_steps
    return [sorted(lane) for lane in out if lane]


def run_jobs(jobs: list[Job], *, progress: Callable[[int], None] | None = None,
             nthread: int | None = None, physics: str = "mujoco", world=None, stop: Stop | None = None) -> list[Outcome]:
    """Run the jobs together (they must share the robot config and standing pose, ``modulation.p_rest``); returns
    their outcomes in order, on ``physics`` (``cpgctl.robot.physics.KINDS``) of the plain robot or of ``world``
    (a ``world.World``: a scenario's model). A physics that overflows its buffers stops the batch with LogError
    (one line): its logs are kept as failed. ``stop``: the caller's (cpgctl.engine.stop), looked at every check
    (``Stopped`` once requested).

    On MuJoCo C and several cores (``nthread``, default every core) the batch runs as lanes, one per core, each a batch of
    its own (its members' physics on one thread, ``mujoco.batch``) in a thread of its own: the physics
    calls release the GIL, so one lane's controller and logs run while the others' physics does, instead of
    every core waiting for one controller. A member's log is the same in any lane (tests/test_batch.py).
    On ``warp`` the batch is one Warp batch: every member a world of it, one lane."""
    robot, p_rest = jobs[0].run.robot, jobs[0].run.modulation.p_rest
    if any(j.run.robot != robot or j.run.modulation.p_rest != p_rest for j in jobs):
        raise ValueError("the jobs of one batch must share the robot config and its standing pose (modulation.p_rest)")
    try:
        return _run_jobs(jobs, robot, p_rest, progress, nthread, physics, world, stop)
    except PhysicsError as err:
        raise LogError(str(err)) from None


def _run_jobs(jobs, robot, p_rest, progress, nthread, kind, world, stop) -> list[Outcome]:
    def physics(n: int, threads: int | None):
        if world is None:
            return make_physics(kind, robot, n, threads, p_rest=p_rest)
        return world.physics(robot, n, threads, kind, p_rest=p_rest)

    groups = split(jobs, 1 if kind == "warp" else lanes(len(jobs), nthread))
    if len(groups) == 1:
        return run_loop(**_lane(jobs, physics(len(jobs), nthread)), progress=progress, stop=stop)
    # every lane built here, in order, before any thread starts (models, controllers, drives)
    lanes_ = [_lane([jobs[i] for i in g], physics(len(g), 1)) for g in groups]
    longest = max(range(len(groups)), key=lambda k: max(jobs[i].member.n_steps for i in groups[k]))
    # a lane that stops sets the batch's stop; the caller's is looked at in the caller's thread (lane 0) only
    batch, errors, done = Stop(), [], [None] * len(groups)
    stops = [Stop(None, batch, stop)] + [batch] * (len(groups) - 1)

    def lane(k: int) -> None:
        try:
            done[k] = run_loop(**lanes_[k], progress=progress if k == longest else None, stop=stops[k])
        except BaseException as err:  # noqa: BLE001 (re-raised in the caller's thread)
            errors.append(err)
            batch.set()

    threads = [threading.Thread(target=lane, args=(k,), name=f"cpgctl-lane-{k}", daemon=True)
               for k in range(1, len(groups))]
    for th in threads:
        th.start()
    try:
        lane(0)
        for th in threads:
            th.join()
    except BaseException:  # Ctrl-C in the caller's thread: every lane stops and writes its rows first
        batch.set()
        for th in threads:
            th.join()
        raise
    first = next((e for e in errors if type(e) is not Stopped), errors[0] if errors else None)
    if first is not None:
        raise first
    outcomes: list[Outcome | None] = [None] * len(jobs)
    for g, out in zip(groups, done):
        for i, o in zip(g, out):
            outcomes[i] = o
    return outcomes


def _lane(jobs: list[Job], physics) -> dict:
    """run_loop's physics, drive, controller and members for the jobs of one lane."""
    drive = Drive(
        [gait_events(j.run.gait) for j in jobs],
        dt=[j.run.network.dt for j in jobs],
        offset=[j.offset for j in jobs],
        eta0=[0.0 if j.eta is None else j.eta.eta0 for j in jobs],
        tau=[math.inf if j.eta is None or j.eta.kind == "constant" else j.eta.tau for j in jobs],
        n_steps=max(j.member.n_steps for j in jobs),
    )
    controller = PhaseController.stack([j.controller for j in jobs])
    path, reason = controller.path
    for j in jobs:  # which controller path ran, and why (a log tells whether its run took the fast path)
        if j.member.writer is not None:
            j.member.writer.file.attrs.update({"controller_path": path, "controller_path_reason": reason})
    return dict(physics=physics, drive=drive, controller=controller, members=[j.member for j in jobs])


def chunks(items: list, size: int = BATCH) -> list[list]:
    """Consecutive groups of at most ``size`` items."""
    return [items[i:i + size] for i in range(0, len(items), size)]
