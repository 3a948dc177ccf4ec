"""RBF neuron (Sec. IV): a = phi(y, m) = exp(-eps * |y - m|^2)."""

from __future__ import annotations

import numpy as np


def sq_norm(diff: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """|diff|^2 over the last axis: (..., D) -> (...)."""
    return np.einsum("...d,...d->...", diff, diff, out=out)


def phi(y: np.ndarray, m: np.ndarray, eps) -> np.ndarray:
    """Activation of RBF neurons with weights m (..., D) at CPG states y (broadcastable, ..., D).

    eps: a float, or an array broadcasting against (...). Returns (...): closeness of y to m, in (0, 1].
    """
    return np.exp(-eps * sq_norm(y - m))
