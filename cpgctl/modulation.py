"""Phase control modulation, eq. (4)-(6): from motor RBF activations to joint commands.

Joint order coxa(1..6), femur(1..6); angles in degrees (the calibrated reading of the paper's
units, SPEC 5): p[t+1] = p[t] + G * nu[t].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgctl.config import RobotConfig


def per_joint(values) -> np.ndarray:
    """A coxa/femur pair of values as a (12,) array: coxa(1..6), femur(1..6)."""
    return np.repeat([values.coxa, values.femur], 6).astype(float)


@dataclass(frozen=True)
class Modulation:
    """Calibrated constants of eq. (4)-(6), each (12,) except theta1, theta2."""

    sigma_e: np.ndarray
    sigma_f: np.ndarray
    gain: np.ndarray
    p_rest: np.ndarray
    theta1: float
    theta2: float

    @classmethod
    def from_robot(cls, robot: RobotConfig) -> "Modulation":
        return cls(
            sigma_e=per_joint(robot.sigma_e),
            sigma_f=per_joint(robot.sigma_f),
            gain=per_joint(robot.gain),
            p_rest=per_joint(robot.p_rest),
            theta1=robot.theta1,
            theta2=robot.theta2,
        )


FEMUR = slice(6, 12)


def phase_control(a_e: np.ndarray, a_f: np.ndarray, touch: np.ndarray, mod: Modulation) -> np.ndarray:
    """Combined phase control a (12,), eq. (4)-(5).

    a_e, a_f: (12,) motor RBF activations; touch: (6,) foot contacts of legs 1..6. The femur
    extensor (descend) is inhibited by touch: h(a^e - x_touch).
    """
    ext = a_e.copy()
    ext[FEMUR] = np.maximum(a_e[FEMUR] - touch, 0.0)
    return ext * mod.sigma_e + a_f * mod.sigma_f


def velocity(a: np.ndarray, p: np.ndarray, mod: Modulation) -> np.ndarray:
    """nu (12,), eq. (6): a [1 - min(theta1 |p_rest - p|, 1)] + theta2 (p_rest - p); p in degrees."""
    off = mod.p_rest - p
    return a * (1.0 - np.minimum(mod.theta1 * np.abs(off), 1.0)) + mod.theta2 * off


def advance(p: np.ndarray, nu: np.ndarray, mod: Modulation) -> np.ndarray:
    """p[t+1] = p[t] + G * nu[t] (degrees)."""
    return p + mod.gain * nu
