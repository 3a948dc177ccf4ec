"""The log schema: which series a run log holds, with their row shapes, dtypes and units, at each log level.

Every log says its layout in the attribute ``schema_version`` (``SCHEMA_VERSION``, 0.2 since cpgctl 0.2.0; a log
without it is 0.1, whose run config ``cpgctl.config.upgrade`` reads in this layout; a newer one is refused in one
line, ``cpgctl.store.log.open_log``).

A step series has one row per network step t, a state logged as it was at the start of step t
(protocol §4); the weight series have one row every ``log_every`` steps and one after the final update.

Log levels (``--log``):

* ``full``: every series below, weights every ``log_every`` steps (every figure, every summary).
* ``compact``: ``full`` without the series that are derived from others or that only Fig. 2c uses:
  sensors/x, motor_cpg/c, control/a, control/nu, robot/q. Every summary and figures 1 and 3-9.
* ``summary``: what the summaries, the report and the sweep tables need. A training log keeps, over
  its last ``TRAIN_TAIL`` seconds only, the training summary's series (overlap, walking, contacts;
  each measured over the last 50 s), the CPG states of the report's claims and control/p (float32),
  with the weights at the start and after the final update; a scenario log
  keeps time, control/p (float32), robot/contact and its pose error; a reference log keeps control/p
  in float64 (the replayed p^ref). Fig. 8 and 9 draw from it. A robustness scenario's log and the
  reference keep besides robot/base_pos, robot/quat and motor_cpg/y (ROBUSTNESS_SUMMARY_SERIES: its measures).
"""

from __future__ import annotations

import numpy as np

from cpgctl.config import ROBUSTNESS_KINDS, SCHEMA_VERSION  # noqa: F401  (SCHEMA_VERSION: the layout of every log)

F32, F64 = np.float32, np.float64

LEVELS = ("full", "compact", "summary")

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

#: Frequency adaptation (cpgctl.neuro.adaptation, beyond the paper): omega at the start of each step, written whole
#: when the run stops, at every level, in the logs of runs with ``network.adaptation.enabled`` only.
ADAPTATION_SERIES: dict[str, tuple[tuple[int, ...], type]] = {"adaptation/omega": ((), F64)}

COMPACT_DROPS = ("sensors/x", "motor_cpg/c", "control/a", "control/nu", "robot/q")
#: The training summary's series (``summary.TRAIN_NAMES``) and the CPG states of the report's claims.
TRAIN_SUMMARY_SERIES = ("time", "sensory_cpg/y", "sensory_rbf/a", "motor_cpg/y", "motor_rbf/a_e", "motor_rbf/a_f",
                        "targets/d_e", "targets/d_f", "control/p", "robot/contact", "robot/base_pos", "robot/quat")
SCENARIO_SUMMARY_SERIES = ("time", "control/p", "robot/contact")
#: What the robustness measures (cpgctl.engine.robustness) read besides, at ``summary``: kept by their logs and the reference.
ROBUSTNESS_SUMMARY_SERIES = ("robot/base_pos", "robot/quat", "motor_cpg/y")
#: Per-scenario datasets written at the end of a scenario at each level (evaluate).
EVALUATION_SERIES = {"full": ("evaluation/error", "evaluation/p_ref_shifted"),
                     "compact": ("evaluation/error", "evaluation/p_ref_shifted"), "summary": ("evaluation/error",)}
#: Written besides by a robustness scenario at every level.
ROBUSTNESS_EVALUATION_SERIES = ("evaluation/coherence",)


TRAIN_TAIL = 60.0
"""Seconds at the end of a training that a ``summary`` log keeps (the summaries look at the last 50 s)."""


#: Figures that read more of a training log than every level holds: the levels whose logs suffice.
FIGURE_LEVELS = {"2": ("full",), "4": ("full", "compact"), "5": ("full", "compact"), "6": ("full", "compact")}


def check_level(level: str) -> str:
    if level not in LEVELS:
        raise ValueError(f"log level '{level}': must be one of {', '.join(LEVELS)}")
    return level


def step_series(level: str, kind: str) -> dict[str, tuple[tuple[int, ...], type]]:
    """The step series of a log of ``kind`` (train, reference or a scenario kind) at ``level``."""
    check_level(level)
    if level == "full":
        return dict(STEP_SERIES)
    if level == "compact":
        return {n: s for n, s in STEP_SERIES.items() if n not in COMPACT_DROPS}
    names = TRAIN_SUMMARY_SERIES if kind == "train" else SCENARIO_SUMMARY_SERIES
    if kind == "reference" or kind in ROBUSTNESS_KINDS:
        names = names + ROBUSTNESS_SUMMARY_SERIES
    series = {n: STEP_SERIES[n] for n in names}
    if kind != "reference":  # p^ref is replayed exactly; elsewhere p only draws and checks
        series["control/p"] = ((12,), F32)
    return series


def first_logged_step(level: str, kind: str, n_steps: int, dt: float) -> int:
    """The first step a log keeps: 0, or the start of the last TRAIN_TAIL seconds of a training at ``summary``."""
    if check_level(level) == "summary" and kind == "train":
        return max(0, n_steps - int(round(TRAIN_TAIL / dt)))
    return 0


def weight_every(level: str, log_every: int | None, n_steps: int) -> int | None:
    """Steps between weight rows: ``log_every`` (None: no weights), or only the first and final rows at summary."""
    if log_every is None:
        return None
    return max(n_steps, 1) if check_level(level) == "summary" else log_every


#: The axes of each series past its first (rows): the dimension names of its labelled arrays
#: (cpgctl.store.labelled). ``sensor``: touch(1..6), desc(1..6), back(1..6); ``joint``: coxa(1..6), femur(1..6)
#: (the motor CPGs, the motor RBF neurons, and the sensory RBF neuron j of each sensor); ``cpg_state``: a
#: Matsuoka CPG's (u1, u2, v1, v2) (eq. 7-10), also the axis of an RBF weight m; ``leg``: 1..6.
AXES: dict[str, tuple[str, ...]] = {
    "time": (),
    "sensors/x": ("sensor",),
    "sensory_cpg/y": ("sensor", "cpg_state"),
    "sensory_rbf/a": ("sensor", "joint"),
    "motor_cpg/c": ("joint",),
    "motor_cpg/y": ("joint", "cpg_state"),
    **{name: ("joint",) for name in ("motor_rbf/a_e", "motor_rbf/a_f", "targets/d_e", "targets/d_f", "control/a",
                                     "control/nu", "control/p", "robot/q", "evaluation/p_ref_shifted")},
    "robot/contact": ("leg",),
    "robot/base_pos": ("position",),
    "robot/quat": ("quaternion",),
    "weights/step": (),
    "weights/sensory_m": ("sensor", "joint", "cpg_state"),
    "weights/motor_m_e": ("joint", "cpg_state"),
    "weights/motor_m_f": ("joint", "cpg_state"),
    "adaptation/omega": (),
    "evaluation/error": (),
    "evaluation/coherence": (),
}
