"""Validated configuration: one pydantic model per concept, one YAML folder per concept, one module per
concept (``base``, ``network``, ``gait``, ``scenario``, ``robot``, ``modulation``, ``run``, ``files``; ``upgrade``
reads the layout of earlier releases); this package gives their public names.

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

from cpgctl.config.base import (  # noqa: F401
    LEGS,
    SENSOR_KINDS,
    PAPER_SCENARIOS,
    SCENARIO_KINDS,
    ROBUSTNESS_KINDS,
    ALL_SCENARIO_KINDS,
    ARCHITECTURES,
    JOINT_KINDS,
    architecture_order,
    RESERVED_NAMES,
    MAX_DURATION,
    MAX_SEED,
    CpgctlError,
    ConfigError,
    between,
    Name,
    Fraction,
    Leg,
    LegKey,
    Duration,
    joint_names,
    sensor_names,
)
from cpgctl.config.network import (  # noqa: F401
    MatsuokaConfig,
    EtaConfig,
    LayerCouplingConfig,
    AdaptationConfig,
    NetworkConfig,
    TrainingConfig,
)
from cpgctl.config.gait import (  # noqa: F401
    EventConfig,
    GaitConfig,
    ArchitectureConfig,
)
from cpgctl.config.scenario import (  # noqa: F401
    TerrainConfig,
    SlopeConfig,
    DamageConfig,
    NoiseConfig,
    PayloadConfig,
    ScenarioConfig,
)
from cpgctl.config.robot import (  # noqa: F401
    RobotConfig,
)
from cpgctl.config.modulation import (  # noqa: F401
    PerJoint,
    ModulationConfig,
    MODULATION_FIELDS,
)
from cpgctl.config.upgrade import (  # noqa: F401
    SCHEMA_VERSION,
    ROBOT_ALIASES,
    upgrade_run,
)
from cpgctl.config.run import (  # noqa: F401
    RunConfig,
    KINDS,
    design_name,
    check_scenario,
)
from cpgctl.config.files import (  # noqa: F401
    shipped,
    resolve_path,
    validate,
    read_yaml,
    load,
    RUN_DEFAULTS,
    load_run,
    read_run_file,
)

__all__ = [
    "LEGS",
    "SENSOR_KINDS",
    "PAPER_SCENARIOS",
    "SCENARIO_KINDS",
    "ROBUSTNESS_KINDS",
    "ALL_SCENARIO_KINDS",
    "ARCHITECTURES",
    "JOINT_KINDS",
    "architecture_order",
    "RESERVED_NAMES",
    "MAX_DURATION",
    "MAX_SEED",
    "CpgctlError",
    "ConfigError",
    "between",
    "Name",
    "Fraction",
    "Leg",
    "LegKey",
    "Duration",
    "joint_names",
    "sensor_names",
    "MatsuokaConfig",
    "EtaConfig",
    "LayerCouplingConfig",
    "AdaptationConfig",
    "NetworkConfig",
    "TrainingConfig",
    "EventConfig",
    "GaitConfig",
    "ArchitectureConfig",
    "TerrainConfig",
    "SlopeConfig",
    "DamageConfig",
    "NoiseConfig",
    "PayloadConfig",
    "ScenarioConfig",
    "PerJoint",
    "RobotConfig",
    "ModulationConfig",
    "MODULATION_FIELDS",
    "SCHEMA_VERSION",
    "ROBOT_ALIASES",
    "upgrade_run",
    "RunConfig",
    "KINDS",
    "design_name",
    "check_scenario",
    "shipped",
    "resolve_path",
    "validate",
    "read_yaml",
    "load",
    "RUN_DEFAULTS",
    "load_run",
    "read_run_file",
]
