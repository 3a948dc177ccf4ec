"""Periodic Grossberg rule, eq. (1): dm/dt = eta(t) * d(t) * (y - m); Appendix, Theorem 1.

With d(t) a T-periodic window on a CPG limit cycle of period T0 = T, m converges to the
centroid of the sampled limit-cycle segment selected by d (for eta -> 0, sum eta = inf).
"""

from __future__ import annotations

import numpy as np

from cpgctl.config import EtaConfig


def grossberg_step(m: np.ndarray, y: np.ndarray, d: np.ndarray | float, eta: float, dt: float) -> np.ndarray:
    """One explicit Euler step of eq. (1): m + dt * eta * d * (y - m).

    m: (..., D) weights; y: (..., D) CPG states (broadcastable); d: (...) targets in [0, 1].
    """
    return m + (dt * eta) * np.asarray(d)[..., None] * (y - m)


def grossberg_update(m: np.ndarray, diff: np.ndarray, d: np.ndarray, rate: np.ndarray) -> None:
    """Eq. (1) in place for B members: m += rate * d * (y - m), the same arithmetic as ``grossberg_step``.

    m, diff = y - m: (B, n, D); d: (B, n) targets; rate = dt * eta: (B,). ``diff`` is overwritten.
    """
    rd = d * rate[:, None]
    diff *= rd[..., None]
    m += diff


def eta_at(schedule: EtaConfig, t: float) -> float:
    """Learning rate eta(t) at time t (s): constant eta0 (the paper: 1), or eta0 / (1 + t / tau)."""
    if schedule.kind == "constant":
        return schedule.eta0
    return schedule.eta0 / (1.0 + t / schedule.tau)
