"""HDF5 run logs: written as the run goes, chunked and compressed, readable after any stop.

A log is one HDF5 file. Its attributes say what it is (``kind``, ``status``, ``seed``, ``dt``,
``config``, ``mjcf``, versions); its datasets are series with time along the first axis. The
writer buffers rows and appends whole chunks, so memory does not grow with the run, and flushes
the file every chunk so that an interrupted run leaves the rows written so far. ``status`` is
``running`` while the writer works and becomes ``complete``, ``interrupted`` or ``diverged``
when it closes; a file still ``running`` after its writer died is read as interrupted.
"""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path

import h5py
import numpy as np

import cpgctl

STATUSES = ("running", "complete", "interrupted", "diverged")
COMPRESSION = dict(compression="lzf", shuffle=True)  # lzf: several times faster than gzip at a similar ratio here


class LogError(RuntimeError):
    """A log that cannot be read or written; the message is one line for the user."""


class Series:
    """One growing dataset (time along axis 0), appended through a buffer of ``chunk`` rows
    (filled by :meth:`LogWriter.append`, written by :meth:`flush`)."""

    def __init__(self, file: h5py.File, name: str, shape: tuple[int, ...], dtype, chunk: int):
        self.dataset = file.create_dataset(
            name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(chunk, *shape), **COMPRESSION
        )
        self.buffer = np.empty((chunk, *shape), dtype=dtype)
        self.n = 0

    def flush(self) -> None:
        if self.n:
            start = self.dataset.shape[0]
            self.dataset.resize(start + self.n, axis=0)
            self.dataset[start:] = self.buffer[: self.n]
            self.n = 0


class LogWriter:
    """Writes one log file. ``series`` maps dataset names to (row shape, dtype)."""

    def __init__(self, path: Path, kind: str, attrs: dict, series: dict[str, tuple], chunk: int = 500,
                 units: dict[str, str] | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = h5py.File(self.path, "w")
        self.file.attrs["kind"] = kind
        self.file.attrs["status"] = "running"
        self.file.attrs["cpgctl_version"] = cpgctl.__version__
        self.file.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        for key, value in attrs.items():
            self.file.attrs[key] = value
        self.series = {name: Series(self.file, name, shape, dtype, chunk) for name, (shape, dtype) in series.items()}
        for name, unit in (units or {}).items():
            if name in self.series:
                self.series[name].dataset.attrs["units"] = unit
        self.file.flush()

    def append(self, row: dict[str, np.ndarray]) -> None:
        flushed = False
        for name, value in row.items():  # Series.append inlined: this runs ~17 times a step
            s = self.series[name]
            s.buffer[s.n] = value
            s.n += 1
            if s.n == len(s.buffer):
                s.flush()
                flushed = True
        if flushed:  # the file's metadata too, so that a killed run (SIGKILL) keeps the rows written so far
            self.file.flush()

    def extend(self, blocks: dict[str, np.ndarray]) -> None:
        """Append a block of rows to each named series (time along axis 0), then flush the file."""
        for name, block in blocks.items():
            s = self.series[name]
            s.flush()
            start = s.dataset.shape[0]
            s.dataset.resize(start + len(block), axis=0)
            s.dataset[start:] = block
        self.file.flush()

    def write(self, name: str, data: np.ndarray, **attrs) -> None:
        """A whole dataset at once (e.g. a metric computed at the end)."""
        if name in self.file:
            del self.file[name]
        ds = self.file.create_dataset(name, data=data, **(COMPRESSION if np.ndim(data) else {}))
        ds.attrs.update(attrs)

    def flush(self) -> None:
        for s in self.series.values():
            s.flush()
        self.file.flush()

    def close(self, status: str, **attrs) -> None:
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}")
        if not self.file.id.valid:
            return
        self.flush()
        if "time" in self.series:
            attrs.setdefault("steps", self.series["time"].dataset.shape[0])
        for key, value in attrs.items():
            self.file.attrs[key] = value
        self.file.attrs["status"] = status
        self.file.close()


def read_status(path: Path) -> str | None:
    """The status of a log, None if there is no readable log; a dead writer's 'running' is 'interrupted'."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with h5py.File(path, "r") as f:
            status = str(f.attrs.get("status", "interrupted"))
    except OSError:
        return None
    return "interrupted" if status == "running" else status


def open_log(path: Path, kind: str | None = None) -> h5py.File:
    """Open a log for reading; LogError with one line if it is missing, unreadable or of another kind."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such log")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise LogError(f"{path}: not a readable HDF5 log") from None
    if kind is not None and f.attrs.get("kind") != kind:
        found = f.attrs.get("kind")
        f.close()
        raise LogError(f"{path}: is a '{found}' log, expected '{kind}'")
    return f


def load_arrays(path: Path, names: list[str] | None = None, kind: str | None = None) -> tuple[dict, dict]:
    """Read datasets (all, or ``names``) and attributes of a log into memory: (arrays, attrs)."""
    with open_log(path, kind) as f:
        if names is None:
            names = []
            f.visititems(lambda n, obj: names.append(n) if isinstance(obj, h5py.Dataset) else None)
        arrays = {n: f[n][()] for n in names if n in f}
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    if attrs.get("status") == "running":
        attrs["status"] = "interrupted"
    return arrays, attrs

