"""Matsuoka neural oscillator, the CPG of the paper: eq. (7)-(10), Sec. V-A.

State y = (u1, u2, v1, v2) along the last axis; any leading shape is a population of
independent oscillators (18 sensory CPGs are one (18, 4) array, B runs' 30 CPGs one (B, 30, 4)).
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


class Coefficients:
    """Eq. (7)-(10) of B oscillator populations with their own parameters, batch axis first:
    k (B, 8, 4), bias (B, 1, 4), gain = lambda2 / gamma (B, 1), lambda1 (B, 1)."""

    def __init__(self, params: list[MatsuokaConfig],
                 couplings: list[tuple[np.ndarray, np.ndarray] | None] | None = None):
        """``couplings[b]``: member b's per-oscillator (lambda1, lambda2), each (n,), replacing its
        shared values (per-layer coupling); None, or all None, keeps one shared pair per member."""
        parts = [_coefficients(p) for p in params]
        self.k = np.stack([k for k, _, _ in parts])
        self.bias = np.stack([b for _, b, _ in parts])[:, None, :]
        couplings = couplings or [None] * len(params)
        if all(c is None for c in couplings):
            self.gain = np.array([[g] for _, _, g in parts])
            self.lambda1 = np.array([[p.lambda1] for p in params])
        else:
            n = len(next(c for c in couplings if c is not None)[0])
            self.lambda1 = np.array([np.full(n, p.lambda1) if c is None else c[0] for p, c in zip(params, couplings)])
            self.gain = np.array([np.full(n, g) if c is None else c[1] / p.gamma
                                  for (_, _, g), p, c in zip(parts, params, couplings)])


def derivative(y: np.ndarray, c: np.ndarray, coef: Coefficients, out: np.ndarray | None = None,
               scratch: np.ndarray | None = None) -> np.ndarray:
    """dy/dt of eq. (7)-(10) for B populations: y (B, n, 4), inputs c (B, n); returns (B, n, 4).

    One matrix product per population (numpy runs one BLAS call per batch member, so a member's
    arithmetic is the same in any batch). ``scratch`` (B, n, 8) spares an allocation.
    """
    yh = np.empty(y.shape[:-1] + (8,)) if scratch is None else scratch
    yh[..., :4] = y
    np.maximum(y, 0.0, out=yh[..., 4:])
    out = np.matmul(yh, coef.k, out=out)
    out += coef.bias
    drive = c - coef.lambda1
    np.maximum(drive, 0.0, out=drive)
    drive *= coef.gain
    out[..., U2] += drive
    return out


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
    Evaluated as one matrix product (see ``_coefficients``).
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


def cpg_periods(y: np.ndarray, dt: float) -> np.ndarray:
    """Mean period (s) of each CPG in y (T, n, 4) from upward crossings of U = u2 - u1."""
    u, _ = uv(np.asarray(y, float))
    return np.array([period(u[:, i], dt) for i in range(u.shape[1])])
