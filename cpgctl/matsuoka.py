"""Matsuoka neural oscillator, the CPG of the paper: eq. (7)-(10), Sec. V-A.

State y = (u1, u2, v1, v2) along the last axis; any leading shape is a population of
independent oscillators (18 sensory CPGs are one (18, 4) array).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from cpgctl.config import MatsuokaConfig

U1, U2, V1, V2 = 0, 1, 2, 3


def relu(q):
    """h(q) = max(q, 0)."""
    return np.maximum(q, 0.0)


@lru_cache(maxsize=8)
def _coefficients(p: MatsuokaConfig) -> tuple[np.ndarray, np.ndarray, float]:
    """Eq. (7)-(10) as dy/dt = [y, h(y)] @ K + b (+ the input term on u2).

    Rows of K: the components of y (u1, u2, v1, v2), then of h(y) (only h(u1), h(u2) are used);
    columns: the derivatives (du1, du2, dv1, dv2).
    """
    g, t, a, b = p.gamma, p.tau, p.alpha, p.beta
    k = np.zeros((8, 4))
    k[U1, U1] = k[U2, U2] = -1 / g  # -u / gamma
    k[V1, U1] = k[V2, U2] = -b / g  # -beta v / gamma (self-inhibition through adaptation)
    k[V1, V1] = k[V2, V2] = -1 / t  # -v / tau
    k[4 + U2, U1] = k[4 + U1, U2] = -a / g  # -alpha h(u_other) / gamma (mutual inhibition)
    k[4 + U1, V1] = k[4 + U2, V2] = 1 / t  # h(u) / tau
    bias = np.array([1 / g, 1 / g, 0.0, 0.0])  # tonic input 1 / gamma
    return k, bias, p.lambda2 / g


def matsuoka_derivative(y: np.ndarray, c: np.ndarray | float, p: MatsuokaConfig,
                        coupling: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """dy/dt of eq. (7)-(10):

        tau   dv1/dt = h(u1) - v1
        tau   dv2/dt = h(u2) - v2
        gamma du1/dt = -u1 - alpha h(u2) - beta v1 + 1
        gamma du2/dt = -u2 - alpha h(u1) - beta v2 + 1 + lambda2 h(c - lambda1)

    y: (..., 4) states (u1, u2, v1, v2); c: (...) input c(t) entraining u2. Returns (..., 4).
    ``coupling``: optional (lambda1, lambda2) arrays of shape (...) replacing p's, one per oscillator
    (per-layer coupling); None uses p's shared values.
    Evaluated as one matrix product (see ``_coefficients``) because it runs 30 times a step.
    """
    k, bias, gain = _coefficients(p)
    lambda1 = p.lambda1
    if coupling is not None:
        lambda1, gain = coupling[0], coupling[1] / p.gamma
    dy = np.concatenate([y, relu(y)], axis=-1) @ k + bias
    dy[..., U2] += gain * relu(np.asarray(c) - lambda1)
    return dy


def euler_step(y: np.ndarray, c, p: MatsuokaConfig, dt: float,
               coupling: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """One explicit Euler step y + dt * f(y, c) (Sec. V-A: Euler, dt = 0.01)."""
    return y + dt * matsuoka_derivative(y, c, p, coupling)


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
