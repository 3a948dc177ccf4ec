"""Parameter studies on Dask distributed: ``cpgctl sweep run SWEEP.yaml`` (issue 11).

A sweep file names a base run (``gait``, ``architecture``, ``robot``, ``modulation``, ``network``,
``training``, each a shipped name, a path or an inline mapping, as a run file does; or ``run``: a run file
whose parts the sweep file's own beat), the ``scenarios`` evaluated
after each training, ``axes`` (a config field by its dotted path, or a whole part by name, mapped
to the list of its values), an optional ``zip`` of axes that vary together, and ``seeds`` (a list,
a count N for 0..N-1, or ``{start, stop}`` with stop excluded). The points are the Cartesian
product of the axes (a zip group counts as one axis) and the seeds.

Layout of the sweep folder ``DIR``::

    DIR/sweep.yaml                  the sweep file as given
    DIR/runs/<gait>-<arch>-seed<N>-<hash>/   one training (the hash is of its resolved run config),
        train.h5, reference.h5, <scenario>.h5  shared by every point that differs only in scenario.*
        scenarios/<scenario>.yaml   the resolved config of each scenario run there
        sweep-times.json            wall time and host of each log made by the sweep
    DIR/results.parquet, DIR/results.csv   one row per point and scenario (columns: docs/guide/sweeps.md, "The table")

The work runs as Dask tasks: one per training and one per point, the points of one training chained
so that they never write into one folder at once. Each task skips a log that is already complete
(or deterministically diverged) and redoes an interrupted one, and returns its rows through Dask,
so the table is complete even when the workers do not share ``DIR`` with the client.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import logging
import math
import os
import re
import socket
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable

import pandas as pd
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from cpgctl.config import (
    ConfigError, CpgctlError, RunConfig, ScenarioConfig, load, read_run_file, read_yaml, resolve_path, validate,
)
from cpgctl.config.base import MAX_SEED, Name
from cpgctl.config.upgrade import alias, deprecated, upgrade_path
from cpgctl.engine.stop import FolderGone, Stop, Stopped, ignoring_interrupt, writable  # noqa: F401
from cpgctl.store.runfolder import study_root
from cpgctl.store.table import write_table

PARTS = ("gait", "architecture", "robot", "modulation", "network", "training")
RESERVED_LOGS = ("train", "reference")
MAX_POINTS = 100_000
"""The most points a sweep file may make (a larger product of axes and seeds is refused before it is built)."""
STOP_GRACE = 60.0
"""Seconds the client waits after Ctrl-C for running tasks to close their logs as interrupted."""


class SweepError(CpgctlError, RuntimeError):
    """A sweep that cannot run (e.g. no scheduler at the address); one line for the user."""


# --------------------------------------------------------------------------- the sweep file
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Seed = Annotated[int, Field(ge=0, le=MAX_SEED)]


class SeedRange(_Strict):
    start: Seed = 0
    stop: Annotated[int, Field(ge=1, le=MAX_SEED + 1)]

    @model_validator(mode="after")
    def _nonempty(self):
        if self.stop <= self.start:
            raise ValueError(f"stop ({self.stop}) must be above start ({self.start}); stop is excluded")
        return self


class SweepFile(_Strict):
    """What a sweep file may hold (validated before any point is made)."""

    name: Name | None = None
    """The sweep's name (default: the file's stem): the default folder is results/sweep/<name>."""
    run: str | None = None
    """A run file (``configs/run/`` name or path) as the base; a part the sweep file names beats it."""
    gait: str | dict = "tripod"
    architecture: str | dict = "proposed"
    robot: str | dict = "phantomx"
    modulation: str | dict = "phantomx"
    network: str | dict = "paper"
    training: str | dict = "paper"
    scenarios: Annotated[list[str], Field(min_length=1)] = ["phase-shift", "sensory-cut"]
    axes: dict[str, Annotated[list[Any], Field(min_length=1)]] = {}
    zip: list[Annotated[list[str], Field(min_length=2)]] = []
    seeds: list[Seed] | Annotated[int, Field(ge=1, le=MAX_POINTS)] | SeedRange = [0]

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, v):
        """One message per way of giving the seeds (pydantic's union would report the first form tried)."""
        forms = f"distinct seeds 0..{MAX_SEED} (a list), a count N 1..{MAX_POINTS} (seeds 0..N-1) or {{start, stop}}"
        if isinstance(v, dict):
            try:
                return SeedRange.model_validate(v)
            except ValidationError as err:
                first = err.errors()[0]
                loc = ".".join(map(str, first["loc"]))
                msg = "unknown key" if first["type"] == "extra_forbidden" else first["msg"].removeprefix("Value error, ")
                raise ValueError(f"{loc + ': ' if loc else ''}{msg}") from None
        seeds = v if isinstance(v, list) else [v] if isinstance(v, int) and not isinstance(v, bool) else None
        if seeds is None or not seeds or any(isinstance(s, bool) or not isinstance(s, int) for s in seeds):
            raise ValueError(f"must be {forms}, got {v!r:.60}")
        if isinstance(v, int) and not 1 <= v <= MAX_POINTS:
            raise ValueError(f"a count must be 1..{MAX_POINTS}, got {v}")
        if isinstance(v, list) and (len(set(v)) != len(v) or not all(0 <= s <= MAX_SEED for s in v)):
            raise ValueError(f"must be {forms}, got {v!r:.60}")
        return v

    def seed_list(self) -> list[int] | range:
        if isinstance(self.seeds, int):
            return range(self.seeds)
        if isinstance(self.seeds, SeedRange):
            return range(self.seeds.start, self.seeds.stop)
        return list(self.seeds)


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its axis values, the training it needs and the scenarios to run on it."""

    index: int
    values: dict[str, Any]
    """Axis path -> value as written in the sweep file (lists and mappings as JSON text), and 'seed'."""
    run: RunConfig
    folder: str
    """Name of the training's run folder under DIR/runs/."""
    scenarios: tuple[tuple[str, ScenarioConfig], ...]
    """(name in the sweep file, resolved scenario config named after its overrides)."""

    def describe(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.values.items())


@dataclass(frozen=True)
class Sweep:
    source: Path
    name: str
    points: tuple[Point, ...]


def _plain(value: Any) -> Any:
    """An axis value as a table cell: scalars as they are, lists and mappings as JSON text."""
    return value if value is None or isinstance(value, (bool, int, float, str)) else json.dumps(value, sort_keys=True)


def _part(kind: str, value: Any, where: str) -> dict:
    """A whole config part (shipped name, path or inline mapping) as a JSON-ready mapping."""
    if isinstance(value, dict):
        return validate(kind, value, where).model_dump(mode="json")
    if not isinstance(value, str):
        raise ConfigError(f"{where}: must be a shipped {kind} name, a YAML path or a mapping, got {value!r}")
    try:
        return load(kind, value).model_dump(mode="json")
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None


def _upgraded(data: dict, source: Path) -> dict:
    """A sweep file of the 0.1 layout read as 0.2 (one deprecation line): a 0.1 robot name (``phantomx-femur-peak``)
    as its robot and modulation, an axis ``robot.<modulation field>`` as ``modulation.<field>``."""
    data = dict(data)
    pair = alias(data["robot"]) if isinstance(data.get("robot"), str) else None
    if pair is not None and "modulation" not in data:
        deprecated(f"{source}: robot '{data['robot']}' is robot '{pair[0]}' with modulation '{pair[1]}' since 0.2; "
                   f"the old name goes in 0.3")
        data["robot"], data["modulation"] = pair
    axes, zips = data.get("axes"), data.get("zip")
    if isinstance(axes, dict) and any(upgrade_path(str(a)) != a for a in axes):
        moved = [a for a in axes if upgrade_path(str(a)) != a]
        deprecated(f"{source}: axes {', '.join(moved)}: the modulation's fields are modulation.<field> since 0.2 "
                   f"({upgrade_path(moved[0])}); the old path goes in 0.3")
        data["axes"] = {upgrade_path(str(a)): v for a, v in axes.items()}
        if isinstance(zips, list):
            data["zip"] = [[upgrade_path(str(a)) for a in g] if isinstance(g, list) else g for g in zips]
    return data


def _check_path(path: str, base: dict, source: Path) -> None:
    """An axis path must name a config part or an existing field of one, or scenario.<field>."""
    where = f"{source}: axes.{path}"
    head, _, rest = path.partition(".")
    if path in ("seed", "seeds", "training.seed"):
        raise ConfigError(f"{where}: give the seeds as the top-level 'seeds' (a list, a count or {{start, stop}})")
    if head == "scenario":
        fields = [f for f in ScenarioConfig.model_fields if f not in ("name", "kind")]
        if rest not in fields:
            raise ConfigError(f"{where}: unknown scenario field (allowed: {', '.join(fields)}; "
                              f"the scenarios themselves are the top-level 'scenarios')")
        return
    if head not in PARTS:
        raise ConfigError(f"{where}: unknown config path (allowed: {', '.join(PARTS)}, their fields by dotted "
                          f"path, scenario.<field>)")
    node, walked = base[head], head
    for key in rest.split(".") if rest else []:
        if node is None:  # an optional sub-config left out (None): its fields are validated with each point
            return
        if not isinstance(node, dict) or key not in node:
            known = f" ({walked} has: {', '.join(map(str, node))})" if isinstance(node, dict) else ""
            raise ConfigError(f"{where}: unknown field{known}")
        node, walked = node[key], f"{walked}.{key}"


def _set(data: dict, path: str, value: Any) -> None:
    *heads, last = path.split(".")
    for key in heads:
        if data[key] is None:  # an optional sub-config left out: the axis gives it its first field
            data[key] = {}
        data = data[key]
    data[last] = value


def _culprit(loc: str, values: dict[str, Any]) -> str:
    """The axis most likely responsible for a validation error at ``loc`` (or the point), as a prefix."""
    for path, value in values.items():
        if path != "seed" and (loc == path or loc.startswith(path + ".") or path.startswith(loc + ".")):
            return f"axes.{path} = {json.dumps(value)}: "
    return "point " + ", ".join(f"{k}={v}" for k, v in values.items()) + ": " if values else ""


def _validate(model: type[BaseModel], data: dict, source: Path, values: dict[str, Any], prefix: str = ""):
    try:
        return model.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        loc = ".".join([prefix, *map(str, first["loc"])] if prefix else map(str, first["loc"]))
        msg = "unknown key" if first["type"] == "extra_forbidden" else first["msg"].removeprefix("Value error, ")
        raise ConfigError(f"{source}: {_culprit(loc, values)}{loc or '(top level)'}: {msg}") from None


_SAFE = re.compile(r"[^A-Za-z0-9._-]+")
_LOG_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


def _token(value: Any) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ".".join(_token(v) for v in value)
    return _SAFE.sub("_", str(value)).strip("_") or "x"


def scenario_log_name(base: str, overrides: dict[str, Any]) -> str:
    """The log name of a scenario with ``scenario.*`` overrides: ``phase-shift-delta0.279`` (safe for a
    file name; a digest replaces an over-long one)."""
    if not overrides:
        return base
    name = base + "".join(f"-{key}{_token(value)}" for key, value in overrides.items())
    if len(name) > 100:
        name = f"{base}-{hashlib.sha256(name.encode()).hexdigest()[:10]}"
    return name


def run_folder_name(run: RunConfig) -> str:
    digest = hashlib.sha256(run.to_json().encode()).hexdigest()[:10]
    return f"{_token(run.gait.name)}-{_token(run.architecture.name)}-seed{run.training.seed}-{digest}"


def _base_parts(spec: SweepFile, source: Path) -> dict[str, tuple[Any, str]]:
    """Each part of the base run as (value, where it was given): the sweep file's own, else its run file's
    (``run``), else the sweep file's default."""
    run_path, run_parts = (None, {}) if spec.run is None else _run_file(spec.run, source)
    parts = {}
    for part in PARTS:
        if part not in spec.model_fields_set and part in run_parts:
            parts[part] = (run_parts[part], f"{run_path} [{part}]")
        else:
            parts[part] = (getattr(spec, part), f"{source} [{part}]")
    return parts


def _run_file(name: str, source: Path) -> tuple[Path, dict]:
    try:
        return read_run_file(name)
    except ConfigError as err:
        raise ConfigError(f"{source}: run: {err}") from None


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file (a shipped name or a path) and every one of its points.

    ConfigError (one line: the file, the field, what is allowed) for an unknown key or axis path, a
    bad value, a zip of unequal lengths, or a scenario log name that would clash."""
    source = resolve_path("sweep", path)
    data = _upgraded(read_yaml(source), source)
    spec = _validate(SweepFile, data, source, {})
    base = {part: _part(part, value, where) for part, (value, where) in _base_parts(spec, source).items()}
    for axis in spec.axes:
        _check_path(axis, base, source)
    scenario_bases = []
    for i, name in enumerate(spec.scenarios):
        where = f"{source}: scenarios[{i}]"
        sc = ScenarioConfig.model_validate(_part("scenario", name, where))
        if sc.name in RESERVED_LOGS or not _LOG_NAME.fullmatch(sc.name):
            raise ConfigError(f"{where}: scenario name '{sc.name}' cannot name a log "
                              f"(letters, digits, '.', '-', '_'; not {' or '.join(RESERVED_LOGS)})")
        if sc.name in [b.name for _, b in scenario_bases]:
            raise ConfigError(f"{where}: a second scenario named '{sc.name}' (its log would replace the first's)")
        scenario_bases.append((name, sc))
    dims = _dimensions(spec, source)
    seeds = spec.seed_list()
    count = math.prod(len(d) for d in dims) * len(seeds)
    if count > MAX_POINTS:
        raise ConfigError(f"{source}: axes and seeds make {count} points, more than {MAX_POINTS} (split the sweep)")
    points = []
    for combo in itertools.product(*dims, [[("seed", s)] for s in seeds]):
        values = dict(kv for group in combo for kv in group)
        points.append(_point(len(points), values, base, scenario_bases, source))
    return Sweep(source, spec.name or source.stem, tuple(points))


def _dimensions(spec: SweepFile, source: Path) -> list[list[list[tuple[str, Any]]]]:
    """The axes as product dimensions: each a list of choices, each choice a list of (axis, value)."""
    zipped: dict[str, list[str]] = {}
    for i, group in enumerate(spec.zip):
        for axis in group:
            if axis not in spec.axes:
                raise ConfigError(f"{source}: zip[{i}]: '{axis}' is not one of the axes ({', '.join(spec.axes)})")
            if axis in zipped:
                raise ConfigError(f"{source}: zip[{i}]: '{axis}' is in more than one zip group")
            zipped[axis] = group
        lengths = {axis: len(spec.axes[axis]) for axis in group}
        if len(set(lengths.values())) > 1:
            raise ConfigError(f"{source}: zip[{i}]: axes that vary together need as many values each, got "
                              + ", ".join(f"{a}: {n}" for a, n in lengths.items()))
    dims, done = [], set()
    for axis, values in spec.axes.items():
        if axis in done:
            continue
        group = zipped.get(axis, [axis])
        done.update(group)
        dims.append([[(a, spec.axes[a][i]) for a in group] for i in range(len(values))])
    return dims


def _point(index: int, values: dict[str, Any], base: dict, scenario_bases: list, source: Path) -> Point:
    run = json.loads(json.dumps(base))
    overrides: dict[str, Any] = {}
    for path in sorted((p for p in values if p != "seed"), key=lambda p: p.count(".")):  # whole parts first
        value = values[path]
        head, _, rest = path.partition(".")
        if head == "scenario":
            overrides[rest] = value
        elif not rest:
            run[head] = _part(head, value, f"{source}: axes.{path} = {json.dumps(value)}")
        else:
            _set(run, path, value)
    run["training"]["seed"] = values["seed"]
    run_cfg = _validate(RunConfig, run, source, values)
    scenarios = []
    for name, sc in scenario_bases:
        log = scenario_log_name(sc.name, overrides)
        scenario = _validate(ScenarioConfig, {**sc.model_dump(mode="json"), **overrides, "name": log}, source,
                             {f"scenario.{k}": v for k, v in overrides.items()} | {"seed": values["seed"]},
                             prefix="scenario")
        scenarios.append((name, scenario))
    return Point(index, {k: _plain(v) for k, v in values.items()}, run_cfg, run_folder_name(run_cfg),
                 tuple(scenarios))


# --------------------------------------------------------------------------- tasks (run on the workers)
def _attrs(path: Path) -> dict:
    from cpgctl.store.runfolder import read_attrs

    return read_attrs(path)


def _summary(path: Path) -> dict | None:
    """A log's summary as the JSON mapping of its ``summary`` attribute (the log schema, README), None if absent."""
    text = _attrs(path).get("summary")
    return json.loads(text) if text else None


def _times(folder: Path) -> dict:
    path = folder / "sweep-times.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _record_time(folder: Path, log: str, wall: float) -> None:
    from cpgctl.store.runfolder import write_text

    times = {**_times(folder), log: {"wall_time": wall, "host": socket.gethostname()}}
    write_text(folder / "sweep-times.json", json.dumps(times, indent=1))


def _reason(err: BaseException) -> str:
    text = " ".join(str(err).split()) or type(err).__name__
    return text if isinstance(err, (ConfigError, RuntimeError, ValueError, OSError)) else f"{type(err).__name__}: {text}"


def _train_reason(status: str, steps: int) -> str | None:
    return None if status == "complete" else f"training {status} after {steps} steps"


def train_task(run_json: str, folder: str, stop: str | None, log: str = "full", force: bool = False,
               physics: str = "mujoco", root: str | None = None) -> dict:
    """Train one run unless its log is kept (complete, or diverged: deterministic, with this config); never
    raises. Returns {status, reason, summary, wall_time, host}; status 'failed' with the error's message for
    an exception, 'interrupted' when the study was stopped."""
    return train_batch_task([(run_json, folder)], stop, log, force, physics, root)[0]


WARP_BATCH = 1024
"""Trainings of one robot model that a worker runs as one Warp batch (``--physics warp``)."""


def train_batch_task(runs: list[tuple[str, str]], stop: str | None, log: str = "full",
                     force: bool = False, physics: str = "mujoco", root: str | None = None) -> list[dict]:
    """Train the runs (run config JSON, folder; one robot) whose logs are not kept (all with ``force``) as one
    batch; if the batch cannot be made or fails, one by one, so that each failure is its own. Never raises;
    one ``train_task`` result per run, in order (the batch's wall time shared by its members). A log kept from
    the other ``physics`` is made again; on a deleted or read-only study folder (``root``, default the sweep's:
    ``_root``) nothing is made again."""
    root = Path(root) if root is not None else _root(runs[0][1])
    with study_root(root):  # no run folder made again under a deleted study folder
        return _train_batch(runs, stop, log, force, physics, root)


def _train_batch(runs: list[tuple[str, str]], stop: str | None, log: str, force: bool, physics: str,
                 root: Path) -> list[dict]:
    from cpgctl.engine.train import train_many
    from cpgctl.robot.physics import kind_of
    from cpgctl.store.runfolder import TRAIN

    check = Stop(stop, root=root)
    if not writable(root):  # nothing made again under a deleted folder
        return [dict(status="failed", reason=f"training: {gone(root)}", summary=None, wall_time=0.0,
                     host=socket.gethostname(), kept=False) for _ in runs]
    results: list[dict | None] = [None] * len(runs)
    todo = []
    for i, (run_json, folder) in enumerate(runs):
        try:
            path = None if force else kept_log(Path(folder), TRAIN)
            attrs = _attrs(path) if path is not None else {}
        except Exception:  # noqa: BLE001 - an unreadable log is trained again
            path, attrs = None, {}
        if path is not None and attrs.get("config") == run_json and kind_of(attrs.get("physics")) == physics:
            kept = _times(Path(folder)).get("train", {})
            results[i] = dict(status=attrs["status"], reason=_train_reason(attrs["status"], int(attrs.get("steps", 0))),
                              summary=_summary(path), wall_time=kept.get("wall_time"), host=kept.get("host"), kept=True)
        else:
            todo.append(i)

    def train(keys: list[int]) -> None:
        start = time.perf_counter()
        check.check()
        made = train_many([(RunConfig.from_json(runs[k][0]), Path(runs[k][1])) for k in keys], force=True, log=log,
                          batch=len(keys), nthread=1, stop=check, physics=physics)
        wall = time.perf_counter() - start
        for k, result in zip(keys, made):
            _record_time(Path(runs[k][1]), "train", wall)
            results[k] = dict(status=result.status, reason=_train_reason(result.status, result.steps),
                              summary=_summary(result.path), wall_time=wall, host=socket.gethostname(), kept=False)

    for keys in ([todo] if len(todo) > 1 else []) + [[k] for k in todo]:
        if all(results[k] is not None for k in keys):
            continue
        start = time.perf_counter()
        try:
            train(keys)
        except Stopped:
            for k in keys:
                results[k] = dict(status="interrupted", reason="study stopped", summary=None,
                                  wall_time=time.perf_counter() - start, host=socket.gethostname(), kept=False)
        except Exception as err:  # noqa: BLE001 - a failing run is a row of the table, not the end of the study
            if len(keys) > 1:
                continue  # each run is tried alone next, which names its own failure
            results[keys[0]] = dict(status="failed", reason=f"training: {_reason(err)}", summary=None,
                                    wall_time=time.perf_counter() - start, host=socket.gethostname(), kept=False)
    return results


def gone(folder: Path) -> str:
    return f"{folder}: deleted or made read-only under the running sweep"


def _pick(rows: list[dict], i: int) -> dict:
    """Row ``i`` of a ``train_batch_task`` (a task of its own: what a folder's points wait on)."""
    return rows[i]


def _root(folder: str | Path) -> Path:
    """The sweep folder DIR of a run folder DIR/runs/<name> (reproduce: OUT of OUT/<kind>/<name>)."""
    return Path(folder).parent.parent


def kept_log(folder: Path, name: str) -> Path | None:
    """The log ``name`` of a run folder (complete, or kept beside it as diverged) if it is complete or
    diverged (deterministic, so kept), else None (missing, interrupted, failed: to be made again)."""
    from cpgctl.store.log import read_status
    from cpgctl.store.runfolder import find_log

    path = find_log(folder, name)
    return path if path is not None and read_status(path) in ("complete", "diverged") else None


def _scenario_done(folder: Path, scenario: ScenarioConfig, train_created: str, fingerprint: Callable[[], str],
                   physics: str = "mujoco") -> dict | None:
    """The summary of a kept scenario log made from this training with this config on this physics, or None: a
    complete one, or a diverged one (a robot that fell: deterministic, a result) while what made it is unchanged,
    its reference ``fingerprint()`` (run, start, model, versions, code: cpgctl.engine.reference) the same now."""
    from cpgctl.robot.physics import kind_of

    path = kept_log(folder, scenario.name)
    attrs = _attrs(path) if path is not None else {}
    same = (attrs.get("scenario") == json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
            and attrs.get("train_created") == train_created and attrs.get("summary")
            and kind_of(attrs.get("physics")) == physics)
    if same and attrs.get("status") != "complete":
        same = attrs.get("reference_fingerprint") == fingerprint()
    return json.loads(attrs["summary"]) if same else None


def point_task(scenarios: list[dict], folder: str, trained: dict, stop: str | None, log: str = "full",
               force: bool = False, physics: str = "mujoco", root: str | None = None) -> dict:
    """Evaluate one point's scenarios on its trained run folder; never raises.

    The scenarios whose logs are not kept run as one batch (``evaluate_many``: one loop, their
    physics stepped together, each log bit-identical to the scenario run alone); if the batch
    cannot be made or fails, they run one by one so that each failure is attributed to its
    scenario. Returns {"train": trained, "scenarios": [one result mapping per scenario]}."""
    root = Path(root) if root is not None else _root(folder)
    with study_root(root):  # no run folder made again under a deleted study folder
        return _evaluate_point(scenarios, folder, trained, stop, log, force, physics, root)


def _evaluate_point(scenarios: list[dict], folder: str, trained: dict, stop: str | None, log: str, force: bool,
                    physics: str, root: Path) -> dict:
    from cpgctl.engine.evaluate import reference_fingerprint
    from cpgctl.store.runfolder import TRAIN, log_path

    check = Stop(stop, root=root)
    fingerprint = _once(lambda: reference_fingerprint(Path(folder)))
    configs = [ScenarioConfig.model_validate(item) for item in scenarios]
    rows = [dict(status=trained["status"], reason=trained["reason"], summary=None, wall_time=0.0,
                 host=socket.gethostname()) for _ in configs]
    if trained["status"] != "complete":
        return {"train": trained, "scenarios": rows}
    if not writable(root):
        for row in rows:
            row.update(status="failed", reason=gone(root))
        return {"train": trained, "scenarios": rows}
    pending = []
    for sc, row in zip(configs, rows):
        try:
            kept = None if force else _scenario_done(
                Path(folder), sc, str(_attrs(log_path(folder, TRAIN)).get("created", "")), fingerprint, physics)
        except Exception as err:
            row.update(status="failed", reason=f"{sc.name}: {_reason(err)}")
            continue
        if kept is None:
            pending.append((sc, row))
        else:
            times = _times(Path(folder)).get(sc.name, {})
            row.update(status=kept["status"], summary=kept, wall_time=times.get("wall_time"), host=times.get("host"),
                       reason=_scenario_reason(sc, kept), kept=True)
    if len(pending) > 1:
        try:
            _evaluate_rows(pending, folder, check, log, physics)
            pending = []
        except Stopped:
            for sc, row in pending:
                row.update(status="interrupted", reason="sweep stopped")
            pending = []
        except Exception:  # noqa: BLE001 - each scenario is tried alone below, which names its own failure
            pass
    for sc, row in pending:
        try:
            _evaluate_rows([(sc, row)], folder, check, log, physics)
        except Stopped:
            row.update(status="interrupted", reason="sweep stopped")
        except Exception as err:  # noqa: BLE001 - recorded as the scenario's reason
            row.update(status="failed", reason=f"{sc.name}: {_reason(err)}")
    return {"train": trained, "scenarios": rows}


def folder_task(points: list[list[dict]], folder: str, trained: dict, stop: str | None, log: str = "full",
                force: bool = False, physics: str = "mujoco", root: str | None = None) -> list[dict]:
    """Every point of one run folder (one training) in one task: their scenarios, each once, as one
    batch (``point_task``); returns one ``point_task`` result per point, in order; never raises."""
    unique = {item["name"]: item for scenarios in points for item in scenarios}
    done = point_task(list(unique.values()), folder, trained, stop, log, force, physics, root)
    row = dict(zip(unique, done["scenarios"]))
    return [{"train": trained, "scenarios": [dict(row[item["name"]]) for item in scenarios]} for scenarios in points]


def _scenario_reason(sc: ScenarioConfig, summary: dict) -> str | None:
    status = summary.get("status", "complete")
    return None if status == "complete" else f"{sc.name} {status} after {summary.get('duration', float('nan')):.4g} s"


def _once(make: Callable[[], Any]) -> Callable[[], Any]:
    """``make``, called at most once (its value kept)."""
    kept = []
    return lambda: kept[0] if kept else kept.append(make()) or kept[0]


def _evaluate_rows(items: list[tuple[ScenarioConfig, dict]], folder: str, check: Stop, log: str,
                   physics: str = "mujoco") -> None:
    """Run the scenarios of ``items`` on ``folder`` as one batch and fill their rows (status, summary,
    wall time: the batch's, shared by its members)."""
    from cpgctl.engine.evaluate import evaluate_many
    from cpgctl.store.runfolder import write_text

    check.check()
    start = time.perf_counter()
    specs = []
    for sc, _ in items:
        spec = Path(folder) / "scenarios" / f"{sc.name}.yaml"
        spec.parent.mkdir(exist_ok=True)
        write_text(spec, yaml.safe_dump(sc.model_dump(mode="json"), sort_keys=False))
        specs.append(sc)
    results = evaluate_many(Path(folder), specs, force=True, log=log, nthread=1, stop=check, physics=physics)
    wall = time.perf_counter() - start
    for (sc, row), result in zip(items, results):
        summary = _summary(result.path)
        row.update(status=result.status, summary=summary, wall_time=wall, reason=_scenario_reason(sc, summary))
        _record_time(Path(folder), sc.name, wall)


# --------------------------------------------------------------------------- the table
def _flat(summary: dict | None, skip: tuple[str, ...] = ()) -> dict:
    """A summary as table cells: lists become one column per element (``contact_phases_1`` ... ``_6``)."""
    cells = {}
    for key, value in (summary or {}).items():
        if key in skip:
            continue
        if isinstance(value, list):
            cells.update({f"{key}_{i}": v for i, v in enumerate(value, 1)})
        else:
            cells[key] = value
    return cells


METRICS = ("final_error", "recovery_time", "peak_error", "pre_shift_error")
"""Scenario summary fields kept in the table (NaN where the scenario did not complete)."""


def point_rows(point: Point, result: dict | None = None, failure: str | None = None,
               status: str = "failed") -> list[dict]:
    """The table rows of one point, one per scenario, from its task's result or from a failure."""
    trained = result["train"] if result else {}
    results = result["scenarios"] if result else [{}] * len(point.scenarios)
    rows = []
    for (name, sc), got in zip(point.scenarios, results):
        summary = got.get("summary") or {}
        rows.append({
            "point": point.index, "run": f"runs/{point.folder}", **point.values,
            "gait": point.run.gait.name, "architecture": point.run.architecture.name,
            "scenario": name, "scenario_kind": sc.kind, "scenario_log": sc.name,
            "status": got.get("status", status), "reason": got.get("reason", failure),
            **{c: summary.get(c, float("nan")) for c in METRICS},
            **{f"robustness_{k}": v for k, v in (summary.get("robustness") or {}).items()},  # cpgctl.engine.robustness
            "delta": sc.delta, "t_shift": sc.t_shift, "scenario_duration": sc.duration,
            "recovery_threshold": sc.recovery_threshold,
            "train_status": trained.get("status", status),
            **_flat(trained.get("summary"), skip=("duration",)),
            "wall_time": got.get("wall_time"), "host": got.get("host"),
            "train_wall_time": trained.get("wall_time"), "train_host": trained.get("host"),
        })
    return rows


# --------------------------------------------------------------------------- the client
def connect(scheduler: str | None, workers: int | None):
    """A Dask client: on ``scheduler`` (tcp://HOST:PORT), or on a new local cluster of ``workers``
    single-threaded worker processes (default: one per core). Returns (client, cluster or None)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as err:
            raise SweepError(f"--scheduler {scheduler}: cannot connect ({' '.join(str(err).split())})") from None
    # the workers ignore the terminal's Ctrl-C: the client stops them through the study's stop
    # (cpgctl.engine.stop), so that each closes its log as interrupted instead of dying mid-write
    with ignoring_interrupt():
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR,
                               scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})  # its HTTP routes: any free port
    return Client(cluster), cluster


@contextlib.contextmanager
def study_client(scheduler: str | None, workers: int | None):
    """:func:`connect` as a context: the client, closed at the end with the local cluster it started."""
    client, cluster = connect(scheduler, workers)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def new_stop() -> str:
    """The name of a new study's stop (a Dask event that its tasks look at: cpgctl.engine.stop.Stop)."""
    return f"cpgctl-stop-{uuid.uuid4().hex}"


def stop_study(client, stop: str, pending: list) -> None:
    """After Ctrl-C on the client: request the study's stop, so that every running task closes its logs as
    interrupted (a queued one stops at once), and wait up to :data:`STOP_GRACE` s for ``pending``."""
    from distributed import wait

    Stop(stop).set(client)
    wait(pending, timeout=STOP_GRACE)


def point_counts(table: pd.DataFrame) -> dict[str, int]:
    """How many points ended with each status (a point's status: its first row that did not complete)."""
    if table.empty:
        return {}
    worst = table.assign(_ok=table["status"] == "complete").sort_values(["point", "_ok"], kind="stable")
    return worst.drop_duplicates("point")["status"].value_counts().to_dict()


def check_folder(sweep: Sweep, out: Path, force: bool) -> None:
    """Refuse to replace the table of another sweep in ``out`` unless ``force`` (its runs are reused)."""
    copy = Path(out) / "sweep.yaml"
    if copy.is_file() and not force:
        try:
            same = yaml.safe_load(copy.read_text()) == read_yaml(sweep.source)
        except yaml.YAMLError:
            same = False
        if not same:
            raise SweepError(f"{out}: holds the table of another sweep ({copy} differs from {sweep.source}); "
                             f"use another --out, or --force to replace the table (its run folders are reused)")


def run_sweep(sweep: Sweep, out: Path, *, scheduler: str | None = None, workers: int | None = None,
              force: bool = False, log: str = "summary", progress: bool = True,
              say: Callable[[str], None] | None = None, physics: str = "mujoco") -> pd.DataFrame:
    """Run every point of ``sweep`` into ``out`` on Dask; write the tables as points finish; return the table.
    ``log``: the log level of the trainings and scenarios made (schema.LEVELS; logs kept are reused as they are).
    ``physics`` (``physics.KINDS``): on ``warp`` the trainings that share a robot config (one model) run as one
    Warp batch per task (at most WARP_BATCH), each folder's points waiting on its row; a log kept from the other
    physics is made again.

    KeyboardInterrupt: the running tasks are told to stop (their logs close as interrupted), the
    table is written with the points not done as 'interrupted', and KeyboardInterrupt is raised again.
    SweepError (one line) for a folder deleted or made read-only under the sweep, or a scheduler lost: the
    running tasks stop (within ``engine.stop.POLL`` s of their next look), the queued ones are dropped.
    FolderBusy (one line) while another sweep runs into ``out``."""
    from cpgctl.store.runfolder import FolderLock

    out = Path(out).resolve()
    check_folder(sweep, out, force)
    with FolderLock(out):  # one sweep at a time in a folder: a second is refused (FolderBusy, one line)
        return _run_sweep(sweep, out, scheduler=scheduler, workers=workers, log=log, progress=progress, say=say,
                          physics=physics)


def _run_sweep(sweep: Sweep, out: Path, *, scheduler: str | None, workers: int | None, log: str, progress: bool,
               say: Callable[[str], None] | None, physics: str = "mujoco") -> pd.DataFrame:
    from tqdm import tqdm

    say = say or (lambda line: tqdm.write(line, file=sys.stderr))
    with study_client(scheduler, workers) as client:
        return _sweep_on(client, sweep, out, scheduler=scheduler, log=log, progress=progress, say=say,
                         physics=physics)


def _sweep_on(client, sweep: Sweep, out: Path, *, scheduler: str | None, log: str, progress: bool,
              say: Callable[[str], None], physics: str) -> pd.DataFrame:
    from distributed import as_completed
    from tqdm import tqdm

    from cpgctl.store.runfolder import write_text

    where = scheduler or f"a local cluster of {len(client.scheduler_info()['workers'])} worker processes"
    say(f"sweep {sweep.name}: {len(sweep.points)} points, {len({p.folder for p in sweep.points})} trainings, "
        f"into {out}, on {where}")
    logging.getLogger("distributed.client").setLevel(logging.CRITICAL)  # what goes wrong is in the table
    stop = new_stop()
    rows: dict[int, list[dict]] = {}
    futures: dict = {}
    bar = tqdm(total=len(sweep.points), desc=f"sweep {sweep.name}", unit="point", file=sys.stderr, mininterval=1.0,
               disable=not progress)
    try:
        runs = out / "runs"
        runs.mkdir(parents=True, exist_ok=True)
        write_text(out / "sweep.yaml", sweep.source.read_text())
        if scheduler is not None and not client.scheduler_info().get("workers"):
            say(f"sweep: no workers on {scheduler} yet; the points wait for one (dask worker {scheduler})")
        trains, groups = {}, {}
        for p in sweep.points:
            if p.folder not in trains and physics != "warp":
                trains[p.folder] = client.submit(train_task, p.run.to_json(), str(runs / p.folder), stop, log,
                                                 physics=physics, key=f"train-{p.folder}-{stop[-8:]}", pure=False)
            groups.setdefault(p.folder, []).append(p)
        if physics == "warp":  # one Warp batch per robot model: a task per batch, a row of it per folder
            models: dict[str, list] = {}
            for name, group in groups.items():
                models.setdefault(group[0].run.robot.model_dump_json(), []).append((name, group[0].run))
            for k, (model, items) in enumerate(models.items()):
                for j in range(0, len(items), WARP_BATCH):
                    chunk = items[j:j + WARP_BATCH]
                    fut = client.submit(train_batch_task, [(r.to_json(), str(runs / name)) for name, r in chunk],
                                        stop, log, physics=physics, key=f"train-warp-{k}-{j}-{stop[-8:]}", pure=False)
                    for i, (name, _) in enumerate(chunk):
                        trains[name] = client.submit(_pick, fut, i, key=f"train-{name}-{stop[-8:]}", pure=False)
        for name, group in groups.items():  # the points of one training: one task, their scenarios one batch
            payload = [[sc.model_dump(mode="json") for _, sc in p.scenarios] for p in group]
            fut = client.submit(folder_task, payload, str(runs / name), trains[name], stop, log, physics=physics,
                                key=f"points-{name}-{stop[-8:]}", pure=False)
            futures[fut] = group
        written, trained = 0.0, 0
        for fut in as_completed([*trains.values(), *futures]):
            _check_run(out, fut, scheduler)
            if fut not in futures:  # a training: shown beside the points, which wait for their scenarios
                trained += 1
                bar.set_postfix_str(f"{trained}/{len(trains)} trainings done")
                continue
            for p, point_rows_ in zip(futures[fut], _collect(futures[fut], fut)):
                rows[p.index] = point_rows_
                bad = [r for r in point_rows_ if r["status"] != "complete"]
                if bad:
                    say(f"point {p.index} ({p.describe()}): {bad[0]['status']}: {bad[0]['reason']}")
                bar.update(1)
            if time.monotonic() - written > 2.0:
                _write(rows, out)
                written = time.monotonic()
        return _write(rows, out)
    except SweepError:  # the folder gone, the scheduler lost: the running tasks stop, the queued ones are dropped
        if client.status == "running":  # else no scheduler to tell: its workers stop on their own (engine.stop)
            Stop(stop).set(client)
            client.cancel([*trains.values(), *futures])
        if writable(out):
            for p in sweep.points:
                rows.setdefault(p.index, point_rows(p, None, "sweep stopped before this point ran", "interrupted"))
            _write(rows, out)
        raise
    except KeyboardInterrupt:
        say("sweep: stopping; running points close their logs as interrupted")
        pending = [f for f, group in futures.items() if any(p.index not in rows for p in group)]
        stop_study(client, stop, pending)
        for fut in pending:
            group = futures[fut]
            done = _collect(group, fut) if fut.status == "finished" else \
                [point_rows(p, None, "sweep stopped before this point ran", "interrupted") for p in group]
            for p, point_rows_ in zip(group, done):
                rows[p.index] = point_rows_
        client.cancel(pending)
        if writable(out):
            write_table([r for rs in rows.values() for r in rs], out)
        raise
    finally:
        bar.close()


def _write(rows: dict[int, list[dict]], out: Path) -> pd.DataFrame:
    """The table of the points done; SweepError (one line) when the folder went away under the sweep."""
    try:
        return write_table([r for rs in rows.values() for r in rs], out)
    except OSError:
        raise SweepError(f"{gone(out)}; stopped (the table was not written)") from None


def _check_run(out: Path, fut, scheduler: str | None) -> None:
    """SweepError (one line) once the sweep folder is gone or read-only, or the scheduler is lost (Dask then
    cancels every future: only this sweep's stop cancels them otherwise, after this loop)."""
    if not writable(out):
        raise SweepError(f"{gone(out)}; stopped (the table was not written)")
    if fut.cancelled():
        where = f"--scheduler {scheduler}" if scheduler else "the local cluster"
        raise SweepError(f"{where}: the scheduler was lost mid-sweep; the table holds the points done "
                         f"(run the same command again to resume)")


def _collect(points: list[Point], fut) -> list[list[dict]]:
    """A finished future of a folder's points as their rows; an error (a worker lost, cpgctl missing on a
    worker) is a failure, a future cancelled by Dask (the client lost its scheduler) an interruption."""
    if fut.cancelled():
        return [point_rows(p, None, "cancelled by Dask (the scheduler was lost?)", "interrupted") for p in points]
    try:
        return [point_rows(p, result) for p, result in zip(points, fut.result())]
    except Exception as err:  # noqa: BLE001 - recorded as the points' reason
        return [point_rows(p, None, _reason(err)) for p in points]
