"""Validated configuration: one pydantic model per concept, one YAML folder per concept.

A config is referred to either by a shipped name (``tripod``), found in
``configs/<kind>/<name>.yaml``, or by a path to a YAML file. Every model rejects unknown keys and
out-of-range values; :func:`load` turns a validation failure into :class:`ConfigError`, whose
message is one line naming the file, the field and what is allowed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

LEGS = (1, 2, 3, 4, 5, 6)
SENSOR_KINDS = ("touch", "desc", "back")
SCENARIO_KINDS = ("phase-shift", "sensory-cut")
JOINT_KINDS = ("coxa", "femur")


class ConfigError(ValueError):
    """A config that cannot be used; the message is one line for the user."""


def _config_root() -> Path:
    here = Path(__file__).resolve().parent
    for root in (here.parent / "configs", here / "configs"):
        if root.is_dir():
            return root
    raise ConfigError(f"no configs/ folder found beside {here}")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Positive = Annotated[float, Field(gt=0)]
Fraction = Annotated[float, Field(ge=0, lt=1)]


# --------------------------------------------------------------------------- network (Sec. V-A)
class MatsuokaConfig(_Model):
    """Matsuoka oscillator parameters, eq. (7)-(10)."""

    tau: Positive = 0.5
    gamma: Positive = 0.25
    alpha: Annotated[float, Field(ge=0)] = 2.5
    beta: Annotated[float, Field(ge=0)] = 2.5
    lambda1: float = 0.5
    lambda2: Annotated[float, Field(ge=0)] = 0.05


class EtaConfig(_Model):
    """Learning-rate schedule eta(t) of eq. (1): constant, or eta0 / (1 + t / tau) (decaying)."""

    kind: Literal["constant", "decaying"] = "constant"
    eta0: Positive = 1.0
    tau: Positive = 100.0


class LayerCouplingConfig(_Model):
    """The input term h(c - lambda1) lambda2 of eq. (10) for one CPG layer; a field left out (None)
    takes the shared ``matsuoka`` value, so the default is the paper's shared set (beyond the paper)."""

    lambda1: float | None = None
    lambda2: Annotated[float, Field(ge=0)] | None = None


class NetworkConfig(_Model):
    matsuoka: MatsuokaConfig = MatsuokaConfig()
    sensory_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 18 sensory CPGs (input x_i) where they differ from ``matsuoka``."""
    motor_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 12 motor CPGs (input c_j) where they differ from ``matsuoka``."""
    activation_threshold: Annotated[float, Field(ge=0, lt=1)] = 0.0
    """theta: c_j = sum_i W[i, j] h(a^sens_{i,j} - theta) / (1 - theta) (eq. 2 with the threshold of
    eq. 10 applied to each sensory activation before the sum, rescaled so that a full peak still gives
    1); 0 is the paper's eq. (2). Beyond the paper."""
    eps_sensory: Positive = 12.0
    eps_motor: Positive = 4.0
    dt: Annotated[float, Field(gt=0, le=0.05)] = 0.01
    init_state_scale: Annotated[float, Field(ge=0)] = 0.1
    init_weight_scale: Annotated[float, Field(ge=0)] = 0.3
    eta: EtaConfig = EtaConfig()


class TrainingConfig(_Model):
    duration: Annotated[float, Field(gt=0)] = 400.0
    seed: Annotated[int, Field(ge=0)] = 0
    log_every: Annotated[int, Field(ge=1)] = 10


# --------------------------------------------------------------------------- gait (SPEC 2)
class EventConfig(_Model):
    """One target event: d^e or d^f of one joint is 1 on [start, end) (fractions of the cycle, mod 1)."""

    joint: str
    direction: Literal["e", "f"]
    start: float
    end: float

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
    name: str
    period: Positive = 2.23
    swing_duration: Annotated[float, Field(gt=0, lt=1)]
    swing_start: dict[int, Fraction]
    events: list[EventConfig] = []
    """Overrides of the events derived from the swing windows (replace that joint/direction)."""

    @field_validator("swing_start")
    @classmethod
    def _all_legs(cls, v: dict[int, float]) -> dict[int, float]:
        if sorted(v) != list(LEGS):
            raise ValueError("must give a start fraction for each of legs 1..6")
        return v


# --------------------------------------------------------------------------- architecture (SPEC 3)
class ArchitectureConfig(_Model):
    """How sensory RBF activations reach motor CPG j: c_j = sum_i W[i, j] a^sens_{i,j}.

    ``routing: all`` is eq. (2), W = 1/M. ``routing: single`` relays one sensor per joint:
    coxa(k) takes ``coxa_sensor`` of leg source[k], femur(k) takes ``femur_sensor`` of leg source[k].
    """

    name: str
    routing: Literal["all", "single"]
    source: dict[int, int] = {k: k for k in LEGS}
    coxa_sensor: Literal["touch", "desc", "back"] = "back"
    femur_sensor: Literal["touch", "desc", "back"] = "touch"

    @field_validator("source")
    @classmethod
    def _source_legs(cls, v: dict[int, int]) -> dict[int, int]:
        if sorted(v) != list(LEGS) or not set(v.values()) <= set(LEGS):
            raise ValueError("must map each of legs 1..6 to a leg in 1..6")
        return v


# --------------------------------------------------------------------------- scenario (SPEC 7)
class ScenarioConfig(_Model):
    name: str
    kind: Literal["phase-shift", "sensory-cut"]
    duration: Annotated[float, Field(gt=0)] = 150.0
    t_shift: Annotated[float, Field(ge=0)] = 44.6
    delta: Annotated[float, Field(ge=0)] = 0.5575
    """Phase shift Delta in seconds (default T/4 of the 2.23 s cycle)."""
    forced_legs: list[int] = [1, 2]
    cut_legs: list[int] = []
    error_legs: list[int] = [3, 4, 5, 6]
    recovery_threshold: Positive = 5.0
    """Pose error (degrees) below which the controller counts as re-synchronised."""

    @field_validator("forced_legs", "cut_legs", "error_legs")
    @classmethod
    def _legs(cls, v: list[int]) -> list[int]:
        if not set(v) <= set(LEGS) or len(set(v)) != len(v):
            raise ValueError("must be distinct legs in 1..6")
        return v

    @model_validator(mode="after")
    def _shift_inside(self):
        if self.t_shift >= self.duration:
            raise ValueError(f"t_shift ({self.t_shift}) must be before the end of the run (duration {self.duration})")
        return self


# --------------------------------------------------------------------------- robot (SPEC 1, 5)
class PerJoint(_Model):
    coxa: float
    femur: float


class RobotConfig(_Model):
    """The MuJoCo hexapod and the calibration of the phase control modulation (eq. 4-6)."""

    name: str = "phantomx"
    mjcf: str = "phantomx.xml"
    timestep: Annotated[float, Field(gt=0, le=0.01)] = 0.002
    substeps: Annotated[int, Field(ge=1, le=100)] = 5
    integrator: Literal["Euler", "RK4", "implicit", "implicitfast"] = "implicitfast"
    servo_kp: Positive = 15.0
    servo_kv: Annotated[float, Field(ge=0)] = 0.3
    servo_force: Positive = 1.5
    tibia_stance: float = 70.0
    """Tibia angle held by its own servo, degrees (70: perpendicular to the femur)."""
    p_rest: PerJoint = PerJoint(coxa=0.0, femur=20.0)
    """Resting position of eq. (6) in degrees: the standing pose (femur down), SPEC 5 / 9."""
    gain: PerJoint = PerJoint(coxa=0.8, femur=1.5)
    """G: p advances by G * nu degrees per network step."""
    sigma_e: PerJoint = PerJoint(coxa=1.5, femur=3.0)
    sigma_f: PerJoint = PerJoint(coxa=-1.5, femur=-3.0)
    theta1: Annotated[float, Field(ge=0)] = 1 / 150
    theta2: Annotated[float, Field(ge=0)] = 0.03
    """The paper's 0.008 is recalibrated for the MuJoCo model (configs/robot/phantomx.yaml)."""
    flip_tilt: Annotated[float, Field(gt=0, le=180)] = 80.0
    """A run diverges when the torso tilts more than this many degrees."""

    @model_validator(mode="after")
    def _signs(self):
        if self.sigma_e.coxa <= 0 or self.sigma_e.femur <= 0:
            raise ValueError("sigma_e must be positive (extension), SPEC 1")
        if self.sigma_f.coxa >= 0 or self.sigma_f.femur >= 0:
            raise ValueError("sigma_f must be negative (flexion), SPEC 1")
        return self


# --------------------------------------------------------------------------- a run
class RunConfig(_Model):
    """Everything a training needs, fully resolved; stored as JSON in the log."""

    gait: GaitConfig
    architecture: ArchitectureConfig
    robot: RobotConfig = RobotConfig()
    network: NetworkConfig = NetworkConfig()
    training: TrainingConfig = TrainingConfig()

    def to_json(self) -> str:
        return json.dumps(self.model_dump(mode="json"), sort_keys=True)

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
    """Joint order everywhere (SPEC 1): coxa(1..6), femur(1..6)."""
    return [f"{kind}({k})" for kind in JOINT_KINDS for k in LEGS]


def sensor_names() -> list[str]:
    """Sensor order everywhere (SPEC 1): touch(1..6), desc(1..6), back(1..6)."""
    return [f"{kind}({k})" for kind in SENSOR_KINDS for k in LEGS]


def shipped(kind: str) -> list[str]:
    """Names of the shipped configs of one kind."""
    return sorted(p.stem for p in (_config_root() / kind).glob("*.yaml"))


def resolve_path(kind: str, name_or_path: str | Path) -> Path:
    """A shipped name or a path to a YAML file, as a path; ConfigError if neither exists."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise ConfigError(f"{path}: no such {kind} file")
        return path
    shipped_path = _config_root() / kind / f"{text}.yaml"
    if not shipped_path.is_file():
        raise ConfigError(f"{kind} '{text}': not a file and not a shipped {kind} (one of: {', '.join(shipped(kind))})")
    return shipped_path


def _field_message(err: ValidationError) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"]) or "(top level)"
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        msg = "unknown key"
    return f"{loc}: {msg}"


def validate(kind: str, data: dict, source: str) -> _Model:
    """Validate a mapping as a config of ``kind``; ConfigError names ``source`` and the field."""
    try:
        return KINDS[kind].model_validate(data)
    except ValidationError as err:
        raise ConfigError(f"{source}: {_field_message(err)}") from None


def read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        raise ConfigError(f"{path}: not valid YAML{where}") from None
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


def load_run(
    gait: str | Path = "tripod",
    architecture: str | Path = "proposed",
    robot: str | Path = "phantomx",
    network: str | Path = "paper",
    training: str | Path = "paper",
    config: str | Path | None = None,
    **training_overrides,
) -> RunConfig:
    """Resolve a run: each part by name or path; a run file (``config``) may name or inline any part.

    ``training_overrides`` (seed, duration, log_every) replace training values when not None.
    """
    parts: dict[str, object] = {
        "gait": gait, "architecture": architecture, "robot": robot, "network": network, "training": training,
    }
    if config is not None:
        path = resolve_path("run", config)
        data = read_yaml(path)
        unknown = set(data) - set(parts)
        if unknown:
            raise ConfigError(f"{path}: {sorted(unknown)[0]}: unknown key (allowed: {', '.join(parts)})")
        for key, value in data.items():
            if isinstance(value, dict):
                validate(key, value, f"{path} [{key}]")
            parts[key] = value
    resolved = {}
    for key, value in parts.items():
        resolved[key] = value if isinstance(value, dict) else load(key, value).model_dump()
    overrides = {k: v for k, v in training_overrides.items() if v is not None}
    resolved["training"] = {**resolved["training"], **overrides}
    return validate("run", resolved, "run config")
