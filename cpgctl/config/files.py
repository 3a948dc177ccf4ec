"""Config files: shipped names and paths, strict YAML reading, validation to one line, and the run loader."""

from __future__ import annotations

import re
import sys
from collections.abc import Hashable
from pathlib import Path

import yaml
from cpgctl.config.base import _NAME, ConfigError, _config_root, _Model
from cpgctl.config.modulation import MODULATION_FIELDS
from cpgctl.config.run import KINDS, RunConfig
from cpgctl.config.upgrade import alias, deprecated, upgrade_run
from pydantic import (
    ValidationError,
)


def shipped(kind: str) -> list[str]:
    """Names of the shipped configs of one kind."""
    return sorted(p.stem for p in (_config_root() / kind).glob("*.yaml"))


RENAMED = {("network", "threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3"): "recommended"}
"""Old shipped names (kind, name) -> their new name, accepted until the next release, with one line on stderr."""
_warned: set[tuple[str, str]] = set()


def _renamed(kind: str, text: str) -> str:
    """The current shipped name of ``text``, saying once per process on stderr when ``text`` is an old one."""
    new = RENAMED.get((kind, text))
    if new is None:
        return text
    if (kind, text) not in _warned:
        _warned.add((kind, text))
        print(f"cpgctl: {kind} '{text}' is now called '{new}'; the old name will be removed in the next release",
              file=sys.stderr)
    return new


def resolve_path(kind: str, name_or_path: str | Path) -> Path:
    """A shipped name or a path to a YAML file, as a path; ConfigError if neither exists. An old shipped name
    (``RENAMED``) gives the renamed file."""
    text = str(name_or_path)
    path = Path(text)
    has_shipped = (_config_root() / kind).is_dir()  # a run file is always a path
    if path.suffix in (".yaml", ".yml") or path.exists() or not has_shipped:
        if not path.is_file():
            what = "not a regular file" if path.exists() else "no such file"
            allowed = f"a {kind} is a shipped name or a YAML file" if has_shipped else f"a {kind} file is YAML"
            raise ConfigError(f"{path}: {what} ({allowed})")
        return path
    text = _renamed(kind, text)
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
    moved = [k for k in data if k in MODULATION_FIELDS] if kind == "robot" else []
    if moved:
        raise ConfigError(f"{source}: {moved[0]}: a field of the modulation since 0.2, not of the robot; move it "
                          f"to a modulation config (configs/modulation/, --modulation)")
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


RUN_DEFAULTS = {"gait": "tripod", "architecture": "proposed", "robot": "phantomx", "modulation": "phantomx",
                "network": "paper", "training": "paper"}
"""The shipped parts a run takes when neither an option nor the run file names one."""


def _option(loc: list[str], options: dict) -> str | None:
    """The command-line option (``--duration``) that set the field at ``loc``, if one did."""
    if len(loc) >= 2 and loc[0] == "training" and loc[1] in options:
        return "--" + loc[1].replace("_", "-")
    return None


def read_run_file(config: str | Path) -> tuple[Path, dict[str, str | dict]]:
    """A run file (a shipped name of ``configs/run/`` or a path) as (its path, the parts it names or inlines);
    a file of an earlier layout (``config.yaml`` of a 0.1 run folder) read through ``upgrade_run``; each inline
    part validated, ConfigError (one line: the file, the key) for anything else."""
    path = resolve_path("run", config)
    data = read_yaml(path)
    unknown = set(data) - set(RUN_DEFAULTS) - {"schema_version"}
    if unknown:
        raise ConfigError(f"{path}: {sorted(map(str, unknown))[0]}: unknown key (allowed: schema_version, "
                          f"{', '.join(RUN_DEFAULTS)})")
    try:
        data = upgrade_run(data)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    del data["schema_version"]
    for key, value in data.items():
        if isinstance(value, dict):
            validate(key, value, f"{path} [{key}]")
        elif not isinstance(value, str):
            raise ConfigError(f"{path}: {key}: must be a shipped name, a YAML file or a mapping, got {value!r}")
    return path, data


def load_run(
    gait: str | Path | None = None,
    architecture: str | Path | None = None,
    robot: str | Path | None = None,
    network: str | Path | None = None,
    training: str | Path | None = None,
    config: str | Path | None = None,
    modulation: str | Path | None = None,
    **training_overrides,
) -> RunConfig:
    """Resolve a run: each part by name or path; a run file (``config``) may name or inline any part.

    Precedence: an argument that is not None (a command-line option) beats the run file, which beats
    RUN_DEFAULTS. ``training_overrides`` (seed, duration, log_every) replace training values when
    not None, whatever the run file says. A run file of an earlier layout (``config.yaml`` of a 0.1 run
    folder) is read through ``upgrade_run``; a 0.1 robot name (``ROBOT_ALIASES``) stands for its robot and
    modulation, with one deprecation line.
    """
    given = {"gait": gait, "architecture": architecture, "robot": robot, "modulation": modulation,
             "network": network, "training": training}
    parts: dict[str, object] = dict(RUN_DEFAULTS)
    source, data = "run config", {}
    if config is not None:
        path, data = read_run_file(config)
        source = str(path)
        parts.update(data)
    from_file = {k for k in parts if config is not None and k in data and given[k] is None}
    parts.update({k: v for k, v in given.items() if v is not None})
    pair = alias(parts["robot"]) if isinstance(parts["robot"], str) else None
    if pair is not None:
        deprecated(f"robot '{parts['robot']}' is robot '{pair[0]}' with modulation '{pair[1]}' since 0.2 "
                   f"(--robot {pair[0]} --modulation {pair[1]}); the old name goes in 0.3")
        parts["robot"] = pair[0]
        if modulation is None and (robot is not None or data.get("modulation") is None):
            parts["modulation"] = pair[1]
    resolved = {}
    for key, value in parts.items():
        try:
            resolved[key] = value if isinstance(value, dict) else load(key, value).model_dump()
        except ConfigError as err:  # a part the run file names: the line names the file too
            raise ConfigError(f"{source}: {key}: {err}" if key in from_file else str(err)) from None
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
