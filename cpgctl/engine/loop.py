"""The closed loop over time (protocol §4) of B runs at once, shared by training and the synchronisation scenarios.

A thin sequencer, the same for B = 1 (a single run) and a batch: read sensors -> (disturb) ->
controller step (activations at t, then the update) -> record (step t's values) -> (force) -> command -> physics. No maths
here; the controller, the physics, the drive (targets, eta) and the disturbances own theirs.

Members of a batch are independent: each has its own log, length, disturbance and weight logging,
and stops on its own (complete, or diverged), so that its log is the one it would have alone.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Callable, Protocol

import numpy as np

from cpgctl import compiled
from cpgctl.engine.snapshot import Snapshot
from cpgctl.engine.stop import Stop
from cpgctl.neuro.controller import RECORD_SIZE, ControllerState, PhaseController, record_field
from cpgctl.store.log import LogWriter
from cpgctl.neuro.targets import Drive
from cpgctl.robot.physics import Physics  # noqa: F401  (its home is robot.physics)

CHUNK = 500
"""Rows buffered per member before they are written (and the file flushed)."""
CHECK_EVERY = 100
"""Steps between checks for a non-finite state or a flipped robot (and progress reports)."""


class Disturbance(Protocol):
    """What a scenario changes in one member's loop (protocol §7); training has none."""

    def sense(self, t: int, x: np.ndarray) -> np.ndarray:
        """The sensors x[t] (18,) as the controller sees them (e.g. a sensory cut)."""

    def force(self, t: int, p: np.ndarray) -> None:
        """Overwrite, in place, the commanded angles p[t+1] (12,) of forced joints (replay)."""


@dataclass
class Member:
    """One run of a batch: where and what it logs, how long it runs."""

    writer: LogWriter | None
    series: dict[str, tuple[tuple[int, ...], type]]  # step series (schema.step_series)
    n_steps: int
    log_every: int | None = None  # weight rows every log_every steps and after the final update; None: none
    disturbance: Disturbance | None = None
    keep_p: bool = False  # keep p[t] (T, 12) in float64 for the caller (a scenario's pose error)
    finish: Callable[["Outcome"], None] | None = None  # called once the member stopped, its rows written
    log_from: int = 0  # the first step whose row the log keeps (schema.first_logged_step)
    start: Snapshot | None = None  # run from this snapshot's step (the caller wrote the rows before it); None: step 0
    snapshot_every: int | None = None  # keep a Snapshot every this many steps (Outcome.snapshots); None: none


@dataclass
class Outcome:
    status: str  # 'complete' or 'diverged'
    steps: int
    final_state: ControllerState  # after the last update (a copy)
    p: np.ndarray | None  # (steps, 12) degrees, when keep_p
    omega: np.ndarray | None = None  # (steps,) frequency factor at each step, with frequency adaptation
    snapshots: list[Snapshot] | None = None  # with Member.snapshot_every: the snapshots, in step order


_RECORD = {"sensors/x": "x", "sensory_cpg/y": "y_sens", "sensory_rbf/a": "a_sens", "motor_cpg/c": "c",
           "motor_cpg/y": "y_mot", "motor_rbf/a_e": "a_e", "motor_rbf/a_f": "a_f", "control/a": "a",
           "control/nu": "nu", "control/p": "p"}
_POSE = {"robot/q": slice(0, 12), "robot/contact": slice(12, 18), "robot/base_pos": slice(18, 21),
         "robot/quat": slice(21, 25)}
_DRIVE = {"targets/d_e": slice(0, 12), "targets/d_f": slice(12, 24)}


def weight_row(t: int, state: ControllerState) -> dict[str, np.ndarray]:
    """One row of the weight series: the weights m[t] of one member (no batch axis)."""
    return {
        "weights/step": t,
        "weights/sensory_m": state.m_sens,
        "weights/motor_m_e": state.m_e,
        "weights/motor_m_f": state.m_f,
    }


class Recorder:
    """Rows of every member in preallocated (CHUNK, B, ...) buffers of the three sources of a row (the
    controller's record, the robot's pose, the drive's targets), written to each member's log per chunk
    in its series' dtypes."""

    def __init__(self, members: list[Member], controller: PhaseController, physics: Physics, drive: Drive,
                 chunk: int = CHUNK, start: int = 0):
        b = len(members)
        self.members, self.controller, self.physics, self.drive = members, controller, physics, drive
        self.rec = np.empty((chunk, b, RECORD_SIZE))
        self.pose = np.empty((chunk, b, physics.pose.shape[1]))
        self.d = np.empty((chunk, b, drive.d.shape[1]))
        self.n = 0  # rows in the buffers
        self.t0 = start  # step of the buffers' first row
        self.written = [max(m.log_from, start) for m in members]  # rows of member b written (or skipped)
        self.kept = [start] * b  # rows of member b whose p is kept (keep_p; the caller keeps those before start)
        self.end = [m.n_steps for m in members]  # rows member b logs
        self.p: list[list[np.ndarray]] = [[] for _ in members]
        # the rows before this step are kept by no member (a log at compact or summary keeps only its end)
        self.skip = min([0 if m.keep_p else m.log_from if m.writer is not None else m.n_steps for m in members],
                        default=0)
        copies = compiled.copies()  # None: numpy below
        self._copy = copies.record if copies is not None else None

    def record(self) -> None:
        if self.t0 < self.skip:  # no member keeps this row: it is not copied (the buffers stay empty)
            self.t0 += 1
            return
        if self._copy is not None:
            self._copy(self.n, self.controller.rec, self.physics.pose, self.drive.d, self.rec, self.pose, self.d)
        else:
            self.rec[self.n] = self.controller.rec
            self.pose[self.n] = self.physics.pose
            self.d[self.n] = self.drive.d
        self.n += 1
        if self.n == len(self.rec):
            self.flush()

    def column(self, name: str, b: int, rows: slice) -> np.ndarray:
        """Dataset ``name`` of member b for buffer rows ``rows``, in float64 (time in seconds)."""
        if name == "time":
            return (self.t0 + np.arange(rows.start, rows.stop)) * self.controller.dt[b]
        if name in _RECORD:
            return record_field(self.rec[rows, b], _RECORD[name])
        if name in _POSE:
            return self.pose[rows, b, _POSE[name]]
        return self.d[rows, b, _DRIVE[name]]

    def flush_member(self, b: int) -> None:
        m = self.members[b]
        stop = min(self.end[b] - self.t0, self.n)
        if m.keep_p and stop > (start := max(self.kept[b] - self.t0, 0)):  # every step's p, from step 0
            self.p[b].append(self.column("control/p", b, slice(start, stop)).copy())
            self.kept[b] = self.t0 + stop
        rows = slice(max(self.written[b] - self.t0, 0), stop)
        if rows.stop <= rows.start:
            return
        if m.writer is not None:
            m.writer.extend({name: self.column(name, b, rows).astype(dtype) for name, (_, dtype) in m.series.items()})
        self.written[b] = self.t0 + rows.stop

    def flush(self) -> None:
        for b in range(len(self.members)):
            self.flush_member(b)
        self.t0 += self.n
        self.n = 0


def restore(physics: Physics, controller: PhaseController, members: list[Member]) -> None:
    """Every member at its snapshot (``cpgctl.engine.snapshot``): its controller state, its physics state row, and
    the physics step of the step before the snapshot made again (the sensors read that step's derived fields)."""
    if getattr(controller, "adaptation", None) is not None:
        raise ValueError("a member with frequency adaptation cannot start from a snapshot")
    for b, m in enumerate(members):
        for f in fields(ControllerState):
            getattr(controller.state, f.name)[b] = getattr(m.start.state, f.name)
        physics.set_state(b, m.start.physics)
    physics.step(None)


def run_loop(*, physics: Physics, controller: PhaseController, drive: Drive, members: list[Member],
             progress: Callable[[int], None] | None = None, stop: Stop | None = None) -> list[Outcome]:
    """Run every member for its n_steps network steps (or until it diverges); returns their outcomes.

    Members with a ``start`` snapshot (all of them, at one step) run from its step (:func:`restore`); a member
    with ``snapshot_every`` keeps the snapshots of its run (``Outcome.snapshots``).

    A member stops 'diverged' when, at a check (every CHECK_EVERY steps and at its last step), its state
    is non-finite or its robot flipped; its log then ends with the row of that step. A member's
    ``finish`` is called as soon as it stops. KeyboardInterrupt propagates after the rows recorded so
    far are written (the caller closes the logs of the members still running as interrupted); so does
    ``stop.Stopped`` when ``stop`` was requested at a check (cpgctl.engine.stop: a study's client, another lane).
    """
    n = len(members)
    ends = np.array([m.n_steps for m in members])
    starts = {0 if m.start is None else m.start.step for m in members}
    if len(starts) > 1:
        raise ValueError("the members of one loop must start at the same step")
    (start,) = starts or {0}
    if start:
        restore(physics, controller, members)
    recorder = Recorder(members, controller, physics, drive, start=start)
    outcomes: list[Outcome | None] = [None] * n
    active = np.ones(n, dtype=bool)
    disturbed = [(b, m.disturbance) for b, m in enumerate(members) if m.disturbance is not None]
    weights: dict[int, list[tuple[int, LogWriter]]] = {}  # log_every -> the members logging weights that often
    for b, m in enumerate(members):
        if m.writer is not None and m.log_every:
            weights.setdefault(m.log_every, []).append((b, m.writer))
    snapping = [(b, m.snapshot_every, []) for b, m in enumerate(members) if m.snapshot_every]
    x = np.empty_like(physics.x) if disturbed else physics.x  # the sensors as the controllers see them
    stepping = None  # physics members: None = all
    last_steps = {m.n_steps for m in members}

    def stopped(b: int, status: str, steps: int) -> None:
        active[b] = False
        recorder.end[b] = steps
        recorder.flush_member(b)
        state = controller.member_state(b)
        if status == "complete" and members[b].writer is not None and members[b].log_every:
            members[b].writer.append(weight_row(steps, state))
        p = np.concatenate(recorder.p[b]) if members[b].keep_p and recorder.p[b] else None
        adapt = getattr(controller, "adaptation", None)  # frequency adaptation (cpgctl.neuro.adaptation), if any
        omega = adapt.omega_of(b, steps) if adapt is not None and adapt.on[b] else None
        snaps = next((kept for k, _, kept in snapping if k == b), None)
        outcomes[b] = Outcome(status, steps, state, p, omega, snaps)
        if members[b].finish is not None:
            members[b].finish(outcomes[b])

    # the calls and arrays of every step, looked up once (the arrays are updated in place)
    read, drive_at, record = physics.read, drive.at, recorder.record
    control = controller.stepper(x, drive.d_e, drive.d_f, drive.eta)  # controller.step(x, d_e, d_f, eta)
    command, advance, p = physics.command, physics.step, controller.p
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging member must not stop the others
            for t in range(start, int(ends.max(initial=0))):
                read()
                if disturbed:
                    x[...] = physics.x
                    for b, dist in disturbed:
                        if active[b]:
                            x[b] = dist.sense(t, x[b])
                drive_at(t)
                for every, group in weights.items():  # m[t]: the weights before this step's update
                    if t % every == 0:
                        for b, writer in group:
                            if active[b]:
                                writer.append(weight_row(t, controller.state.member(b)))
                control()
                record()  # the values of step t (the record is not changed by the update)
                for b, dist in disturbed:
                    if active[b]:
                        dist.force(t, p[b])
                command(p)
                for b, every, kept in snapping:  # the state step t + 1 starts from (physics before its step t)
                    if (t + 1) % every == 0 and t + 1 < ends[b] and active[b]:
                        kept.append(Snapshot(t + 1, physics.get_state(b), controller.member_state(b)))
                advance(stepping)
                if t % CHECK_EVERY and t + 1 not in last_steps:
                    continue
                if stop is not None:
                    stop.check()
                due = active & ((t % CHECK_EVERY == 0) | (ends == t + 1))
                if due.any():
                    if progress is not None:
                        progress(t)
                    ok = controller.is_finite() & physics.healthy()
                    for b in np.flatnonzero(due):
                        if not ok[b]:
                            stopped(b, "diverged", t + 1)
                        elif ends[b] == t + 1:
                            stopped(b, "complete", t + 1)
                    if not active.any():
                        break
                    if not active.all():
                        stepping = np.flatnonzero(active)
    finally:
        recorder.flush()
    return outcomes
