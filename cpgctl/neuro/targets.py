"""Target phase control patterns d^e(t), d^f(t) of a gait (Fig. 1b, Fig. 3; protocol §2).

Each joint and direction has one event per cycle: a window [start, end) of cycle fractions
(mod 1) in which its target is 1. Arrays follow the joint order coxa(1..6), femur(1..6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgctl import compiled
from cpgctl.config import LEGS, GaitConfig, joint_names


@dataclass(frozen=True)
class Events:
    """Event windows as cycle fractions: start_e, end_e, start_f, end_f, each (12,); period in s."""

    start_e: np.ndarray
    end_e: np.ndarray
    start_f: np.ndarray
    end_f: np.ndarray
    period: float


def retract(s: float, w: float, shift: float | None, length: float | None = None) -> tuple[float, float]:
    """The coxa's retraction window of a leg whose swing is [s, s + w): the middle third of the stance
    (protocol §2), or shifted by ``shift`` of the stance (``GaitConfig.retract_shift``), or ``length`` of the
    stance long around the same centre (``GaitConfig.retract_fraction``)."""
    if length is not None:
        mid = 0.5 + (shift or 0.0)
        return s + w + (1 - w) * (mid - length / 2), s + w + (1 - w) * (mid + length / 2)
    if shift is None:
        return s + w + (1 - w) / 3, s + w + 2 * (1 - w) / 3
    return s + w + (1 - w) * (1 / 3 + shift), s + w + (1 - w) * (2 / 3 + shift)


def gait_events(gait: GaitConfig) -> Events:
    """Events of protocol §2 from the gait's swing windows, then the gait's own overrides."""
    w = gait.swing_duration
    start = {("e", j): 0.0 for j in range(12)} | {("f", j): 0.0 for j in range(12)}
    end = dict(start)
    for k in LEGS:
        s = gait.swing_start[k]
        coxa, femur = k - 1, 6 + k - 1
        windows = {
            ("f", femur): (s, s + (w / 3 if gait.lift_fraction is None else w * gait.lift_fraction)),  # lift
            ("f", coxa): (s + w / 3, s + 2 * w / 3),  # protract
            ("e", femur): (s + 2 * w / 3, s + w),  # descend
            ("e", coxa): retract(s, w, gait.retract_shift, gait.retract_fraction),  # retract: power stroke
        }
        for key, (a, b) in windows.items():
            start[key], end[key] = a % 1, b % 1
    names = joint_names()
    for ev in gait.events:
        key = (ev.direction, names.index(ev.joint))
        start[key], end[key] = ev.start % 1, ev.end % 1

    def arr(table, direction):
        return np.array([table[(direction, j)] for j in range(12)])

    return Events(arr(start, "e"), arr(end, "e"), arr(start, "f"), arr(end, "f"), gait.period)


def in_window(phase: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """1.0 where a cycle fraction lies in [start, end) mod 1, else 0.0 (broadcasting); ``Drive`` does the same per step."""
    return (((phase - start) % 1.0) < ((end - start) % 1.0)).astype(float)


def cycle_phase(t: np.ndarray | float, period: float) -> np.ndarray:
    """Fraction of the gait cycle at time t (s)."""
    return np.mod(np.asarray(t, dtype=float) / period, 1.0)


def targets(events: Events, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """d^e(t), d^f(t): for scalar t each (12,); for t of shape (T,) each (T, 12)."""
    phase = cycle_phase(t, events.period)[..., None]
    return in_window(phase, events.start_e, events.end_e), in_window(phase, events.start_f, events.end_f)



class Drive:
    """The targets d^e, d^f (B, 12) and learning rates eta (B,) of B members at network step t.

    Member b's clock is (offset[b] + t) * dt[b] seconds (training: offset 0; an evaluation continues the
    training clock); eta(t) = eta0 / (1 + time / tau), with tau = inf for a constant rate (eta0 exactly)
    and eta0 = 0 for frozen weights, as ``grossberg.eta_at``. Tabulated for n_steps at the start (the
    targets are 0 or 1: kept as uint8), so that a step only copies rows.
    """

    def __init__(self, events: list[Events], *, dt, offset, eta0, tau, n_steps: int):
        b = len(events)
        self.table = np.empty((n_steps, b, 24), dtype=np.uint8)
        self.eta_table = np.empty((n_steps, b))
        for k, ev in enumerate(events):
            time = (offset[k] + np.arange(n_steps)) * dt[k]
            d_e, d_f = targets(ev, time)
            self.table[:, k, :12], self.table[:, k, 12:] = d_e, d_f
            self.eta_table[:, k] = eta0[k] / (1.0 + time / tau[k])
        self.d = np.empty((b, 24))
        self.d_e, self.d_f = self.d[:, :12], self.d[:, 12:]
        self.eta = np.empty(b)
        copies = compiled.copies()  # None: numpy below
        self._copy = copies.drive if copies is not None else None

    def at(self, t: int) -> None:
        """Fill ``d_e``, ``d_f`` and ``eta`` for step t (compiled: ``cpgctl.compiled.rows``)."""
        if self._copy is not None:
            self._copy(t, self.table, self.eta_table, self.d, self.eta)
            return
        np.copyto(self.d, self.table[t])
        self.eta[...] = self.eta_table[t]
