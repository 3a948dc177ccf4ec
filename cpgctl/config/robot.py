"""The robot: its MJCF model, physics, servo settings and tibia stance (eq. 4-6: ``cpgctl.config.modulation``)."""

from __future__ import annotations

from typing import Literal

from cpgctl.config.base import Name, _Model, between


class RobotConfig(_Model):
    """The MuJoCo hexapod: model file, physics step, servos; its standing pose is the modulation's p_rest."""

    name: Name = "phantomx"
    mjcf: str = "phantomx.xml"
    timestep: between(1e-5, 0.01) = 0.002
    substeps: between(1, 100, kind=int) = 5
    integrator: Literal["Euler", "RK4", "implicit", "implicitfast"] = "implicitfast"
    servo_kp: between(0, 1000, above=True) = 15.0
    servo_kv: between(0, 100) = 0.3
    servo_force: between(0, 100, above=True) = 1.5
    tibia_stance: between(-180, 180) = 70.0
    """Tibia angle held by its own servo, degrees (70: perpendicular to the femur)."""
    flip_tilt: between(0, 180, above=True) = 80.0
    """A run diverges when the torso tilts more than this many degrees."""
