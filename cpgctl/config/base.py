"""What every config model shares: the constants of the protocol, the one-line ConfigError, the strict base
model and the validated field types."""

from __future__ import annotations

import importlib.resources
import re
from pathlib import Path
from typing import Annotated

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
)

LEGS = (1, 2, 3, 4, 5, 6)
SENSOR_KINDS = ("touch", "desc", "back")
PAPER_SCENARIOS = ("phase-shift", "sensory-cut")  # protocol §7: reproduce and Fig. 8 run these
SCENARIO_KINDS = (*PAPER_SCENARIOS, "period-change")  # the front legs replay the reference (period-change: cpgctl.neuro.adaptation)
ROBUSTNESS_KINDS = ("rough-terrain", "slope", "leg-damage", "sensor-noise", "payload")
"""Scenario kinds beyond the paper (docs: guide/robustness.md): a changed world, body or sensing."""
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


class CpgctlError(Exception):
    """Every mistake a user can make (a bad config, a missing run folder, an impossible value, a result that is
    already there): the message is the one line the command line prints after ``error:``. The base of
    ConfigError, LogError (with RunExists, FolderBusy, DiskFull) and SweepError; exported as ``cpgctl.CpgctlError``."""


class ConfigError(CpgctlError, ValueError):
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


def joint_names() -> list[str]:
    """Joint order everywhere (protocol §1): coxa(1..6), femur(1..6)."""
    return [f"{kind}({k})" for kind in JOINT_KINDS for k in LEGS]


def sensor_names() -> list[str]:
    """Sensor order everywhere (protocol §1): touch(1..6), desc(1..6), back(1..6)."""
    return [f"{kind}({k})" for kind in SENSOR_KINDS for k in LEGS]
