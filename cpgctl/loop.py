"""The closed loop over time (SPEC 4), shared by training and the synchronisation scenarios.

A thin sequencer: read sensors -> (disturb) -> controller step -> (force) -> command ->
physics -> record. No maths here; the controller, the robot and the disturbance own theirs.
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from cpgctl.controller import ControllerState, PhaseController
from cpgctl.hexapod import Hexapod
from cpgctl.log import LogWriter

F32, F64 = np.float32, np.float64

#: Datasets with one row per network step t (a state is logged as it was at the start of step t).
STEP_SERIES: dict[str, tuple[tuple[int, ...], type]] = {
    "time": ((), F64),
    "sensors/x": ((18,), F32),
    "sensory_cpg/y": ((18, 4), F32),
    "sensory_rbf/a": ((18, 12), np.float16),  # activations in [0, 1]: half precision keeps the log small
    "motor_cpg/c": ((12,), F32),
    "motor_cpg/y": ((12, 4), F32),
    "motor_rbf/a_e": ((12,), F32),
    "motor_rbf/a_f": ((12,), F32),
    "targets/d_e": ((12,), F32),
    "targets/d_f": ((12,), F32),
    "control/a": ((12,), F32),
    "control/nu": ((12,), F32),
    "control/p": ((12,), F64),
    "robot/q": ((12,), F32),
    "robot/contact": ((6,), F32),
    "robot/base_pos": ((3,), F32),
    "robot/quat": ((4,), F32),
}

#: Units of the step datasets that carry physical units (an attribute ``units`` on each).
UNITS = {"time": "s", "control/p": "deg", "control/nu": "deg/step / G", "robot/q": "rad", "robot/base_pos": "m",
         "robot/quat": "(w, x, y, z)"}

#: Weights m[t] at the start of step t, every ``log_every`` steps and after the final update.
WEIGHT_SERIES: dict[str, tuple[tuple[int, ...], type]] = {
    "weights/step": ((), np.int64),
    "weights/sensory_m": ((18, 12, 4), F32),
    "weights/motor_m_e": ((12, 4), F32),
    "weights/motor_m_f": ((12, 4), F32),
}


class Disturbance(Protocol):
    """What a scenario changes in the loop (SPEC 7); training has none."""

    def sense(self, t: int, x: np.ndarray) -> np.ndarray:
        """The sensors x[t] as the controller sees them (e.g. a sensory cut)."""

    def force(self, t: int, state: ControllerState) -> None:
        """Overwrite the commanded angles p[t+1] of forced joints in ``state`` (replay)."""


def weight_row(t: int, state: ControllerState) -> dict[str, np.ndarray]:
    return {
        "weights/step": t,
        "weights/sensory_m": state.m_sens,
        "weights/motor_m_e": state.m_e,
        "weights/motor_m_f": state.m_f,
    }


def run_loop(
    hexapod: Hexapod,
    controller: PhaseController,
    d_e: np.ndarray,
    d_f: np.ndarray,
    eta: np.ndarray,
    writer: LogWriter,
    log_every: int | None = None,
    disturbance: Disturbance | None = None,
    progress: Callable[[int], None] | None = None,
) -> tuple[str, int]:
    """Run len(d_e) network steps. d_e, d_f: (T, 12) targets; eta: (T,) learning rates.

    ``log_every`` None logs no weights. Returns (status, steps done): status 'complete', or
    'diverged' when a state turns non-finite or the robot flips. KeyboardInterrupt propagates
    (the caller closes the log as interrupted).
    """
    dt = controller.net.dt
    n_steps = len(d_e)
    for t in range(n_steps):
        x = hexapod.sensors()
        if disturbance is not None:
            x = disturbance.sense(t, x)
        q, contact, base, quat = hexapod.joint_angles(), hexapod.contact(), hexapod.base_pos(), hexapod.base_quat()
        if log_every and t % log_every == 0:
            writer.append(weight_row(t, controller.state))
        rec = controller.step(x, d_e[t], d_f[t], eta[t])
        if disturbance is not None:
            disturbance.force(t, controller.state)
        hexapod.command(np.radians(controller.state.p))
        hexapod.step()
        writer.append({
            "time": t * dt,
            "sensors/x": rec.x,
            "sensory_cpg/y": rec.y_sens,
            "sensory_rbf/a": rec.a_sens,
            "motor_cpg/c": rec.c,
            "motor_cpg/y": rec.y_mot,
            "motor_rbf/a_e": rec.a_e,
            "motor_rbf/a_f": rec.a_f,
            "targets/d_e": d_e[t],
            "targets/d_f": d_f[t],
            "control/a": rec.a,
            "control/nu": rec.nu,
            "control/p": rec.p,
            "robot/q": q,
            "robot/contact": contact,
            "robot/base_pos": base,
            "robot/quat": quat,
        })
        if t % 100 == 0 or t == n_steps - 1:
            if progress is not None:
                progress(t)
            if not (controller.is_finite() and hexapod.is_finite()) or hexapod.flipped():
                return "diverged", t + 1
    if log_every:
        writer.append(weight_row(n_steps, controller.state))
    return "complete", n_steps
