"""Validated configuration: one pydantic model per concept, one YAML folder per concept.

A config is referred to either by a shipped name (``tripod``), found in
``configs/<kind>/<name>.yaml``, or by a path to a YAML file. Every model rejects unknown keys and
out-of-range values; :func:`load` turns a validation failure into :class:`ConfigError`, whose
message is one line naming the file, the field and what is allowed.

Every number is finite and inside a stated range, booleans are not numbers (``strict``), every
``name`` is an identifier (it becomes part of a file or folder name), a YAML file is UTF-8 with
no duplicate key. The shipped configs are the package data of ``cpgctl.configs`` (the top-level
``configs/`` folder, see pyproject.toml).
"""

from __future__ import annotations

import importlib.resources
import json
import re
from collections.abc import Hashable
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import (
    AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, field_validator, model_serializer,
    model_validator,
)

LEGS = (1, 2, 3, 4, 5, 6)
SENSOR_KINDS = ("touch", "desc", "back")
PAPER_SCENARIOS = ("phase-shift", "sensory-cut")  # protocol §7: reproduce and Fig. 8 run these
SCENARIO_KINDS = (*PAPER_SCENARIOS, "period-change")  # the front legs replay the reference (period-change: cpgctl.neuro.adaptation)
ROBUSTNESS_KINDS = ("rough-terrain", "slope", "leg-damage", "sensor-noise", "payload")
"""Scenario kinds beyond the paper (README, Robustness scenarios): a changed world, body or sensing."""
ALL_SCENARIO_KINDS = SCENARIO_KINDS + ROBUSTNESS_KINDS
ARCHITECTURES = ("self-sense", "circ-sense", "proposed")  # the shipped ones, in the paper's order (Fig. 7, 8 a-c)
JOINT_KINDS = ("coxa", "femur")


def architecture_order(names) -> list[str]:
    """Architecture names in the paper's order (``ARCHITECTURES``), any others after them alphabetically."""
    names = set(names)
    return [a for a in ARCHITECTURES if a in names] + sorted(names - set(ARCHITECTURES))

RESERVED_NAMES = ("train", "reference")
"""Logs of a run folder that are not scenarios (train.h5, reference.h5): no scenario may be named so."""
MAX_DURATION = 1e5
"""Longest training or scenario, seconds (10^7 network steps at dt = 0.01)."""
MAX_SEED = 2**32 - 1


class ConfigError(ValueError):
    """A config that cannot be used; the message is one line for the user."""


def _config_root() -> Path:
    try:
        return Path(str(importlib.resources.files("cpgctl.configs")))
    except ModuleNotFoundError:  # an editable install made before cpgctl.configs existed
        raise ConfigError("the shipped configs (package cpgctl.configs) are not installed; run scripts/setup.sh again") from None


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,127}")


def _identifier(v: str) -> str:
    if not _NAME.fullmatch(v) or ".." in v:
        raise ValueError("must be a name of at most 128 letters, digits, '_', '.', '-', starting with a letter "
                         f"or digit, without '..' (it names files), got '{v}'")
    return v


def _num(x: float) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def between(lo: float, hi: float, *, above: bool = False, kind: type = float):
    """A finite number in [lo, hi], or (lo, hi] when ``above``; the message names both bounds.

    Floats accept ints; neither accepts a boolean or a string (the models are strict).
    """

    def check(v):
        if not (v > lo if above else v >= lo) or v > hi:
            raise ValueError(f"must be {'>' if above else '>='} {_num(lo)} and <= {_num(hi)}, got {_num(v)}")
        return v

    return Annotated[kind, AfterValidator(check)]


Name = Annotated[str, AfterValidator(_identifier)]
Fraction = Annotated[float, Field(ge=0, lt=1)]
Leg = between(1, 6, kind=int)


def _leg_key(v):
    """JSON (the log's config attribute) writes mapping keys as strings: '1' is leg 1 there."""
    return int(v) if isinstance(v, str) and v.isdigit() else v


LegKey = Annotated[Leg, BeforeValidator(_leg_key)]


def _duration(v: float) -> float:
    if not 0 < v <= MAX_DURATION:
        raise ValueError(f"must be between one gait period and {MAX_DURATION:g} s, got {v:g}")
    return v


Duration = Annotated[float, AfterValidator(_duration)]


# --------------------------------------------------------------------------- network (Sec. V-A)
class MatsuokaConfig(_Model):
    """Matsuoka oscillator parameters, eq. (7)-(10)."""

    tau: between(1e-3, 100) = 0.5
    gamma: between(1e-3, 100) = 0.25
    alpha: between(0, 100) = 2.5
    beta: between(0, 100) = 2.5
    lambda1: between(-100, 100) = 0.5
    lambda2: between(0, 100) = 0.05


class EtaConfig(_Model):
    """Learning-rate schedule eta(t) of eq. (1): constant, or eta0 / (1 + t / tau) (decaying)."""

    kind: Literal["constant", "decaying"] = "constant"
    eta0: between(0, 100, above=True) = 1.0
    tau: between(0, MAX_DURATION, above=True) = 100.0


class LayerCouplingConfig(_Model):
    """The input term h(c - lambda1) lambda2 of eq. (10) for one CPG layer; a field left out (None)
    takes the shared ``matsuoka`` value, so the default is the paper's shared set (beyond the paper)."""

    lambda1: between(-100, 100) | None = None
    lambda2: between(0, 100) | None = None


class AdaptationConfig(_Model):
    """Frequency adaptation (beyond the paper; cpgctl.neuro.adaptation, eq. A1-A4): one omega per run shared by
    its 30 CPGs, dy/dt = omega f(y, c). Off by default: the paper's fixed CPGs."""

    enabled: bool = False
    omega0: between(0.1, 10, above=True) | None = None
    """omega at the start of training (an evaluation starts from the trained one); None: the gait's,
    tuned_period / gait.period (the paper's ratio of free to gait period at every period)."""
    tuned_period: between(0.1, 100) = 2.23
    """The gait period the CPG parameters are tuned for (Sec. V-B: 2.23 s; there omega0 = 1)."""
    omega_min: between(0.1, 10, above=True) = 0.5
    omega_max: between(0.1, 10, above=True) = 2.0
    """omega is clipped to [omega_min, omega_max]; the log counts the clipped steps."""
    hebbian_gain: between(0, 100) = 0.0
    """eps_H of the Hebbian term (A2), per unit of input and phase response."""
    detector_gain: between(0, 10) = 0.1
    """K_d of the frequency detector (A4) while the weights learn (drive: the target pulses), 1/s."""
    follow_gain: between(0, 10) = 0.3
    """K_d when the weights are frozen (evaluation; drive: the inputs of ``layers``), 1/s; 0 freezes omega."""
    detector_tau: between(0.05, 1000) = 4.0
    """tau_d (s): low-pass of the detector (A3) and of its rate (A4)."""
    detector_weights: Literal["phasor", "drive"] = "phasor"
    """(A4) weights each CPG's rate by |z_j|^2 (phasor), or by its drive's power (drive: the low-pass then
    does not hide a large error, -20 % is reached in 40 s, but the phase is no longer held at -10 %; README)."""
    dead_band: between(0, 1) = 0.004
    """Hz: a detected frequency error below this moves omega by nothing while the weights learn (CPGs
    entrained to the targets show none: omega stays at its start, tuned_period / T)."""
    follow_dead_band: between(0, 1) = 0.0
    """Hz: the dead band when the weights are frozen."""
    warmup: between(0, MAX_DURATION) = 20.0
    """Seconds after a start (training or evaluation) in which the detector's filters settle and omega stays."""
    layers: Literal["motor", "sensory", "all"] = "sensory"
    """The CPGs whose inputs and phases drive omega (the detector's training pulses are the motor joints')."""

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """detector_weights only where it is not the default: the dumps (logs, sweep hashes) as before it."""
        data = handler(self)
        if data.get("detector_weights") == "phasor":
            del data["detector_weights"]
        return data

    @model_validator(mode="after")
    def _bounds(self):
        if self.omega_min >= self.omega_max:
            raise ValueError(f"omega_min ({self.omega_min:g}) must be below omega_max ({self.omega_max:g})")
        if self.omega0 is not None and not self.omega_min <= self.omega0 <= self.omega_max:
            raise ValueError(f"omega0 ({self.omega0:g}) must lie in [omega_min, omega_max] = "
                             f"[{self.omega_min:g}, {self.omega_max:g}]")
        return self

    def start(self, period: float) -> float:
        """omega at the start of a training of a gait of ``period`` s."""
        return self.tuned_period / period if self.omega0 is None else self.omega0


class NetworkConfig(_Model):
    matsuoka: MatsuokaConfig = MatsuokaConfig()
    sensory_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 18 sensory CPGs (input x_i) where they differ from ``matsuoka``."""
    motor_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 12 motor CPGs (input c_j) where they differ from ``matsuoka``."""
    activation_threshold: between(0, 0.99) = 0.0
    """theta: c_j = sum_i W[i, j] h(a^sens_{i,j} - theta) / (1 - theta) (eq. 2 with the threshold of
    eq. 10 applied to each sensory activation before the sum, rescaled so that a full peak still gives
    1); 0 is the paper's eq. (2). Beyond the paper."""
    eps_sensory: between(0, 1000, above=True) = 12.0
    eps_motor: between(0, 1000, above=True) = 4.0
    dt: between(1e-4, 0.05) = 0.01
    init_state_scale: between(0, 10) = 0.1
    init_weight_scale: between(0, 10) = 0.3
    eta: EtaConfig = EtaConfig()
    adaptation: AdaptationConfig = AdaptationConfig()
    """Frequency adaptation (beyond the paper), off by default."""

    @model_validator(mode="after")
    def _euler_stable(self):
        fastest = min(self.matsuoka.tau, self.matsuoka.gamma)
        if fastest < self.dt:
            raise ValueError(f"matsuoka.tau and matsuoka.gamma must be at least dt ({self.dt:g} s) for the "
                             f"explicit Euler step, got {fastest:g}")
        top = self.adaptation.omega_max if self.adaptation.enabled else 1.0
        if fastest < top * self.dt:
            raise ValueError(f"adaptation.omega_max: omega_max x dt ({top:g} x {self.dt:g} s) must not exceed "
                             f"matsuoka.tau and matsuoka.gamma ({fastest:g} s) for the explicit Euler step")
        return self


class TrainingConfig(_Model):
    duration: Duration = 400.0
    seed: between(0, MAX_SEED, kind=int) = 0
    log_every: between(1, 100_000, kind=int) = 10


# --------------------------------------------------------------------------- gait (protocol §2)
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
    so its peak activation (the overlap) stays lower (docs/gait-study.md §5)."""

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

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """period_factor only where it is not 1, omega only where frozen, the robustness blocks only where
        given: the dumps (log attributes, the sweep's reuse check) of the paper's kinds stay as they were."""
        data = handler(self)
        if data.get("period_factor") == 1.0:
            del data["period_factor"]
        if data.get("omega") == "free":
            del data["omega"]
        for block in _BLOCKS.values():
            if data.get(block, 0) is None:
                del data[block]
        return data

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
class PerJoint(_Model):
    coxa: between(-1000, 1000)
    femur: between(-1000, 1000)


class RobotConfig(_Model):
    """The MuJoCo hexapod and the calibration of the phase control modulation (eq. 4-6)."""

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
    p_rest: PerJoint = PerJoint(coxa=0.0, femur=20.0)
    """Resting position of eq. (6) in degrees: the standing pose (femur down), protocol §5 / 9."""
    gain: PerJoint = PerJoint(coxa=0.8, femur=1.5)
    """G: p advances by G * nu degrees per network step."""
    sigma_e: PerJoint = PerJoint(coxa=1.5, femur=3.0)
    sigma_f: PerJoint = PerJoint(coxa=-1.5, femur=-3.0)
    theta1: between(0, 10) = 1 / 150
    theta2: between(0, 10) = 0.03
    """The paper's 0.008 is recalibrated for the MuJoCo model (configs/robot/phantomx.yaml)."""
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
    caterpillar design doubles its middle legs' sweep (docs/gait-study.md §7)."""
    coxa_rest: dict[LegKey, between(-180, 180)] = {}
    """The coxa's resting position p_rest of eq. (6) per leg, degrees ({leg: angle}, legs left out ``p_rest.coxa``;
    beyond the paper): where a leg's coxa relaxes to between its events (the standing pose at the start and the
    coxa's "back" sensor keep ``p_rest.coxa``); {} is the paper's one p_rest per joint."""
    flip_tilt: between(0, 180, above=True) = 80.0
    """A run diverges when the torso tilts more than this many degrees."""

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


# --------------------------------------------------------------------------- a run
class RunConfig(_Model):
    """Everything a training needs, fully resolved; stored as JSON in the log."""

    gait: GaitConfig
    architecture: ArchitectureConfig
    robot: RobotConfig = RobotConfig()
    network: NetworkConfig = NetworkConfig()
    training: TrainingConfig = TrainingConfig()

    @model_validator(mode="after")
    def _consistent(self):
        dt, period, duration = self.network.dt, self.gait.period, self.training.duration
        if period < 10 * dt - 1e-12:
            raise ValueError(f"gait.period: must be at least 10 network steps (10 dt = {10 * dt:g} s), got {period:g}")
        if abs(self.robot.timestep * self.robot.substeps - dt) > 1e-9:
            raise ValueError(f"robot.timestep x robot.substeps ({self.robot.timestep:g} s x {self.robot.substeps}) "
                             f"must equal network.dt ({dt:g} s)")
        if duration < period:
            raise ValueError(f"training.duration: must be between one gait period ({period:g} s) and "
                             f"{MAX_DURATION:g} s, got {duration:g}")
        ad = self.network.adaptation
        if ad.enabled and not ad.omega_min <= ad.start(period) <= ad.omega_max:
            raise ValueError(f"gait.period: frequency adaptation starts at omega = {ad.start(period):g} for "
                             f"{period:g} s, outside [omega_min, omega_max] = [{ad.omega_min:g}, {ad.omega_max:g}]: "
                             f"a period in [{ad.tuned_period / ad.omega_max:g}, {ad.tuned_period / ad.omega_min:g}] s "
                             f"can be learned (or set network.adaptation.omega0)")
        return self

    def to_json(self) -> str:
        data = self.model_dump(mode="json")
        if self.network.adaptation == AdaptationConfig():  # off by default: the JSON of runs before it
            del data["network"]["adaptation"]
        return json.dumps(data, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "RunConfig":
        return cls.model_validate(json.loads(text))


KINDS: dict[str, type[_Model]] = {
    "gait": GaitConfig,
    "architecture": ArchitectureConfig,
    "scenario": ScenarioConfig,
    "robot": RobotConfig,
    "network": NetworkConfig,
    "training": TrainingConfig,
    "run": RunConfig,
}


def joint_names() -> list[str]:
    """Joint order everywhere (protocol §1): coxa(1..6), femur(1..6)."""
    return [f"{kind}({k})" for kind in JOINT_KINDS for k in LEGS]


def sensor_names() -> list[str]:
    """Sensor order everywhere (protocol §1): touch(1..6), desc(1..6), back(1..6)."""
    return [f"{kind}({k})" for kind in SENSOR_KINDS for k in LEGS]


def shipped(kind: str) -> list[str]:
    """Names of the shipped configs of one kind."""
    return sorted(p.stem for p in (_config_root() / kind).glob("*.yaml"))


def resolve_path(kind: str, name_or_path: str | Path) -> Path:
    """A shipped name or a path to a YAML file, as a path; ConfigError if neither exists."""
    text = str(name_or_path)
    path = Path(text)
    has_shipped = (_config_root() / kind).is_dir()  # a run file is always a path
    if path.suffix in (".yaml", ".yml") or path.exists() or not has_shipped:
        if not path.is_file():
            what = "not a regular file" if path.exists() else "no such file"
            allowed = f"a {kind} is a shipped name or a YAML file" if has_shipped else f"a {kind} file is YAML"
            raise ConfigError(f"{path}: {what} ({allowed})")
        return path
    shipped_path = _config_root() / kind / f"{text}.yaml"
    if not _NAME.fullmatch(text) or not shipped_path.is_file():
        raise ConfigError(f"{kind} '{text}': not a file and not a shipped {kind} (one of: {', '.join(shipped(kind))})")
    return shipped_path


def _message(error: dict) -> str:
    msg = error["msg"].removeprefix("Value error, ")
    if error["type"] == "extra_forbidden":
        return "unknown key"
    value = error.get("input")
    if isinstance(value, (bool, int, float, str)) and "got" not in msg:
        shown = repr(value)
        msg += f" (got {shown if len(shown) <= 60 else shown[:57] + '...'})"
    return msg


def _field_message(err: ValidationError) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"])
    return f"{loc}: {_message(first)}" if loc else _message(first)


def validate(kind: str, data: dict, source: str) -> _Model:
    """Validate a mapping as a config of ``kind``; ConfigError names ``source`` and the field."""
    try:
        return KINDS[kind].model_validate(data)
    except ValidationError as err:
        raise ConfigError(f"{source}: {_field_message(err)}") from None


class _Loader(yaml.SafeLoader):
    """YAML that refuses a duplicate key and reads 1e-3 as a number (YAML 1.2), not as a string."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, Hashable):
                continue  # SafeLoader reports an unhashable key itself
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"), list("-+0123456789"))


def read_yaml(path: Path) -> dict:
    """A YAML file as a mapping; ConfigError (one line) for a file that is not UTF-8 YAML of a mapping."""
    try:
        text = path.read_bytes().decode("utf-8")
        data = yaml.load(text, Loader=_Loader)
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file (a config is UTF-8 YAML)") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        problem = getattr(err, "problem", None)
        detail = f": {' '.join(problem.split())}" if problem else ""
        raise ConfigError(f"{path}: not valid YAML{where}{detail}") from None
    except RecursionError:
        raise ConfigError(f"{path}: not valid YAML (nested too deeply)") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read ({err.strerror})") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a mapping of keys to values")
    return data


def load(kind: str, name_or_path: str | Path):
    """Load a config of ``kind`` ('gait', 'architecture', ...) by shipped name or YAML path."""
    path = resolve_path(kind, name_or_path)
    return validate(kind, read_yaml(path), str(path))


RUN_DEFAULTS = {"gait": "tripod", "architecture": "proposed", "robot": "phantomx", "network": "paper", "training": "paper"}
"""The shipped parts a run takes when neither an option nor the run file names one."""


def _option(loc: list[str], options: dict) -> str | None:
    """The command-line option (``--duration``) that set the field at ``loc``, if one did."""
    if len(loc) >= 2 and loc[0] == "training" and loc[1] in options:
        return "--" + loc[1].replace("_", "-")
    return None


def load_run(
    gait: str | Path | None = None,
    architecture: str | Path | None = None,
    robot: str | Path | None = None,
    network: str | Path | None = None,
    training: str | Path | None = None,
    config: str | Path | None = None,
    **training_overrides,
) -> RunConfig:
    """Resolve a run: each part by name or path; a run file (``config``) may name or inline any part.

    Precedence: an argument that is not None (a command-line option) beats the run file, which beats
    RUN_DEFAULTS. ``training_overrides`` (seed, duration, log_every) replace training values when
    not None, whatever the run file says.
    """
    given = {"gait": gait, "architecture": architecture, "robot": robot, "network": network, "training": training}
    parts: dict[str, object] = dict(RUN_DEFAULTS)
    source = "run config"
    if config is not None:
        path = resolve_path("run", config)
        source = str(path)
        data = read_yaml(path)
        unknown = set(data) - set(parts)
        if unknown:
            raise ConfigError(f"{path}: {sorted(map(str, unknown))[0]}: unknown key (allowed: {', '.join(parts)})")
        for key, value in data.items():
            if isinstance(value, dict):
                validate(key, value, f"{path} [{key}]")
            elif not isinstance(value, str):
                raise ConfigError(f"{path}: {key}: must be a shipped name, a YAML file or a mapping, got {value!r}")
            parts[key] = value
    parts.update({k: v for k, v in given.items() if v is not None})
    resolved = {}
    for key, value in parts.items():
        resolved[key] = value if isinstance(value, dict) else load(key, value).model_dump()
    overrides = {k: v for k, v in training_overrides.items() if v is not None}
    resolved["training"] = {**resolved["training"], **overrides}
    try:
        return RunConfig.model_validate(resolved)
    except ValidationError as err:
        first = err.errors()[0]
        loc = [str(p) for p in first["loc"]] or _message(first).split(":")[0].split(".")
        option = _option(loc, overrides)
        detail = _message(first).removeprefix(".".join(loc) + ": ") if option else _field_message(err)
        raise ConfigError(f"{option or source}: {detail}") from None


def check_scenario(scenario: ScenarioConfig, run: RunConfig) -> None:
    """What a scenario can only be checked against with the trained run: its duration and Delta
    against the gait period. ConfigError (one line) otherwise."""
    period = run.gait.period
    where = f"scenario '{scenario.name}'"
    if scenario.duration < period:
        raise ConfigError(f"{where}: duration: must be between one gait period ({period:g} s) and "
                          f"{MAX_DURATION:g} s, got {scenario.duration:g}")
    if scenario.delta >= period:
        raise ConfigError(f"{where}: delta: must be in [0, {period:g}) s, less than one gait period "
                          f"(a shift by a whole period is none), got {scenario.delta:g}")
