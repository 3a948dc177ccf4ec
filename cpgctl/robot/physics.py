"""The physics seam of the closed loop: what the loop asks of B robots stepped together, and the backends
that offer it.

* ``mujoco`` (default): MuJoCo C, ``hexapod.HexapodBatch`` (``mujoco.batch`` on CPU threads, float64).
* ``warp``: MuJoCo Warp, ``cpgctl.robot.warp.WarpBatch`` (float32 kernels on the GPU when one is present,
  else on Warp's CPU device); needs the ``warp`` extra (``pip install 'cpgctl[warp]'``).

Both read the same sensors and pose (``hexapod.POSE_SIZE``) as (B, ...) arrays from the same model.
"""

from __future__ import annotations

from typing import Protocol

import mujoco
import numpy as np

from cpgctl.config import PerJoint, RobotConfig
from cpgctl.robot.hexapod import HexapodBatch, PhysicsError

__all__ = ["KINDS", "Physics", "PhysicsError", "check_kind", "kind_of", "label", "make_physics"]

KINDS = ("mujoco", "warp")
"""The physics a run can be simulated on (``--physics``)."""


class Physics(Protocol):
    """B robots advanced together (``hexapod.HexapodBatch`` on CPU threads; ``warp.WarpBatch`` on MuJoCo Warp)."""

    n: int
    x: np.ndarray  # (B, 18) sensors, filled by read()
    pose: np.ndarray  # (B, hexapod.POSE_SIZE): q (12), contact (6), base_pos (3), quat (4), filled by read()
    label: str  # which physics, with its version and device (the logs' ``physics`` attribute)

    def read(self) -> None:
        """Fill ``x`` and ``pose`` from the current state."""

    def command(self, p_deg: np.ndarray) -> None:
        """Servo targets from commanded angles (B, 12), degrees."""

    def step(self, members: np.ndarray | None) -> None:
        """Advance the members (indices; None: all) by one network step."""

    def healthy(self) -> np.ndarray:
        """(B,) the member's state is finite and its robot has not flipped."""

    def set_model(self, model: mujoco.MjModel) -> None:
        """Go on with every member on ``model`` (same layout; a damaged robot, ``world.DamagedPhysics``)."""

    def get_state(self, b: int) -> np.ndarray:
        """A copy of member b's full physics state (MuJoCo C: its mjSTATE_INTEGRATION row; the shared-prefix
        snapshots of ``engine.snapshot``, MuJoCo C only)."""

    def set_state(self, b: int, row: np.ndarray) -> None:
        """Member b's full physics state from a row of :meth:`get_state` (its derived fields follow at the next step)."""


def check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise PhysicsError(f"--physics: must be one of {', '.join(KINDS)}, got '{kind}'")
    return kind


def make_physics(kind: str, robot: RobotConfig, n: int = 1, nthread: int | None = None,
                 spec: mujoco.MjSpec | None = None, p_rest: PerJoint | None = None) -> Physics:
    """The loop's physics of ``kind`` for ``n`` robots of ``robot`` (``spec``: a changed world, else the robot's),
    standing at ``p_rest`` (the run's ``modulation.p_rest``; None: the shipped calibration's); ``nthread``: MuJoCo
    C's threads (Warp runs on its device)."""
    if check_kind(kind) == "mujoco":
        return HexapodBatch(robot, n, nthread, spec=spec, p_rest=p_rest)
    return _warp().WarpBatch(robot, n, spec=spec, p_rest=p_rest)


def label(kind: str) -> str:
    """Which physics ``kind`` runs, with its version and device, e.g. ``mujoco-warp 4.0.0 (cpu)``, without
    building a model."""
    if check_kind(kind) == "mujoco":
        return f"mujoco {mujoco.__version__} (C)"
    return _warp().label()


def kind_of(physics_label: str | None) -> str:
    """The kind (``KINDS``) a log's ``physics`` attribute names; a log without one was made on MuJoCo C."""
    return "warp" if physics_label and str(physics_label).startswith("mujoco-warp") else "mujoco"


def _warp():
    try:
        from cpgctl.robot import warp
    except ImportError as err:
        raise PhysicsError(f"--physics warp: MuJoCo Warp is not installed ({err.name} missing); "
                           f"install the extra: pip install 'cpgctl[warp]'") from None
    return warp
