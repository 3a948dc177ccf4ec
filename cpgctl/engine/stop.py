"""Stop requested: the one way every command stops its runs, in one process or on many workers.

* **In the client** (every command): Ctrl-C raises KeyboardInterrupt; SIGTERM is made to do the same
  (:func:`interrupt_on_signals`), as is a Ctrl-C that lands where Python would ignore it.
* **On the workers** of a study (``cpgctl sweep``, ``cpgctl reproduce``, on Dask): the workers ignore the
  terminal's Ctrl-C (:func:`ignoring_interrupt`, while the local cluster starts); the client sets the
  study's :class:`Stop` (a Dask event named after the study), which each running task looks at.
* **In a batch** (``batch.run_jobs``): a lane that stops (an error, an interrupt) sets the batch's
  :class:`Stop`, and the other lanes stop at their next check.

Whatever asked for it, a run stops the same way: :class:`Stopped` (a KeyboardInterrupt) is raised in
its loop at a check, and its log is closed as interrupted, as on a Ctrl-C of its own.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

POLL = 1.0
"""Seconds (wall) between two looks of a running task at its study's Dask event."""


class Stopped(KeyboardInterrupt):
    """A run stopped because a stop was requested (the study's client, another lane of its batch); its log
    closes as interrupted, as on a Ctrl-C (a KeyboardInterrupt, not an error: not 'failed')."""


class FolderGone(RuntimeError):
    """The study's folder was deleted or made read-only under a running study (one line)."""


def writable(folder: Path) -> bool:
    """``folder`` is a folder this process may write into, and not made read-only (mode bits, which also stop
    a superuser's study)."""
    try:
        mode = Path(folder).stat().st_mode
    except OSError:
        return False
    return Path(folder).is_dir() and bool(mode & 0o200) and os.access(folder, os.W_OK)


def gone(folder: Path) -> str:
    return f"{folder}: deleted or made read-only under the running study"


class Stop:
    """Whether a stop was requested: :meth:`set` in this process, or, with ``name``, on the Dask event of that
    name, which every worker of a study sees (looked at once every :data:`POLL` s; a scheduler that can no
    longer be reached counts as a stop); ``watch``: other stops that count as this one (a lane of a batch stops
    with the batch and with its caller's stop); ``root``: the study's folder, whose deletion or making read-only
    stops the run with :class:`FolderGone` (looked at with the event)."""

    def __init__(self, name: str | None = None, *watch: "Stop | None", root: Path | None = None):
        self.name = name
        self.watch = [w for w in watch if w is not None]
        self.root = root
        self._set = threading.Event()
        self._event = None
        self._next = 0.0

    def set(self, client=None) -> None:
        """Request the stop (``client``: the study's Dask client, for a named stop)."""
        self._set.set()
        if self.name is not None:
            from distributed import Event

            Event(self.name, client=client).set()

    def is_set(self) -> bool:
        if self._set.is_set() or any(w.is_set() for w in self.watch):
            return True
        if self.name is None or time.monotonic() < self._next:
            return False
        self._next = time.monotonic() + POLL
        if self.root is not None and not writable(self.root):
            raise FolderGone(gone(self.root))
        try:
            if self._event is None:
                from distributed import Event

                self._event = Event(self.name)
            if self._event.is_set():
                self._set.set()
        except Exception:  # noqa: BLE001 - no scheduler (killed, or no longer reachable): stop as on Ctrl-C
            self._set.set()
        return self._set.is_set()

    def check(self, *_args) -> None:
        """Raise :class:`Stopped` if a stop was requested (usable as a progress callback); :class:`FolderGone`
        once the study's folder is gone."""
        if self.is_set():
            raise Stopped


def _sigterm(signum, frame):
    raise KeyboardInterrupt


def redeliver_interrupt(unraisable) -> None:
    """``sys.unraisablehook`` of the commands: a Ctrl-C (or SIGTERM) that lands in code whose exceptions Python
    ignores (a weakref callback, a __del__) is raised again in the main thread, as an interruption, instead of
    being printed as an ignored traceback and lost; anything else goes to Python's own hook."""
    if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
        import _thread

        # from another thread, 10 ms on: raised here, inside the hook, it would be ignored again
        threading.Timer(0.01, _thread.interrupt_main).start()
        return
    sys.__unraisablehook__(unraisable)


def interrupt_on_signals() -> None:
    """In the client: SIGTERM interrupts as Ctrl-C does, and no interrupt is lost in code that ignores exceptions."""
    signal.signal(signal.SIGTERM, _sigterm)
    sys.unraisablehook = redeliver_interrupt


@contextmanager
def ignoring_interrupt():
    """Processes started inside ignore the terminal's Ctrl-C (they inherit SIG_IGN): the workers of a local
    cluster, which the client stops through the study's :class:`Stop` so that each closes its logs first."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
