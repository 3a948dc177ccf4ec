"""Sensor-to-motor routing of the sensory RBF layer (eq. 2; Sec. V-C, Fig. 7; protocol §3).

An architecture is only its routing matrix W (M = 18 sensors x N = 12 motor CPGs):
c_j = sum_i W[i, j] * a^sens_{i,j}.
"""

from __future__ import annotations

import numpy as np

from cpgctl.config import LEGS, SENSOR_KINDS, ArchitectureConfig

M, N = 18, 12


def sensor_index(kind: str, leg: int) -> int:
    """Index i of sensor kind(leg) in the order touch(1..6), desc(1..6), back(1..6)."""
    return SENSOR_KINDS.index(kind) * 6 + leg - 1


BACK1 = sensor_index("back", 1)
"""back(1): the sensor whose coxa weights Fig. 4 and Sec. VI discuss (binding segments, similarity)."""


def joint_index(kind: str, leg: int) -> int:
    """Index j of joint kind(leg) in the order coxa(1..6), femur(1..6)."""
    return ("coxa", "femur").index(kind) * 6 + leg - 1


def routing_matrix(arch: ArchitectureConfig) -> np.ndarray:
    """W (18, 12). ``all``: 1/M everywhere (eq. 2). ``single``: one 1 per column."""
    if arch.routing == "all":
        return np.full((M, N), 1.0 / M)
    w = np.zeros((M, N))
    for k in LEGS:
        src = arch.source[k]
        w[sensor_index(arch.coxa_sensor, src), joint_index("coxa", k)] = 1.0
        w[sensor_index(arch.femur_sensor, src), joint_index("femur", k)] = 1.0
    return w


def unbound_joints(w: np.ndarray, cut_sensors: list[int]) -> np.ndarray:
    """Joints j left without any sensory entrainment when the sensors ``cut_sensors`` read 0."""
    alive = np.ones(M, dtype=bool)
    alive[list(cut_sensors)] = False
    return np.flatnonzero(~(w[alive] > 0).any(axis=0))


def leg_sensors(leg: int) -> list[int]:
    """Indices of the three sensors (touch, desc, back) of one leg."""
    return [sensor_index(kind, leg) for kind in SENSOR_KINDS]
