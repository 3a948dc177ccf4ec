"""The phase control modulation, eq. (4)-(6): how the motor RBF activations move the joints, and its calibration."""

from __future__ import annotations

from cpgctl.config.base import LEGS, LegKey, Name, _leg_key, _Model, between
from pydantic import (
    field_validator,
    model_validator,
)


class PerJoint(_Model):
    coxa: between(-1000, 1000)
    femur: between(-1000, 1000)


class ModulationConfig(_Model):
    """The constants of eq. (4)-(6), calibrated for a robot (``configs/modulation/phantomx.yaml``)."""

    name: Name = "phantomx"
    p_rest: PerJoint = PerJoint(coxa=0.0, femur=20.0)
    """Resting position of eq. (6) in degrees: the standing pose (femur down), protocol §5 / 9."""
    gain: PerJoint = PerJoint(coxa=0.8, femur=1.5)
    """G: p advances by G * nu degrees per network step."""
    sigma_e: PerJoint = PerJoint(coxa=1.5, femur=3.0)
    sigma_f: PerJoint = PerJoint(coxa=-1.5, femur=-3.0)
    theta1: between(0, 10) = 1 / 150
    theta2: between(0, 10) = 0.03
    """The paper's 0.008 is recalibrated for the MuJoCo model (configs/modulation/phantomx.yaml)."""
    theta2_coxa: between(0, 10) | None = None
    """theta2 of the coxa joints where it differs from ``theta2`` (beyond the paper; None: one theta2 for all
    joints). A small value (the paper's 0.008) makes the coxa integrate its activations, a sawtooth that
    retracts through a long stance, where 0.03 makes it follow them."""
    kappa: PerJoint = PerJoint(coxa=0.0, femur=0.0)
    """Peak threshold of the phase control (beyond the paper): each motor RBF activation enters eq. (4)
    as h(a - kappa) / (1 - kappa), so that only its peak moves the joint; 0 is the paper's eq. (4)."""
    search: between(0, 1) = 0.0
    """rho: least femur extensor activation of an airborne foot, eq. (5) as h(max(a^e, rho) - x_touch)
    (beyond the paper); 0 is the paper's eq. (5)."""
    stance_retract: float | dict[int, float] = 0.0
    """rho_c: least coxa extensor (retraction) activation of a foot on the ground, eq. (4) for the coxa as
    sigma_e max(a^e, rho_c x_touch) + ... (beyond the paper, a stance reflex): a stance foot keeps
    retracting through a long stance instead of following the coxa's near-sinusoid; 0 is the paper's eq. (4).
    One value for every leg, or per leg ({leg: value}, legs left out 0)."""
    protract_cut: float | dict[int, float] = 0.0
    """c: touch inhibition of the coxa flexor (protraction), eq. (5) applied to the coxa as
    h(a^f - c x_touch) (beyond the paper): a foot on the ground is not swung forward; 0 is the paper's eq. (4).
    One value for every leg, or per leg as ``stance_retract``."""
    coxa_sweep: dict[LegKey, between(0, 10)] = {}
    """Scale of the coxa's gains sigma_e, sigma_f of eq. (4) per leg ({leg: scale}, legs left out 1; beyond the
    paper): eq. (6) drives the coxa toward p_rest + sigma a / theta2, so a scale s makes that leg's sweep s times
    its own without changing its speed (the time constant 1 / (G theta2) stays); {} is the paper's eq. (4). The
    caterpillar design doubles its middle legs' sweep (research/gait-study/README.md §7)."""
    coxa_rest: dict[LegKey, between(-180, 180)] = {}
    """The coxa's resting position p_rest of eq. (6) per leg, degrees ({leg: angle}, legs left out ``p_rest.coxa``;
    beyond the paper): where a leg's coxa relaxes to between its events (the standing pose at the start and the
    coxa's "back" sensor keep ``p_rest.coxa``); {} is the paper's one p_rest per joint."""

    @field_validator("stance_retract", "protract_cut", mode="before")
    @classmethod
    def _one_or_per_leg(cls, v):
        """A number in [0, 1], or {leg 1..6: number in [0, 1]} (keys may be JSON strings)."""
        per_leg = isinstance(v, dict)
        items = {_leg_key(k): x for k, x in v.items()} if per_leg else {None: v}
        number = lambda x: isinstance(x, (int, float)) and not isinstance(x, bool) and 0 <= x <= 1
        if not all(number(x) for x in items.values()) or (per_leg and not set(items) <= set(LEGS)):
            raise ValueError(f"must be a number in [0, 1], or one per leg as {{leg 1..6: number in [0, 1]}}, got {v!r}")
        return {k: float(x) for k, x in items.items()} if per_leg else float(v)

    @model_validator(mode="after")
    def _signs(self):
        if self.sigma_e.coxa <= 0 or self.sigma_e.femur <= 0:
            raise ValueError("sigma_e must be positive (extension), protocol §1")
        if self.sigma_f.coxa >= 0 or self.sigma_f.femur >= 0:
            raise ValueError("sigma_f must be negative (flexion), protocol §1")
        if not all(0 <= k < 1 for k in (self.kappa.coxa, self.kappa.femur)):
            raise ValueError(f"kappa: must be >= 0 and < 1 (a fraction of an activation's peak), got "
                             f"coxa {self.kappa.coxa:g}, femur {self.kappa.femur:g}")
        if not all(-180 <= a <= 180 for a in (self.p_rest.coxa, self.p_rest.femur)):
            raise ValueError("p_rest must be joint angles in -180..180 degrees")
        return self


MODULATION_FIELDS = tuple(f for f in ModulationConfig.model_fields if f != "name")
"""The fields that a 0.1 robot config carried (cpgctl.config.upgrade)."""
