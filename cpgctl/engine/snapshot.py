"""Snapshots of a run's full state, so that a scenario starts where the reference run was instead of
simulating the reference's undisturbed prefix again (issue 25 item 6).

A :class:`Snapshot` at step k holds what the loop carries into step k: the physics' integration state
row (``mujoco.mjtState.mjSTATE_INTEGRATION``, controls included) taken after step k-1's command and
*before* its physics step, and the controller's state at the start of step k. The loop restores it by
setting the row and making step k-1's physics step again, so that the derived fields the sensors read
(a touch sensor's contacts are one physics substep behind the state, as with ``mj_step``) are those of
the run from t = 0; then it runs from step k (``cpgctl.engine.loop.run_loop``). Drive targets and a
synchronisation scenario's disturbance depend on the step alone; a member with frequency adaptation
carries more state (its omega filters and history) and is not snapshotted.

The reference log keeps one snapshot every ``SNAPSHOT_EVERY`` seconds in the group ``snapshot/``
(``step``, ``physics``, and one dataset per ``ControllerState`` field); a scenario starts from the last
one at or before the step its disturbance first acts on, its log's rows before it copied from the
reference log (:func:`copy_prefix`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import h5py
import numpy as np

from cpgctl.neuro.controller import ControllerState
from cpgctl.store.log import LogError, LogWriter, open_log, read_dataset

SNAPSHOT_EVERY = 1.0
"""Seconds between the snapshots a reference log keeps."""
GROUP = "snapshot"
COPY_ROWS = 5000
"""Rows of the reference copied into a scenario log at a time."""


@dataclass
class Snapshot:
    step: int  # the first step the restored run makes
    physics: np.ndarray  # (nstate,) the physics' integration state after step - 1's command, before its physics step
    state: ControllerState  # the controller's state at the start of ``step`` (no batch axis)


def every(dt: float) -> int:
    """Steps between two snapshots of a run of network step ``dt``."""
    return max(1, int(round(SNAPSHOT_EVERY / dt)))


def write(writer: LogWriter, snapshots: list[Snapshot]) -> None:
    """The snapshots as the group ``snapshot/`` of a log."""
    if not snapshots:
        return
    writer.write(f"{GROUP}/step", np.array([s.step for s in snapshots], dtype=np.int64))
    writer.write(f"{GROUP}/physics", np.stack([s.physics for s in snapshots]), state="mjSTATE_INTEGRATION",
                 taken="after the command of step - 1, before its physics step")
    for f in fields(ControllerState):
        writer.write(f"{GROUP}/{f.name}", np.stack([getattr(s.state, f.name) for s in snapshots]))


def latest(path: Path, step: int) -> Snapshot | None:
    """The last snapshot of a log at or before ``step`` (None: there is none)."""
    try:
        with open_log(path) as f:
            if f"{GROUP}/step" not in f:
                return None
            steps = read_dataset(f, f"{GROUP}/step")
            before = np.flatnonzero(steps <= step)
            if not before.size:
                return None
            i = int(before[np.argmax(steps[before])])
            state = ControllerState(**{fd.name: read_dataset(f, f"{GROUP}/{fd.name}", i) for fd in fields(ControllerState)})
            return Snapshot(int(steps[i]), read_dataset(f, f"{GROUP}/physics", i), state)
    except (LogError, KeyError):
        return None


def holds(path: Path, series: dict[str, tuple[tuple[int, ...], type]], rows: int) -> bool:
    """The log at ``path`` has ``rows`` rows of every series, each in the series' dtype or in float64 (whose rows
    convert to the series' dtype as the loop's float64 values do): a scenario log can take its rows."""
    try:
        with open_log(path) as f:
            for name, (shape, dtype) in series.items():
                ds = f.get(name)
                if not isinstance(ds, h5py.Dataset) or ds.shape[1:] != shape or ds.shape[0] < rows:
                    return False
                if ds.dtype != np.dtype(dtype) and ds.dtype != np.float64:
                    return False
    except LogError:
        return False
    return True


def copy_prefix(path: Path, writer: LogWriter, series: dict[str, tuple[tuple[int, ...], type]], rows: int) -> np.ndarray:
    """Rows [0, rows) of every series of the log at ``path`` appended to ``writer`` (in the series' dtypes);
    returns its ``control/p`` rows in float64 (what a scenario keeps of every step)."""
    p = []
    with open_log(path) as f:
        for start in range(0, rows, COPY_ROWS):
            part = slice(start, min(start + COPY_ROWS, rows))
            writer.extend({name: read_dataset(f, name, part).astype(dtype) for name, (_, dtype) in series.items()})
            p.append(read_dataset(f, "control/p", part).astype(np.float64))
    return np.concatenate(p) if p else np.empty((0, 12))
