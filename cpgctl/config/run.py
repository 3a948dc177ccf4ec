"""A run: gait, architecture, robot, modulation, network and training together, and the checks that join them."""

from __future__ import annotations

import json
from typing import Literal

from cpgctl.config.base import (
    MAX_DURATION,
    ConfigError,
    _Model,
)
from cpgctl.config.gait import ArchitectureConfig, GaitConfig
from cpgctl.config.modulation import ModulationConfig
from cpgctl.config.network import NetworkConfig, TrainingConfig
from cpgctl.config.robot import RobotConfig
from cpgctl.config.scenario import ScenarioConfig
from cpgctl.config.upgrade import SCHEMA_VERSION, upgrade_run
from pydantic import (
    model_validator,
)


class RunConfig(_Model):
    """Everything a training needs, fully resolved; stored as JSON in the log, every field written and
    ``schema_version`` among them (a stored run of an earlier layout is read through ``cpgctl.config.upgrade``)."""

    schema_version: Literal[SCHEMA_VERSION] = SCHEMA_VERSION
    gait: GaitConfig
    architecture: ArchitectureConfig
    robot: RobotConfig = RobotConfig()
    modulation: ModulationConfig = ModulationConfig()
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
        return json.dumps(self.model_dump(mode="json"), sort_keys=True)

    def design(self) -> str:
        """The robot and its modulation by name together (:func:`design_name`)."""
        return design_name(self.robot.name, self.modulation.name)

    @classmethod
    def from_json(cls, text: str) -> "RunConfig":
        """The run of ``to_json``, or of a log of an earlier layout (``upgrade_run``)."""
        return cls.model_validate(upgrade_run(json.loads(text)))


def design_name(robot: str, modulation: str) -> str:
    """A robot and its modulation by name together: the robot's name where the modulation is its own calibration
    (of the same name: ``phantomx``), else ``<robot>-<modulation>`` (``phantomx-femur-peak``, as 0.1 named it)."""
    return robot if modulation == robot else f"{robot}-{modulation}"


KINDS: dict[str, type[_Model]] = {
    "gait": GaitConfig,
    "architecture": ArchitectureConfig,
    "scenario": ScenarioConfig,
    "robot": RobotConfig,
    "modulation": ModulationConfig,
    "network": NetworkConfig,
    "training": TrainingConfig,
    "run": RunConfig,
}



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
