"""HDF5 run logs: written as the run goes, chunked and compressed, readable after any stop.

A log is one HDF5 file. Its attributes say what it is (``kind``, ``status``, ``seed``, ``dt``,
``config``, ``mjcf``, versions, ``schema_version``: the layout, ``cpgctl.config.upgrade``); its datasets are series with time along the first axis. The
writer buffers rows and appends whole chunks, so memory does not grow with the run, and flushes
every series and the file every chunk so that an interrupted run leaves the rows (weights included)
written so far. ``status`` is ``running`` while the writer works and becomes ``complete``,
``interrupted``, ``diverged`` or ``failed`` when it closes; a file still ``running`` after its
writer died is read as interrupted; the file appears only once its header is written and flushed
(it is made under ``<path>.new`` and renamed), so a writer killed at its start leaves no truncated log.
Where the file lives and what it is renamed to is the run
folder's business (``cpgctl.store.runfolder``).

Datasets use only the filters every HDF5 library ships (deflate and shuffle) and carry Fletcher-32
checksums, so any HDF5 client reads every value and a corrupted chunk reads as an error, never as
wrong numbers. Before each flush the writer checks that the file may grow by the flush (free disk
space and ``RLIMIT_FSIZE``): a full disk stops the run with a closed log marked ``failed``, because
HDF5 cannot be used, not even closed, after a failed write.

The per-chunk writes of a run (:meth:`LogWriter.extend`) are filtered here, as HDF5 would filter them
(shuffle, deflate, Fletcher-32: :func:`filtered_chunk`), on a background thread that zlib and numpy let
run beside the loop (they release the GIL), and stored with HDF5's direct chunk write: the file is the
one HDF5's own pipeline writes, read by any client. At most one such write is in flight per log; the
next flush, and any other use of the file, waits for it first, so the room check still sees every
byte written before it.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import resource
import signal
import sys
import zlib
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np

from cpgctl.config import ConfigError, CpgctlError, RunConfig
from cpgctl.config.upgrade import SCHEMA_VERSION, check_version, upgrade_run, version_of
from cpgctl.store.version import __version__

STATUSES = ("running", "complete", "interrupted", "diverged", "failed")
# Deflate level 1, the fastest: its flushes take ~0.25 s more than LZF's per 100 s trained (~4 % of
# the training, below cpgctl bench's spread here), for a 10 % smaller log; higher levels gain ~3 % of
# size at more cost. Shuffle makes the floats compress better and faster.
DEFLATE_LEVEL = 1
COMPRESSION = dict(compression="gzip", compression_opts=DEFLATE_LEVEL, shuffle=True, fletcher32=True)
_CLOSE_RESERVE = 256 * 1024  # bytes kept free for closing the file (attributes, summary, final state)
_WRITER: ThreadPoolExecutor | None = None  # the background thread that filters and writes chunks (made on first use)


def _writer() -> ThreadPoolExecutor:
    global _WRITER
    if _WRITER is None:
        _WRITER = ThreadPoolExecutor(1, thread_name_prefix="cpgctl-log")
    return _WRITER


def _forget_writer() -> None:  # a forked child has no such thread: it makes its own
    global _WRITER
    _WRITER = None


os.register_at_fork(after_in_child=_forget_writer)


def fletcher32(data: bytes) -> int:
    """HDF5's Fletcher-32 checksum (H5_checksum_fletcher32) of ``data``: the big-endian 16-bit words w_1..w_n
    (an odd last byte as its high byte), sum1 = sum w_i and sum2 = sum (n + 1 - i) w_i, each kept in
    1..65535 modulo 65535 (0 only for all-zero data) by HDF5's end-around carries; (sum2 << 16) | sum1."""
    b = np.frombuffer(data, np.uint8)
    w = b[: len(b) // 2 * 2].view(">u2").astype(np.int64)
    if len(b) % 2:
        w = np.append(w, np.int64(b[-1]) << 8)
    s1, s2 = int(w.sum()), int(np.dot(w, np.arange(len(w), 0, -1, dtype=np.int64)))

    def carry(v: int) -> int:
        return 0 if v == 0 else (v % 65535 or 65535)

    return (carry(s2) << 16) | carry(s1)


def filtered_chunk(rows: np.ndarray) -> bytes:
    """One whole chunk through the filter pipeline of COMPRESSION, as HDF5 applies it: shuffle (byte k of
    every element, for k = 0..itemsize-1), deflate at DEFLATE_LEVEL, then the Fletcher-32 checksum of the
    compressed bytes appended (4 bytes, little-endian)."""
    size = rows.dtype.itemsize
    raw = np.ascontiguousarray(np.ascontiguousarray(rows).reshape(-1).view(np.uint8).reshape(-1, size).T)
    packed = zlib.compress(raw.data, DEFLATE_LEVEL)
    return packed + fletcher32(packed).to_bytes(4, "little")


class LogError(CpgctlError, RuntimeError):
    """A log that cannot be read or written; the message is one line for the user."""


class DiskFull(LogError):
    """The log cannot grow by its next flush (free disk space or the file size limit)."""


def decode_attrs(attrs) -> dict:
    """HDF5 attributes as a dict, byte strings decoded; the run ``config`` of a log of an earlier layout (0.1:
    no ``schema_version``) as this layout writes it (``upgrade_run``), so that every reader sees one layout."""
    out = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in attrs.items()}
    version = version_of(out.get("schema_version"))  # open_log refuses one it cannot read
    if version != SCHEMA_VERSION and isinstance(out.get("config"), str):
        try:
            out["config"] = RunConfig.model_validate(upgrade_run(json.loads(out["config"]), version)).to_json()
        except (ValueError, ConfigError):  # left as it is: its readers say that it is not a valid config
            pass
    return out


def room(path: Path) -> float:
    """Bytes the file at ``path`` may still grow by: free space of its file system and what
    ``RLIMIT_FSIZE`` leaves (inf when neither limits it)."""
    st = os.statvfs(path.parent)
    free = st.f_bavail * st.f_frsize
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if limit != resource.RLIM_INFINITY:
        size = path.stat().st_size if path.exists() else 0
        free = min(free, limit - size)
    return float(free)


def _abandon(path: Path, err: BaseException) -> None:
    """A write that HDF5 saw fail leaves its library unusable (closing the file, even at exit,
    crashes): say so in one line and leave at once, the file as it is (read as interrupted)."""
    first = str(err).splitlines()[0] if str(err) else type(err).__name__
    sys.stderr.write(f"error: {path}: writing the log failed ({first}); the run stopped\n")
    sys.stderr.flush()
    os._exit(1)


def _ignore_sigxfsz() -> None:
    """A write beyond RLIMIT_FSIZE then fails instead of killing the process (the room check
    normally stops the run before)."""
    try:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    except (ValueError, AttributeError):  # not the main thread, or no such signal here
        pass


class Series:
    """One growing dataset (time along axis 0) of ``chunk``-row chunks, appended through a buffer of
    ``rows`` rows (filled by :meth:`LogWriter.append`, emptied by :meth:`take`). The rows of its last,
    partly filled chunk are kept, so that the chunk is written whole again when rows join it."""

    def __init__(self, file: h5py.File, name: str, shape: tuple[int, ...], dtype, chunk: int, rows: int):
        self.dataset = file.create_dataset(
            name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(chunk, *shape), **COMPRESSION
        )
        self.buffer = np.empty((rows, *shape), dtype=dtype)
        self.n = 0
        self.chunk = chunk
        self.open = np.zeros((chunk, *shape), dtype=dtype)  # the last chunk's rows (zeros past them)
        self.open_n = 0  # rows in it
        self.rows = 0  # rows in the dataset
        self._zeros = (0,) * len(shape)

    def pending_bytes(self) -> int:
        """An upper bound of what the next flush adds to the file (a whole chunk, uncompressed)."""
        return self.buffer.nbytes if self.n else 0

    def reopened_bytes(self) -> int:
        """The rows of the last chunk that a write joining it writes again (uncompressed)."""
        return self.open_n * self.open[0].nbytes

    def chunks(self, block: np.ndarray) -> list[tuple[h5py.Dataset, tuple, np.ndarray]]:
        """Append ``block`` (rows along axis 0): the dataset grows by it; returns the whole chunks its rows
        fall in as (dataset, chunk offset, rows of a copy) for :func:`filtered_chunk`."""
        out, i, m = [], 0, len(block)
        if not m:
            return out
        self.dataset.resize(self.rows + m, axis=0)
        while i < m:
            start = self.rows + i - self.open_n  # first row of the chunk row i falls in
            k = min(self.chunk - self.open_n, m - i)
            if k == self.chunk:  # a whole chunk of the block: no need to keep it
                out.append((self.dataset, (start, *self._zeros), np.array(block[i:i + k])))
            else:
                self.open[self.open_n:self.open_n + k] = block[i:i + k]
                self.open_n += k
                out.append((self.dataset, (start, *self._zeros), self.open.copy()))
                if self.open_n == self.chunk:
                    self.open[...] = 0
                    self.open_n = 0
            i += k
        self.rows += m
        return out

    def take(self) -> list[tuple[h5py.Dataset, tuple, np.ndarray]]:
        """The buffered rows appended to the dataset (:meth:`chunks`), the buffer emptied."""
        if not self.n:
            return []
        out = self.chunks(self.buffer[: self.n])
        self.n = 0
        return out


class LogWriter:
    """Writes one log file. ``series`` maps dataset names to (row shape, dtype); a series appended
    only every k-th step (``every[name] = k``, e.g. the weights) gets chunks of ``chunk / k`` rows and
    a buffer one row longer, so that it is flushed with the per-step series and fills its chunks as
    they do.

    A file that cannot be created is a LogError; a flush the disk has no room for is a
    :class:`DiskFull` (nothing written, the file still closable)."""

    def __init__(self, path: Path, kind: str, attrs: dict, series: dict[str, tuple], chunk: int = 500,
                 units: dict[str, str] | None = None, every: dict[str, int] | None = None):
        self.path = Path(path)
        self._job: Future | None = None  # the chunk write in flight
        _ignore_sigxfsz()
        # the header is written under a name no reader looks at and renamed once flushed: a writer killed
        # while creating the file leaves no truncated log behind (the next writer overwrites the leftover)
        new = self.path.with_name(self.path.name + ".new")
        try:
            self._file = h5py.File(new, "w")
        except OSError as err:
            raise LogError(f"{self.path}: cannot be created ({_reason(err)})") from None
        try:
            self._file.attrs["kind"] = kind
            self._file.attrs["status"] = "running"
            self._file.attrs["cpgctl_version"] = __version__
            self._file.attrs["schema_version"] = SCHEMA_VERSION
            # microseconds: scenario logs name their training by it (train_created), and two trainings of one
            # folder may start within the same second
            self._file.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")
            for key, value in attrs.items():
                self._file.attrs[key] = value
            every = every or {}
            self.series = {
                name: Series(self._file, name, shape, dtype, n := -(-chunk // every.get(name, 1)),
                             n + (every.get(name, 1) > 1))
                for name, (shape, dtype) in series.items()
            }
            for name, unit in (units or {}).items():
                if name in self.series:
                    self.series[name].dataset.attrs["units"] = unit
            self._check_room(0)
            self._file.flush()
        except (OSError, RuntimeError) as err:
            if isinstance(err, LogError):  # nothing of the run in it yet
                self._file.close()
                new.unlink(missing_ok=True)
                raise
            _abandon(new, err)
        try:
            os.replace(new, self.path)
        except OSError as err:  # the folder deleted or made read-only meanwhile: HDF5 itself is fine
            self._file.close()
            new.unlink(missing_ok=True)
            raise LogError(f"{self.path}: cannot be created ({_reason(err)})") from None

    def append(self, row: dict[str, np.ndarray]) -> None:
        full = False
        for name, value in row.items():  # Series.append inlined: this runs ~17 times a step
            s = self.series[name]
            s.buffer[s.n] = value
            s.n += 1
            full |= s.n == len(s.buffer)
        if full:  # every series and the file's metadata: a killed run (SIGKILL) keeps the rows and weights so far
            self.flush()

    @property
    def file(self) -> h5py.File:
        """The open file, once the chunk write in flight (if any) is done."""
        self._wait()
        return self._file

    def _wait(self) -> None:
        job = self._job
        if job is None:
            return
        try:
            job.result()
        finally:  # a Ctrl-C or SIGTERM while waiting leaves the write in flight: the next call waits for it again
            if job.done():
                self._job = None

    def _check_room(self, needed: int) -> None:
        if room(self.path) < needed + _CLOSE_RESERVE:
            raise DiskFull(f"{self.path.parent}: no room left for the log (disk full or file size limit)")

    def _growth(self, blocks: dict[str, np.ndarray]) -> int:
        """An upper bound of what writing ``blocks`` and the buffered rows adds to the file (uncompressed,
        the reopened last chunks included)."""
        total = 0
        for name, s in self.series.items():
            block = blocks.get(name)
            if block is not None or s.n:
                total += (0 if block is None else block.nbytes) + s.pending_bytes() + s.reopened_bytes()
        return total

    def _write_chunks(self, chunks: list[tuple[h5py.Dataset, tuple, np.ndarray]]) -> None:
        """Filter and store the chunks, then flush the file (its metadata: a killed run keeps them)."""
        try:
            for dataset, offset, rows in chunks:
                dataset.id.write_direct_chunk(offset, filtered_chunk(rows))
            self._file.flush()
        except (OSError, RuntimeError) as err:
            _abandon(self.path, err)

    def _take(self, blocks: dict[str, np.ndarray]) -> list:
        try:
            chunks = [c for name, block in blocks.items() for c in self.series[name].chunks(block)]
            return chunks + [c for s in self.series.values() for c in s.take()]  # the rows appended one by one
        except (OSError, RuntimeError) as err:
            _abandon(self.path, err)

    def extend(self, blocks: dict[str, np.ndarray]) -> None:
        """Append a block of rows to each named series (time along axis 0) and the buffered rows of every
        series, written (and the file flushed) on the background thread; as :meth:`flush`, a DiskFull
        before anything is written."""
        self._wait()
        self._check_room(self._growth(blocks))
        self._job = _writer().submit(self._write_chunks, self._take(blocks))

    def write(self, name: str, data: np.ndarray, **attrs) -> None:
        """A whole dataset at once (e.g. a metric computed at the end)."""
        self._wait()
        self._check_room(int(np.asarray(data).nbytes))
        try:
            if name in self._file:
                del self._file[name]
            ds = self._file.create_dataset(name, data=data, **(COMPRESSION if np.ndim(data) else {}))
            ds.attrs.update(attrs)
        except (OSError, RuntimeError) as err:
            _abandon(self.path, err)

    def flush(self) -> None:
        """Write every buffered row and flush the file, now."""
        self._wait()
        self._check_room(self._growth({}))
        self._write_chunks(self._take({}))

    def close(self, status: str, **attrs) -> str:
        """Flush, set ``status`` and the attributes, close; returns the status written: ``failed``
        when the last rows found no room on the disk (the rows flushed before are kept)."""
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}")
        if not self._file.id.valid:
            return status
        try:
            self.flush()
        except DiskFull:
            status = "failed"
            attrs.pop("summary", None)
        try:
            if "time" in self.series:
                attrs.setdefault("steps", self.series["time"].dataset.shape[0])
            for key, value in attrs.items():
                self._file.attrs[key] = value
            self._file.attrs["status"] = status
            self._file.close()
        except (OSError, RuntimeError) as err:
            _abandon(self.path, err)
        return status


def _reason(err: OSError) -> str:
    return err.strerror or str(err).splitlines()[0]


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
    version = f.attrs.get("schema_version")
    try:
        check_version(version.decode() if isinstance(version, bytes) else version, "log")
    except ConfigError as err:
        f.close()
        raise LogError(f"{path}: {err}") from None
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
        arrays = {n: read_dataset(f, n) for n in names if n in f}
        attrs = decode_attrs(f.attrs)
    if attrs.get("status") == "running":
        attrs["status"] = "interrupted"
    return arrays, attrs



def read_dataset(f: h5py.File, name: str, rows=None) -> np.ndarray:
    """Dataset ``name`` of an open log (only ``rows`` along axis 0 if given); LogError (one line)
    when a chunk fails its checksum or cannot be decompressed."""
    ds = f[name]
    try:
        return ds[()] if (rows is None or ds.ndim == 0) else ds[rows]
    except OSError:
        raise LogError(f"{f.filename}: corrupted log (dataset '{name}' fails its checksum or cannot be read)") from None
