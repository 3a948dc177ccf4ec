"""A run: gait, architecture, robot, network and training together, and the checks that join them."""

from __future__ import annotations

import json

from cpgctl.config.base import (
    MAX_DURATION,
    ConfigError,
    _Model,
)
from cpgctl.config.gait import ArchitectureConfig, GaitConfig
from cpgctl.config.network import AdaptationConfig, NetworkConfig, TrainingConfig
from cpgctl.config.robot import RobotConfig
from cpgctl.config.scenario import ScenarioConfig
from pydantic import (
    model_validator,
)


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
