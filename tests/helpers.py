"""What the test files share besides fixtures (tests/conftest.py): copying a run folder, and reading and comparing
HDF5 logs dataset by dataset and attribute by attribute."""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import numpy as np

from cpgctl.store.runfolder import LOCK_FILE

CONTROLLER_PATH = ("controller_path", "controller_path_reason")
"""The attributes that say which controller step wrote a log (compiled or numpy) and why: what two logs of the two
paths differ in, and nothing else but the wall time."""


def copy_run(folder: Path, dest: Path, *, drop: tuple[str, ...] = ()) -> Path:
    """A copy of the run folder ``folder`` at ``dest`` (files' times kept, its lock file left out), without the
    files named in ``drop``: what a test changes instead of a shared run. Returns ``dest``."""
    shutil.copytree(folder, dest, ignore=shutil.ignore_patterns(LOCK_FILE))
    for name in drop:
        (Path(dest) / name).unlink(missing_ok=True)
    return Path(dest)


def log_datasets(path: Path) -> dict[str, tuple[str, tuple, bytes]]:
    """Every dataset of the log at ``path``, by name, as (dtype, shape, bytes)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, (obj.dtype.str, obj.shape, obj[()].tobytes()))
                     if isinstance(obj, h5py.Dataset) else None)
    return out


def log_attrs(path: Path, skip: tuple[str, ...] = ("created",)) -> dict:
    """The root attributes of the log at ``path`` but those in ``skip``; a number or array as (dtype, bytes), so that
    NaN equals NaN."""
    with h5py.File(path, "r") as f:
        return {k: (v.dtype.str, v.tobytes()) if isinstance(v, (np.ndarray, np.generic)) else v
                for k, v in f.attrs.items() if k not in skip}


def assert_logs_equal(a: Path, b: Path, *, names: list[str] | None = None, attrs: bool = True,
                      skip_attrs: tuple[str, ...] = ("created",)) -> list[str]:
    """The logs at ``a`` and ``b`` hold the same datasets (or, given ``names``, those datasets), each with the same
    dtype, shape and bytes, and (``attrs``) the same root attributes but ``skip_attrs`` (default: the wall time
    ``created``). Returns the names of the datasets compared, so a caller can ask that they be many."""
    da, db = log_datasets(a), log_datasets(b)
    if names is None:
        assert sorted(da) == sorted(db), f"{a} and {b} hold other datasets: {sorted(set(da) ^ set(db))}"
        names = sorted(da)
    assert names, f"{a}: no dataset to compare"
    for name in names:
        assert name in da and name in db, f"{name}: missing from {a if name not in da else b}"
        assert da[name] == db[name], f"{name} differs between {a} and {b}"
    if attrs:
        xa, xb = log_attrs(a, skip_attrs), log_attrs(b, skip_attrs)
        assert xa.keys() == xb.keys(), f"{a} and {b} have other attributes: {sorted(set(xa) ^ set(xb))}"
        for key in xa:
            assert xa[key] == xb[key], f"attribute {key} differs between {a} and {b}"
    return names
