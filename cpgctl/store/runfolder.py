"""The run folder, in one place: log names, folder naming, the one-writer lock, atomic writes, the
controller state in a log, attribute decoding, and the checks that a log is what its folder claims.

Layout of a run folder::

    config.yaml, robot.xml         the resolved run and the model (written once train.h5 is in place)
    train.h5                       a complete training log (only ever a complete one)
    reference.h5, <scenario>.h5    complete evaluation logs
    <name>.running.h5              the log being written (a dead writer's reads as interrupted)
    <name>.interrupted.h5          a run that stopped (Ctrl-C, SIGTERM, a killed writer found later)
    <name>.diverged.h5             a run whose state turned non-finite or whose robot flipped
    <name>.failed.h5               a run stopped by a runtime fault (full disk, write error)
    .cpgctl.lock                   the lock of the folder's one writer (pid and command inside)

A log is written as ``<name>.running.h5`` and renamed when it closes: to ``<name>.h5`` when complete
(replacing the previous result only then), else to ``<name>.<status>.h5`` beside it, so that a run
that does not complete never touches a complete result.
"""

from __future__ import annotations

import contextlib
import contextvars
import fcntl
import itertools
import json
import os
import re
import sys
from dataclasses import fields
from pathlib import Path

import yaml

from cpgctl.config import ALL_SCENARIO_KINDS, RESERVED_NAMES, RunConfig
from cpgctl.neuro.controller import ControllerState
from cpgctl.store.log import LogError, LogWriter, decode_attrs, load_arrays, open_log, read_status

TRAIN, REFERENCE = RESERVED_NAMES
"""The log names that are not scenario names (config.RESERVED_NAMES)."""
SUFFIX = ".h5"
PARTIAL = ("running", "interrupted", "diverged", "failed")
"""Statuses whose log is kept beside the result as ``<name>.<status>.h5``."""
LOCK_FILE = ".cpgctl.lock"
CONFIG_FILE = "config.yaml"
ROBOT_FILE = "robot.xml"
_PARTIAL_RE = re.compile(r"\.(" + "|".join(PARTIAL) + r")$")


class RunExists(LogError):
    """A result is already there and --force was not given."""


class FolderBusy(LogError):
    """Another process holds the folder's lock."""


# --------------------------------------------------------------------------- names
def default_folder(gait: str, architecture: str, seed: int, root: Path = Path("results")) -> Path:
    """``root/<gait>-<architecture>-seed<N>``: the folder a run is found under by default."""
    return Path(root) / f"{gait}-{architecture}-seed{seed}"


def log_path(folder: Path, name: str) -> Path:
    """``folder/<name>.h5``, the path of a complete log."""
    return Path(folder) / f"{name}{SUFFIX}"


def partial_path(folder: Path, name: str, status: str) -> Path:
    """``folder/<name>.<status>.h5``, where a log that did not complete is kept."""
    return Path(folder) / f"{name}.{status}{SUFFIX}"


def is_partial(path: Path) -> bool:
    """Whether a file is a partial log (``<name>.<status>.h5``), not a result."""
    return Path(path).suffix == SUFFIX and bool(_PARTIAL_RE.search(Path(path).stem))


def partials(folder: Path, name: str) -> list[Path]:
    """The partial logs of ``name`` present in the folder."""
    return [p for s in PARTIAL if (p := partial_path(folder, name, s)).is_file()]


def find_log(folder: Path, name: str) -> Path | None:
    """The complete log ``name`` if present, else its newest partial log, else None."""
    final = log_path(folder, name)
    if final.is_file():
        return final
    found = partials(folder, name)
    return max(found, key=lambda p: p.stat().st_mtime_ns) if found else None


_study_root: contextvars.ContextVar[Path | None] = contextvars.ContextVar("cpgctl_study_root", default=None)


@contextlib.contextmanager
def study_root(root: Path | str | None):
    """Within the context (a study's task: this thread), a run folder under ``root`` is made only below an
    existing ``root``: a study folder deleted under its workers is never made again by them."""
    token = _study_root.set(None if root is None else Path(root).resolve())
    try:
        yield
    finally:
        _study_root.reset(token)


def ensure_folder(folder: Path) -> Path:
    """Create the run folder; LogError (one line) when it cannot be a folder or be written, or when it lies
    under the study root of :func:`study_root` and that root is gone."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise LogError(f"{folder}: is a file, not a run folder")
    root, where = _study_root.get(), folder.resolve()
    try:
        if root is not None and where.is_relative_to(root):
            for part in itertools.accumulate(where.relative_to(root).parts, lambda a, b: Path(a) / b):
                (root / part).mkdir(exist_ok=True)  # fails, atomically, once root itself is gone
        else:
            folder.mkdir(parents=True, exist_ok=True)
    except FileNotFoundError:
        raise LogError(f"{root}: deleted under the running study; {folder} is not made again") from None
    except OSError as err:
        raise LogError(f"{folder}: cannot create the run folder ({err.strerror or err})") from None
    return folder


# --------------------------------------------------------------------------- one writer per folder
_held: dict[Path, list] = {}  # folder -> [open lock file, depth]: a process may take its own lock again


class FolderLock:
    """An exclusive ``fcntl.flock`` on ``folder/.cpgctl.lock`` for as long as the context lasts.

    Taken before anything is written into the folder; a second writer gets :class:`FolderBusy`
    naming the folder and the holder. The kernel drops the lock when its process dies, so a
    crashed run leaves no stale lock. Re-entrant within one process.
    """

    def __init__(self, folder: Path):
        self.folder = ensure_folder(folder).resolve()

    def __enter__(self) -> "FolderLock":
        held = _held.get(self.folder)
        if held is not None:
            held[1] += 1
            return self
        path = self.folder / LOCK_FILE
        try:
            handle = open(path, "a+")
        except OSError as err:
            raise LogError(f"{self.folder}: cannot write into the run folder ({err.strerror or err})") from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            handle.close()
            raise FolderBusy(f"{self.folder}: in use by {holder}; wait for it to finish or use another folder") from None
        try:
            handle.seek(0)
            handle.truncate()
            handle.write(f"pid {os.getpid()} ({' '.join(['cpgctl', *sys.argv[1:]])})\n")
            handle.flush()
        except OSError:
            pass  # the lock holds without its note (e.g. a full disk); the holder is then unnamed
        _held[self.folder] = [handle, 1]
        return self

    def __exit__(self, *exc) -> None:
        held = _held[self.folder]
        held[1] -= 1
        if held[1] == 0:
            del _held[self.folder]
            held[0].close()  # closing the file releases the lock


# --------------------------------------------------------------------------- atomic writes
def write_text(path: Path, text: str) -> None:
    """Write a text file under a temporary name beside it and rename it into place."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise LogError(f"{path}: cannot be written ({err.strerror or err})") from None


def check_free(path: Path, force: bool) -> None:
    """Refuse to replace an existing result unless ``force``."""
    if path.exists() and not force:
        status = read_status(path)
        what = f"status {status}" if status else "not a readable log"
        raise RunExists(f"{path} exists ({what}); use --force to replace it")


def check_scenario_target(folder: Path, name: str) -> Path:
    """The path of scenario log ``name``; LogError if it would replace a log that is not a scenario log
    of that name (train.h5, reference.h5, any other file), with or without --force."""
    path = log_path(folder, name)
    if name.split(".")[0] in RESERVED_NAMES or path.parent != Path(folder) or is_partial(path):
        raise LogError(f"scenario name '{name}': would overwrite {path}, which is not a scenario log; rename the scenario")
    if path.exists():
        try:
            with open_log(path) as f:
                kind = f.attrs.get("kind")
        except LogError:
            kind = None
        if kind not in ALL_SCENARIO_KINDS:
            raise LogError(f"{path}: exists and is not a scenario log; scenario '{name}' will not overwrite it")
    return path


def new_log(folder: Path, name: str, kind: str, attrs: dict, series: dict, **kwargs) -> LogWriter:
    """A writer on ``folder/<name>.running.h5`` (the caller holds the folder's lock). The partial
    log of an earlier writer that died is first kept as ``<name>.interrupted.h5``."""
    running = partial_path(folder, name, "running")
    if running.exists():
        os.replace(running, partial_path(folder, name, "interrupted"))
    return LogWriter(running, kind, attrs, series, **kwargs)


def close_log(writer: LogWriter, name: str, status: str, **attrs) -> tuple[Path, str]:
    """Close a writer from :func:`new_log` and move it into place: ``<name>.h5`` if it closed
    complete, else ``<name>.<status>.h5``. Returns (path, status written: ``failed`` on a full disk)."""
    status = writer.close(status, **attrs)
    folder = writer.path.parent
    final = log_path(folder, name) if status == "complete" else partial_path(folder, name, status)
    os.replace(writer.path, final)
    writer.path = final
    return final, status


# --------------------------------------------------------------------------- reading
def read_attrs(path: Path, kind: str | None = None) -> dict:
    """The decoded attributes of a log (a dead writer's 'running' read as 'interrupted')."""
    with open_log(path, kind) as f:
        attrs = decode_attrs(f.attrs)
    if attrs.get("status") == "running":
        attrs["status"] = "interrupted"
    return attrs


def write_state(writer: LogWriter, group: str, state: ControllerState) -> None:
    """A controller state in full precision (what evaluation starts from)."""
    for f in fields(state):
        writer.write(f"{group}/{f.name}", getattr(state, f.name))


def read_state(path: Path, group: str = "final_state") -> ControllerState:
    """The controller state stored under ``group``; LogError (one line) if absent or corrupted."""
    names = [f"{group}/{f.name}" for f in fields(ControllerState)]
    arrays, _ = load_arrays(path, names)
    missing = [n for n in names if n not in arrays]
    if missing:
        raise LogError(f"{path}: has no {group} (the run did not finish writing it)")
    return ControllerState(**{f.name: arrays[f"{group}/{f.name}"] for f in fields(ControllerState)})


def config_text(run: RunConfig) -> str:
    """The run as ``config.yaml`` holds it: YAML, ``schema_version`` first, then the parts."""
    data = json.loads(run.to_json())
    return yaml.safe_dump({"schema_version": data.pop("schema_version"), **data}, sort_keys=False)


def run_of(attrs: dict) -> dict:
    """The resolved run config stored in a log's ``config`` attribute (JSON, in this layout: ``decode_attrs``)."""
    try:
        return json.loads(attrs["config"])
    except (KeyError, TypeError, ValueError):
        raise LogError("log has no valid 'config' attribute") from None


def identity(attrs: dict) -> tuple[str, str, int]:
    """(gait, architecture, seed) of a log, from its attributes."""
    return str(attrs.get("gait")), str(attrs.get("architecture")), int(attrs.get("seed", -1))


def check_identity(path: Path, attrs: dict, *, gait: str | None = None, architecture: str | None = None,
                   seed: int | None = None, what: str = "") -> None:
    """LogError naming the log when its gait, architecture or seed is not the one claimed."""
    found = identity(attrs)
    for label, want, have in (("gait", gait, found[0]), ("architecture", architecture, found[1]),
                              ("seed", seed, found[2])):
        if want is not None and want != have:
            raise LogError(f"{path}: is a {found[0]}/{found[1]} seed {found[2]} log, not {label} {want}"
                           + (f" as {what} claims" if what else ""))


def check_scenario_of_training(path: Path, attrs: dict, train_attrs: dict) -> None:
    """LogError when a scenario (or reference) log was not made from the folder's current train.h5."""
    if attrs.get("config") != train_attrs.get("config") or \
            str(attrs.get("train_created", "")) != str(train_attrs.get("created", "")):
        g, a, s = identity(train_attrs)
        raise LogError(f"{path}: was made from another training than {path.parent / (TRAIN + SUFFIX)} "
                       f"({g}/{a} seed {s}); rerun it with --force")
