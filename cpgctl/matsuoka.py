"""Matsuoka neural oscillator, the CPG of the paper: eq. (7)-(10), Sec. V-A.

State y = (u1, u2, v1, v2) along the last axis; any leading shape is a population of
independent oscillators (18 sensory CPGs are one (18, 4) array).
"""

from __future__ import annotations

import numpy as np

from cpgctl.config import MatsuokaConfig

U1, U2, V1, V2 = 0, 1, 2, 3


def relu(q):
    """h(q) = max(q, 0)."""
    return np.maximum(q, 0.0)


def matsuoka_derivative(y: np.ndarray, c: np.ndarray | float, p: MatsuokaConfig) -> np.ndarray:
    """dy/dt of eq. (7)-(10).

    y: (..., 4) states (u1, u2, v1, v2); c: (...) input c(t) entraining u2 (eq. 10).
    Returns (..., 4).
    """
    u1, u2, v1, v2 = y[..., U1], y[..., U2], y[..., V1], y[..., V2]
    h1, h2 = relu(u1), relu(u2)
    dy = np.empty_like(y)
    dy[..., U1] = (-u1 - p.alpha * h2 - p.beta * v1 + 1.0) / p.gamma
    dy[..., U2] = (-u2 - p.alpha * h1 - p.beta * v2 + 1.0 + p.lambda2 * relu(np.asarray(c) - p.lambda1)) / p.gamma
    dy[..., V1] = (h1 - v1) / p.tau
    dy[..., V2] = (h2 - v2) / p.tau
    return dy


def euler_step(y: np.ndarray, c, p: MatsuokaConfig, dt: float) -> np.ndarray:
    """One explicit Euler step y + dt * f(y, c) (Sec. V-A: Euler, dt = 0.01)."""
    return y + dt * matsuoka_derivative(y, c, p)


def simulate(y0: np.ndarray, c: np.ndarray, p: MatsuokaConfig, dt: float) -> np.ndarray:
    """Integrate from y0 (..., 4) under inputs c (T, ...); returns states (T + 1, ..., 4), y0 first."""
    out = np.empty((len(c) + 1,) + np.shape(y0))
    out[0] = y0
    for t in range(len(c)):
        out[t + 1] = euler_step(out[t], c[t], p, dt)
    return out


def uv(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Projection of Fig. 4: U = u2 - u1, V = v2 - v1."""
    return y[..., U2] - y[..., U1], y[..., V2] - y[..., V1]


def rising_crossings(signal: np.ndarray, dt: float) -> np.ndarray:
    """Times (s) at which a 1-D signal crosses 0 upwards, linearly interpolated between samples."""
    s = np.asarray(signal)
    i = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    frac = -s[i] / (s[i + 1] - s[i])
    return (i + frac) * dt


def period(signal: np.ndarray, dt: float) -> float:
    """Mean period (s) of an oscillating 1-D signal from its upward zero crossings."""
    times = rising_crossings(signal - np.mean(signal), dt)
    if len(times) < 2:
        return float("nan")
    return float(np.mean(np.diff(times)))
