"""RBF neuron (Sec. IV): a = phi(y, m) = exp(-eps * |y - m|^2)."""

from __future__ import annotations

import numpy as np


def phi(y: np.ndarray, m: np.ndarray, eps: float) -> np.ndarray:
    """Activation of RBF neurons with weights m (..., D) at CPG states y (broadcastable, ..., D).

    Returns (...): closeness of y to m, in (0, 1].
    """
    diff = y - m
    return np.exp(-eps * np.einsum("...d,...d->...", diff, diff))
