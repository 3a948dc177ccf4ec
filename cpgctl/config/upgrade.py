"""The layout version of run configs and logs, and the one place that reads an earlier layout as this one.

Every run config (``config.yaml`` of a run folder, the JSON ``config`` attribute of a log) carries
``schema_version``, and so does every log (an HDF5 attribute). Layouts:

* ``0.1`` (cpgctl 0.1.0, which wrote no ``schema_version``): the eq. (4)-(6) modulation fields
  (``MODULATION_FIELDS``) inside ``robot``; the shipped robot configs that changed only them
  (``phantomx-femur-peak``, ...) named robot and calibration together.
* ``0.2`` (cpgctl 0.2.0): the modulation is a part of its own, ``modulation``
  (``configs/modulation/<name>.yaml``, ``--modulation``); every field is written, none is left out
  at its default.

:func:`upgrade_run` maps a 0.1 run onto 0.2; nothing else in cpgctl knows the 0.1 layout.
"""

from __future__ import annotations

import sys

from cpgctl.config.base import ConfigError
from cpgctl.config.modulation import MODULATION_FIELDS

SCHEMA_VERSION = "0.2"
"""The layout this cpgctl writes."""
READABLE = ("0.1", SCHEMA_VERSION)
"""The layouts it reads (0.1 through :func:`upgrade_run`)."""

ROBOT_ALIASES = {
    "phantomx-femur-peak": ("phantomx", "femur-peak"),
    "phantomx-coxa-stance": ("phantomx", "coxa-stance"),
    "phantomx-coxa-stance-ends-middle-sweep": ("phantomx", "coxa-stance-ends-middle-sweep"),
}
"""Shipped 0.1 robot config name -> (robot, modulation) of 0.2; ``--robot OLD`` still works in 0.2, with a
deprecation line, and goes in 0.3."""


def version_of(value) -> str:
    """The layout version of a stored ``schema_version`` (None, absent: 0.1, which wrote none)."""
    return "0.1" if value is None else str(value)


def check_version(value, where: str) -> str:
    """The version, or ConfigError (one line naming ``where`` and the version) for one this cpgctl cannot read."""
    version = version_of(value)
    if version not in READABLE:
        raise ConfigError(f"{where}: schema version {version}, written by a newer cpgctl; this one reads "
                          f"{' and '.join(READABLE)} (upgrade cpgctl)")
    return version


_SAID: set[str] = set()


def deprecated(line: str) -> None:
    """One line on stderr, once per process, for a name or layout that goes in the next release."""
    if line not in _SAID:
        _SAID.add(line)
        sys.stderr.write(f"cpgctl: deprecated: {line}\n")


def alias(robot: str) -> tuple[str, str] | None:
    """(robot, modulation) that a 0.1 robot config name stands for, or None."""
    return ROBOT_ALIASES.get(str(robot))


def upgrade_run(data: dict, version: str | None = None) -> dict:
    """A run mapping of layout ``version`` (a log's config, a run file; parts as names or mappings) in the
    0.2 layout, ``schema_version`` set. 0.1: a robot alias name becomes robot and modulation; the
    modulation fields of a robot mapping move to the ``modulation`` part, which takes the robot's name (the
    alias's for a 0.1 shipped name)."""
    version = check_version(version if version is not None else data.get("schema_version"), "run config")
    data = {k: v for k, v in data.items() if k != "schema_version"}
    if version == "0.1":
        robot = data.get("robot")
        if isinstance(robot, str) and alias(robot) and "modulation" not in data:
            data["robot"], data["modulation"] = alias(robot)
        elif isinstance(robot, dict) and any(k in robot for k in MODULATION_FIELDS):
            if "modulation" in data:
                raise ConfigError("robot: holds modulation fields (0.1 layout) and the run names a modulation too; "
                                  "move them into the modulation part")
            name = str(robot.get("name", "phantomx"))
            robot_name, modulation_name = alias(name) or (name, name)
            data["robot"] = {k: v for k, v in robot.items() if k not in MODULATION_FIELDS} | (
                {"name": robot_name} if "name" in robot else {})
            data["modulation"] = {"name": modulation_name} | {k: v for k, v in robot.items() if k in MODULATION_FIELDS}
    return {"schema_version": SCHEMA_VERSION, **data}


def upgrade_path(path: str) -> str:
    """A dotted field path of the 0.1 layout (a sweep axis: ``robot.theta2``) as 0.2's (``modulation.theta2``)."""
    head, _, rest = path.partition(".")
    if head == "robot" and rest.split(".")[0] in MODULATION_FIELDS:
        return f"modulation.{rest}"
    return path
