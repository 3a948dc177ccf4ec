"""The disturbances of the synchronisation scenarios (Sec. V-C, docs/protocol.md): pure, no I/O.

A :class:`ScenarioDisturbance` is the loop's ``Disturbance`` (``cpgctl.engine.loop``): forced joints
replay a target pose, cut sensors read 0. The index helpers map legs to joints and sensors.
"""

from __future__ import annotations

import numpy as np

from cpgctl.neuro.routing import leg_sensors

_TIME_EPS = 1e-9  # as metrics.shifted_reference: a step whose time is t_shift within rounding is shifted


class ScenarioDisturbance:
    """protocol §7 as a loop ``Disturbance``: forced joints replay ``p_target``, cut sensors read 0.

    p_target: (T, 12) commanded angles, row t = p^ref(t - Delta [t >= t_shift]); after the
    controller step t, p[t+1] of the forced joints is set to row t+1 (the last step's p[T] is
    not forced: nothing that is logged depends on it). Sensors ``cut_sensors`` read 0 from step
    ``cut_from`` on.
    """

    def __init__(self, p_target: np.ndarray, forced_joints: list[int], cut_sensors: list[int], cut_from: int):
        self.p_target = np.asarray(p_target, dtype=np.float64)
        self.forced = np.asarray(forced_joints, dtype=np.intp)
        self.cut = np.asarray(cut_sensors, dtype=np.intp)
        self.cut_from = int(cut_from)

    def sense(self, t: int, x: np.ndarray) -> np.ndarray:
        if self.cut.size and t >= self.cut_from:
            x = x.copy()
            x[self.cut] = 0.0
        return x

    def force(self, t: int, p: np.ndarray) -> None:
        """p: the member's commanded angles p[t+1] (12,), overwritten in place."""
        if self.forced.size and t + 1 < len(self.p_target):
            p[self.forced] = self.p_target[t + 1, self.forced]


def leg_joints(legs: list[int]) -> list[int]:
    """Joint indices coxa(k), femur(k) of the legs (k-1 and 6+k-1)."""
    return [k - 1 for k in legs] + [6 + k - 1 for k in legs]


def cut_sensor_indices(legs: list[int]) -> list[int]:
    """Sensor indices touch(k), desc(k), back(k) of the legs (k-1, 6+k-1, 12+k-1)."""
    return sorted(i for k in legs for i in leg_sensors(k))


def shift_start(time: np.ndarray, t_shift: float) -> int:
    """First step index whose time is >= t_shift (within rounding, as metrics.shifted_reference)."""
    return int(np.searchsorted(time, t_shift - _TIME_EPS, side="left"))


class RobustnessDisturbance:
    """The per-member part of a robustness scenario (beyond the paper) as a loop ``Disturbance``.

    Sensor noise: from step ``noise_from`` the sensors ``noisy`` read their value of ``delay`` steps
    earlier (x[t - delay], the first reading before there was one), then each is flipped (x -> 1 - x)
    with probability ``flip_p`` per step, drawn from its own generator (``seed``); the other sensors
    read what they read. A locked leg: from step ``lock_from`` the commanded angles p of ``locked``
    hold the value the controller commanded for that step (a seized servo; the controller's p of
    those joints stays frozen, as a replayed joint's does).
    """

    def __init__(self, noisy: list[int] = (), flip_p: float = 0.0, delay: int = 0, noise_from: int = 0,
                 seed: int = 0, locked: list[int] = (), lock_from: int = 0):
        self.noisy = np.asarray(noisy, dtype=np.intp)
        self.flip_p, self.delay, self.noise_from = float(flip_p), int(delay), int(noise_from)
        self.rng = np.random.default_rng(seed)
        self.history = None  # (delay + 1, 18) ring of raw readings
        self.locked = np.asarray(locked, dtype=np.intp)
        self.lock_from = int(lock_from)
        self.held = None

    def sense(self, t: int, x: np.ndarray) -> np.ndarray:
        if not self.noisy.size:
            return x
        if self.delay:
            if self.history is None:
                self.history = np.repeat(x[None], self.delay + 1, axis=0)
            self.history[t % (self.delay + 1)] = x
        if t < self.noise_from:
            return x
        out = x.copy()
        if self.delay:
            out[self.noisy] = self.history[(t - self.delay) % (self.delay + 1), self.noisy]
        flip = self.rng.random(self.noisy.size) < self.flip_p
        out[self.noisy[flip]] = 1.0 - out[self.noisy[flip]]
        return out

    def force(self, t: int, p: np.ndarray) -> None:
        if self.locked.size and t + 1 >= self.lock_from:
            if self.held is None:
                self.held = p[self.locked].copy()
            p[self.locked] = self.held
