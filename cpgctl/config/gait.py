"""Gaits (target patterns, protocol §3) and architectures (Fig. 7: which sensors feed which motor CPGs)."""

from __future__ import annotations

from typing import Annotated, Literal

from cpgctl.config.base import (
    LEGS,
    Fraction,
    Leg,
    LegKey,
    Name,
    _Model,
    between,
    joint_names,
)
from pydantic import (
    Field,
    field_validator,
    model_validator,
)


class EventConfig(_Model):
    """One target event: d^e or d^f of one joint is 1 on [start, end) (fractions of the cycle, mod 1)."""

    joint: str
    direction: Literal["e", "f"]
    start: between(0, 1)
    end: between(0, 1)

    @field_validator("joint")
    @classmethod
    def _joint_name(cls, v: str) -> str:
        if v not in joint_names():
            raise ValueError(f"joint must be one of {', '.join(joint_names())}")
        return v

    @model_validator(mode="after")
    def _nonempty(self):
        if (self.end - self.start) % 1 == 0:
            raise ValueError("event must have end != start (mod 1)")
        return self


class GaitConfig(_Model):
    name: Name
    period: between(0.1, 100) = 2.23
    """T, seconds; at least 10 network steps (checked with the network in RunConfig)."""
    swing_duration: Annotated[float, Field(gt=0, lt=1)]
    swing_start: dict[LegKey, Fraction]
    events: list[EventConfig] = []
    """Overrides of the events derived from the swing windows (replace that joint/direction)."""
    lift_fraction: Annotated[float, Field(gt=0, lt=1)] | None = None
    """Fraction of the swing that the femur's lift event d^f spans from the swing's start (beyond the
    paper): None is protocol §2's first third; 2/3 holds the foot up through the protraction, which a
    short event cannot do through the leaky integrator of eq. (6). The descend event stays the last third."""
    retract_shift: between(-1 / 3, 1 / 3) | None = None
    """Shift of the coxa's retraction event d^e (the power stroke) in fractions of the stance (beyond the
    paper): None is protocol §2's middle third of the stance; 1/3 puts it in the last third, so that the
    coxa is most retracted when the foot lifts instead of sliding the stance foot forward before the lift."""
    retract_fraction: Annotated[float, Field(gt=0, le=1)] | None = None
    """Length of the coxa's retraction event d^e in fractions of the stance, centred where protocol §2 puts it
    (beyond the paper): None is protocol §2's third. The ripple's third of a 5/6 stance (5/18 of the cycle) is
    longer than the tripod's (1/6): the RBF centroid of a long window lies further inside the CPG's limit cycle,
    so its peak activation (the overlap) stays lower (research/gait-study/README.md §5)."""

    @field_validator("swing_start")
    @classmethod
    def _all_legs(cls, v: dict[int, float]) -> dict[int, float]:
        if sorted(v) != list(LEGS):
            raise ValueError("must give a start fraction for each of legs 1..6")
        return v


# --------------------------------------------------------------------------- architecture (protocol §3)
class ArchitectureConfig(_Model):
    """How sensory RBF activations reach motor CPG j: c_j = sum_i W[i, j] a^sens_{i,j}.

    ``routing: all`` is eq. (2), W = 1/M. ``routing: single`` relays one sensor per joint:
    coxa(k) takes ``coxa_sensor`` of leg source[k], femur(k) takes ``femur_sensor`` of leg source[k].
    """

    name: Name
    routing: Literal["all", "single"]
    source: dict[LegKey, Leg] = {k: k for k in LEGS}
    coxa_sensor: Literal["touch", "desc", "back"] = "back"
    femur_sensor: Literal["touch", "desc", "back"] = "touch"

    @field_validator("source")
    @classmethod
    def _source_legs(cls, v: dict[int, int]) -> dict[int, int]:
        if sorted(v) != list(LEGS) or not set(v.values()) <= set(LEGS):
            raise ValueError("must map each of legs 1..6 to a leg in 1..6")
        return v


# --------------------------------------------------------------------------- robustness blocks (beyond the paper)
