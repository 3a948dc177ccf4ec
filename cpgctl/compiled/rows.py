"""The loop's per-step copies compiled (numba): the physics' read of sensors and pose from the simulations'
rows (``hexapod.HexapodBatch.read``) and the servo targets into them (``command``), the drive's targets and
learning rates of a step (``targets.Drive.at``) and the recorder's row (``loop.Recorder.record``).

Each replaces a few numpy calls by one call that only copies and compares, or converts degrees to radians as
``np.radians`` does (x * (pi / 180), one rounding), so the values are numpy's exactly (tests/test_copies.py)
and need no check like ``cpgctl.neuro.kernel``'s. The callers take it from ``compiled.copies()`` when they are made
and keep their numpy code where that is None. ``cache=True``: compiled once per installation, then loaded.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

F2 = types.Array(types.float64, 2, "C")
F2A = types.Array(types.float64, 2, "A", readonly=True)
F3 = types.Array(types.float64, 3, "C")
I1 = types.Array(types.intp, 1, "C", readonly=True)
F1 = types.Array(types.float64, 1, "C", readonly=True)
F1W = types.Array(types.float64, 1, "C")
F2R = types.Array(types.float64, 2, "C", readonly=True)
U3 = types.Array(types.uint8, 3, "C", readonly=True)


@njit(types.void(F2, F2A, I1, I1, F1, F2, F2), cache=True)
def read(state, sensordata, gather, touch, threshold, raw, x):
    """raw[b] = state[b, gather]; the sensors x (B, 18): touch k = sensordata[b, touch[k]] > 0 (also raw's
    contact columns 12..17), then raw's last 12 columns (femur qvel, coxa qpos) > threshold (12,)."""
    n_raw = gather.shape[0]
    for b in range(state.shape[0]):
        for k in range(n_raw):
            raw[b, k] = state[b, gather[k]]
        for k in range(6):
            on = 1.0 if sensordata[b, touch[k]] > 0 else 0.0
            x[b, k] = on
            raw[b, 12 + k] = on
        for k in range(12):
            x[b, 6 + k] = 1.0 if raw[b, n_raw - 12 + k] > threshold[k] else 0.0


@njit(types.void(F2A, F2, I1), cache=True)
def command(p_deg, state, cols):
    """The servo targets state[b, cols[j]] = radians(p_deg[b, j]) (the actuators' ctrl columns of the rows)."""
    for b in range(p_deg.shape[0]):
        for j in range(cols.shape[0]):
            state[b, cols[j]] = p_deg[b, j] * (np.pi / 180.0)


@njit(types.void(types.intp, U3, F2R, F2, F1W), cache=True)
def drive(t, table, eta_table, d, eta):
    """d (B, 24) = table[t] (0 or 1, uint8) and eta (B,) = eta_table[t]."""
    for b in range(d.shape[0]):
        for k in range(d.shape[1]):
            d[b, k] = table[t, b, k]
        eta[b] = eta_table[t, b]


@njit(types.void(types.intp, F2A, F2A, F2A, F3, F3, F3), cache=True)
def record(n, rec, pose, d, rec_rows, pose_rows, d_rows):
    """Row n of the recorder's (chunk, B, ...) buffers: the controller's record, the pose, the targets."""
    for b in range(rec.shape[0]):
        for k in range(rec.shape[1]):
            rec_rows[n, b, k] = rec[b, k]
        for k in range(pose.shape[1]):
            pose_rows[n, b, k] = pose[b, k]
        for k in range(d.shape[1]):
            d_rows[n, b, k] = d[b, k]
