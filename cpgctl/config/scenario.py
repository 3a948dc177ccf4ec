"""Scenarios (protocol §7): the paper's phase shift and sensory cut, the period change, the robustness worlds."""

from __future__ import annotations

from typing import Annotated, Literal

from cpgctl.config.base import (
    LEGS,
    MAX_DURATION,
    MAX_SEED,
    RESERVED_NAMES,
    ROBUSTNESS_KINDS,
    SCENARIO_KINDS,
    Duration,
    Leg,
    Name,
    _Model,
    between,
)
from pydantic import (
    Field,
    field_validator,
    model_validator,
)


class TerrainConfig(_Model):
    """rough-terrain: a height field of seeded random bumps (cpgctl/robot/world.py), flat within ``flat_radius`` of the start."""

    amplitude: between(0, 0.2) = 0.005
    """RMS bump height, metres."""
    correlation_length: between(0.01, 1) = 0.08
    """Gaussian correlation length of the bumps, metres (grid spacing: a quarter of it)."""
    size: between(0.5, 50) = 6.0
    """Half-width of the square field, metres (the robot walks ~8 cm/s)."""
    flat_radius: between(0, 5) = 0.4
    seed: between(0, MAX_SEED, kind=int) | None = None
    """Seed of the bumps; None (left out): the trained run's seed, so that seeds of a sweep draw other fields."""

    @model_validator(mode="after")
    def _grid(self):
        if 8 * self.size / self.correlation_length > 2000:
            raise ValueError(f"size / correlation_length must be at most 250 (a grid of at most 2001 x 2001 points), "
                             f"got {self.size:g} / {self.correlation_length:g}")
        return self


class SlopeConfig(_Model):
    """slope: the floor tilted by ``angle`` degrees about the y axis; > 0 uphill along +x (the walking direction)."""

    angle: between(-89, 89) = 5.0


class DamageConfig(_Model):
    """leg-damage: from ``t_damage`` leg ``leg``'s joints go limp (servo gains 0), lock (the servos hold the
    commanded angles of t_damage) or its tibia is shortened to ``tibia_scale`` of its length (a model change)."""

    leg: Leg = 3
    mode: Literal["limp", "locked", "short-tibia"] = "limp"
    t_damage: between(0, MAX_DURATION) = 20.0
    tibia_scale: between(0.1, 1) = 0.5


class NoiseConfig(_Model):
    """sensor-noise: from ``t_start`` the binary sensors of ``legs`` are delayed by ``delay_steps`` network steps
    and each is flipped with probability ``flip_probability`` per step (its own ``seed``)."""

    t_start: between(0, MAX_DURATION) = 20.0
    flip_probability: between(0, 1) = 0.05
    delay_steps: between(0, 10_000, kind=int) = 0
    legs: list[Leg] = list(LEGS)
    seed: between(0, MAX_SEED, kind=int) | None = None
    """Seed of the flips; None (left out): the trained run's seed."""

    @field_validator("legs")
    @classmethod
    def _noisy_legs(cls, v: list[int]) -> list[int]:
        if not v or len(set(v)) != len(v):
            raise ValueError("must be distinct legs in 1..6, at least one")
        return v


class PayloadConfig(_Model):
    """payload: a body of ``mass`` kg fixed to the torso at ``offset`` (m, torso frame; default on its top)."""

    mass: between(0, 100, above=True) = 0.5
    offset: Annotated[list[between(-1, 1)], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.04]


_BLOCKS = {"rough-terrain": "terrain", "slope": "slope", "leg-damage": "damage", "sensor-noise": "noise",
           "payload": "payload"}
"""The parameter block each robustness kind needs."""


# --------------------------------------------------------------------------- scenario (protocol §7)
class ScenarioConfig(_Model):
    name: Name
    """The log is DIR/<name>.h5: neither RESERVED_NAMES nor RESERVED_NAMES.<anything> (their partial logs)."""
    kind: Literal["phase-shift", "sensory-cut", "period-change", "rough-terrain", "slope", "leg-damage", "sensor-noise", "payload"]
    duration: Duration = 150.0
    t_shift: between(0, MAX_DURATION) = 44.6
    delta: between(0, 100) = 0.5575
    """Phase shift Delta in seconds (default T/4 of the 2.23 s cycle); less than one period (check_scenario).
    t_shift and delta are the paper kinds' (SCENARIO_KINDS); a robustness kind's onset is in its block."""
    forced_legs: list[Leg] = [1, 2]
    cut_legs: list[Leg] = []
    error_legs: list[Leg] = [3, 4, 5, 6]
    recovery_threshold: between(0, 180, above=True) = 5.0
    """Pose error (degrees) below which the controller counts as re-synchronised."""
    terrain: TerrainConfig | None = None
    slope: SlopeConfig | None = None
    damage: DamageConfig | None = None
    noise: NoiseConfig | None = None
    payload: PayloadConfig | None = None
    """Robustness blocks (ROBUSTNESS_KINDS): a kind's own block is required, others combine with it."""
    period_factor: between(0.5, 2.0) = 1.0
    """period-change (beyond the paper): from t_shift the forced legs replay the reference time-scaled to
    this many gait periods a cycle (1.1: 10 % slower); the other kinds leave it at 1."""
    omega: Literal["free", "frozen"] = "free"
    """Frequency adaptation (beyond the paper) in this run, for a run trained with it: free, omega follows
    (A3, A4); frozen, it keeps the trained value (the rhythm of a run without adaptation, from the same training)."""

    @field_validator("name")
    @classmethod
    def _log_name(cls, v: str) -> str:
        if v.split(".")[0].lower() in RESERVED_NAMES:
            raise ValueError(f"must not be {' or '.join(RESERVED_NAMES)}, nor start with one and a '.' "
                             f"(the scenario's log is DIR/<name>.h5), got '{v}'")
        return v

    @field_validator("error_legs")
    @classmethod
    def _some_legs(cls, v: list[int]) -> list[int]:
        if not v:
            raise ValueError("must name at least one leg in 1..6")
        return v

    @field_validator("forced_legs", "cut_legs", "error_legs")
    @classmethod
    def _legs(cls, v: list[int]) -> list[int]:
        if len(set(v)) != len(v):
            raise ValueError("must be distinct legs in 1..6")
        return v

    @model_validator(mode="after")
    def _shift_inside(self):
        if self.kind in SCENARIO_KINDS and self.t_shift >= self.duration:
            raise ValueError(f"t_shift ({self.t_shift}) must be before the end of the run (duration {self.duration})")
        if self.kind == "sensory-cut" and not self.cut_legs:
            raise ValueError("cut_legs: a sensory-cut scenario must cut at least one leg")
        if self.kind in SCENARIO_KINDS and not self.forced_legs:
            raise ValueError("forced_legs: must name at least one leg in 1..6")
        if self.kind in ROBUSTNESS_KINDS:
            if self.forced_legs or self.cut_legs:
                raise ValueError(f"forced_legs: a {self.kind} scenario replays no leg and cuts none "
                                 "(forced_legs: [], cut_legs: [])")
            if getattr(self, _BLOCKS[self.kind]) is None:
                raise ValueError(f"{_BLOCKS[self.kind]}: a {self.kind} scenario needs its '{_BLOCKS[self.kind]}' block")
            for block, field in (("damage", "t_damage"), ("noise", "t_start")):
                onset = getattr(getattr(self, block), field, None) if getattr(self, block) else None
                if onset is not None and onset >= self.duration:
                    raise ValueError(f"{block}.{field}: must be before the end of the run (duration {self.duration:g}), "
                                     f"got {onset:g}")
        elif any(getattr(self, block) is not None for block in _BLOCKS.values()):
            raise ValueError(f"a {self.kind} scenario takes none of the blocks {', '.join(_BLOCKS.values())}")
        if (self.kind == "period-change") == (self.period_factor == 1.0):
            raise ValueError("period_factor: a period-change scenario changes the period (a factor in "
                             f"[0.5, 1) or (1, 2]), the other kinds keep 1, got {self.period_factor:g}")
        return self


# --------------------------------------------------------------------------- robot (protocol §1, 5)
