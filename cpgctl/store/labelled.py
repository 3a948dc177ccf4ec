"""Labelled arrays: a run log as an ``xarray.Dataset`` with named dimensions and coordinates, read lazily.

Each series of the log (``cpgctl.store.schema``) is a variable named as its dataset with ``/`` written ``_``
(``control/p`` is ``control_p``, the HDF5 name kept as the attribute ``log_name``), on dask arrays over the
HDF5 datasets: nothing is read until it is computed, plotted or indexed into memory. Dimensions:

* ``time`` (s): one row per network step t (the step series, ``evaluation/*``, ``adaptation/omega``);
* ``weight_time`` (s): the rows of the weights (``weights/*``), with the step of each as ``weight_step``;
* ``sensor``: touch(1..6), desc(1..6), back(1..6); ``joint``: coxa(1..6), femur(1..6); both carry the
  neuron's index into the arrays (``sensor_index`` 0..17, ``joint_index`` 0..11) as a coordinate;
* ``cpg_state``: u1, u2, v1, v2 (eq. 7-10); ``leg``: 1..6; ``position``: x, y, z; ``quaternion``: w, x, y, z.

The log's attributes are the Dataset's (JSON ones, such as ``config`` and ``summary``, as text), with ``name``
(the log's name in its folder) and, for a scenario log, ``onset`` (s): the time the disturbance starts
(``t_shift``). A series whose rows do not match its dimension's (an interrupted run whose last rows of one
series were not written) gets a dimension of its own, ``<variable>_row``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from cpgctl.config import LEGS, joint_names, sensor_names
from cpgctl.store.log import LogError, decode_attrs, open_log, read_dataset
from cpgctl.store.schema import AXES

CPG_STATE = ("u1", "u2", "v1", "v2")
"""The Matsuoka CPG's state y = (u1, u2, v1, v2) (eq. 7-10), the last axis of every CPG state and RBF weight."""
_ROWS_PER_BLOCK = 50_000
"""Rows of one dask block (a multiple of the log's chunks; reading one row reads its block's chunks only)."""


def coordinates() -> dict[str, tuple[str, list]]:
    """The label coordinate of each named axis of ``schema.AXES``: dimension -> (dimension, labels)."""
    return {"sensor": ("sensor", sensor_names()), "joint": ("joint", joint_names()), "cpg_state": ("cpg_state", list(CPG_STATE)),
            "leg": ("leg", list(LEGS)), "position": ("position", ["x", "y", "z"]),
            "quaternion": ("quaternion", ["w", "x", "y", "z"])}


def variable_name(log_name: str) -> str:
    """The Dataset variable of an HDF5 series: ``control/p`` -> ``control_p``."""
    return log_name.replace("/", "_")


class _Rows:
    """An HDF5 dataset as dask reads it: a corrupted chunk is a LogError (one line), not an HDF5 traceback."""

    def __init__(self, file: h5py.File, name: str):
        self.file, self.name = file, name
        ds = file[name]
        self.shape, self.dtype, self.ndim = ds.shape, ds.dtype, ds.ndim

    def __getitem__(self, key):
        return read_dataset(self.file, self.name, key)


def _lazy(file: h5py.File, name: str):
    import dask.array as da

    ds = file[name]
    rows = max(ds.chunks[0] if ds.chunks else 1, 1)
    block = max(rows, _ROWS_PER_BLOCK // rows * rows)
    token = f"cpgctl-{file.filename}-{file.attrs.get('created', '')}-{name}"
    return da.from_array(_Rows(file, name), chunks=(block, *ds.shape[1:]), name=token, lock=True,
                         meta=np.empty((0,) * ds.ndim, ds.dtype))


def _series(file: h5py.File) -> list[str]:
    names: list[str] = []
    file.visititems(lambda n, obj: names.append(n) if isinstance(obj, h5py.Dataset) and n in AXES else None)
    return names


def open_dataset(path: Path, name: str | None = None):
    """The log at ``path`` as an ``xarray.Dataset`` over its HDF5 file (kept open until ``Dataset.close()``).

    ``name``: the log's name in its folder (default: the file's stem). LogError (one line) for a missing,
    unreadable or corrupted log."""
    import xarray as xr

    path = Path(path)
    file = open_log(path)
    try:
        attrs = decode_attrs(file.attrs)
        if attrs.get("status") == "running":
            attrs["status"] = "interrupted"
        dt = float(attrs.get("dt", 0.01))
        names = _series(file)
        coords: dict = {name_: (dim, labels) for name_, (dim, labels) in coordinates().items()}
        coords["sensor_index"] = ("sensor", np.arange(18))
        coords["joint_index"] = ("joint", np.arange(12))
        time = read_dataset(file, "time") if "time" in file else np.zeros(0)
        coords["time"] = ("time", time, {"units": "s", "long_name": "time of network step t"})
        lengths = {"time": len(time)}
        if "weights/step" in file:
            step = read_dataset(file, "weights/step")
            coords["weight_time"] = ("weight_time", step * dt, {"units": "s", "long_name": "time of the weight row"})
            coords["weight_step"] = ("weight_time", step)
            lengths["weight_time"] = len(step)
        variables = {}
        for log_name in names:
            if log_name in ("time", "weights/step"):
                continue
            ds = file[log_name]
            first = "weight_time" if log_name.startswith("weights/") else "time"
            var = variable_name(log_name)
            if ds.ndim == 0 or ds.shape[0] != lengths.get(first):
                first = f"{var}_row"
            dims = (first, *AXES[log_name])
            if ds.ndim != len(dims):
                continue  # not the schema's shape (a newer log): left out rather than mislabelled
            var_attrs = {**decode_attrs(ds.attrs), "log_name": log_name}
            variables[var] = (dims, _lazy(file, log_name), var_attrs)
        used = {d for dims, _, _ in variables.values() for d in dims}
        coords = {k: v for k, v in coords.items() if v[0] in used or k in ("time",)}
        attrs["name"] = name or path.stem
        attrs["path"] = str(path)
        if "t_shift" in attrs and attrs.get("kind") not in ("train", "reference"):
            attrs["onset"] = float(attrs["t_shift"])
        dataset = xr.Dataset(variables, coords=coords, attrs=attrs)
    except BaseException:
        file.close()
        raise
    dataset.set_close(file.close)
    return dataset


# --------------------------------------------------------------------------- export
def _plain_attrs(attrs: dict) -> dict:
    """Attributes netCDF can hold: booleans as 0/1, None left out."""
    out = {}
    for key, value in attrs.items():
        if value is None:
            continue
        if isinstance(value, (bool, np.bool_)):
            value = int(value)
        elif isinstance(value, np.ndarray) and value.dtype == bool:
            value = value.astype(np.int8)
        out[key] = value
    return out


def write_netcdf(dataset, path: Path) -> None:
    """The Dataset as one netCDF-4 file (h5netcdf), written under a temporary name and renamed into place;
    float16 series as float32 (netCDF has no half precision)."""
    ds = dataset.copy()
    for var in ds.data_vars:
        if ds[var].dtype == np.float16:
            ds[var] = ds[var].astype(np.float32)
        ds[var].attrs = _plain_attrs(ds[var].attrs)
    for var in ds.coords:
        ds[var].attrs = _plain_attrs(ds[var].attrs)
    ds.attrs = _plain_attrs(ds.attrs)
    _atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def _label(value) -> str:
    return str(value.item() if hasattr(value, "item") else value)


def tables(dataset) -> dict[str, "object"]:
    """The Dataset as flat tables, one per row dimension (``time``, ``weight_time``, ...): a column per
    element, named ``variable[label,label]`` (``control_p[coxa(1)]``, ``sensory_cpg_y[touch(1),u1]``);
    the row coordinate is the first column. Values are read here (in memory)."""
    import pandas as pd

    out = {}
    for dim in tables_dims(dataset):
        columns = {dim: dataset[dim].values if dim in dataset.coords else np.arange(dataset.sizes[dim])}
        if dim == "weight_time" and "weight_step" in dataset.coords:
            columns["weight_step"] = dataset["weight_step"].values
        for var, array in dataset.data_vars.items():
            if array.dims[0] != dim:
                continue
            values = np.asarray(array.values)
            if values.dtype == np.float16:
                values = values.astype(np.float32)
            if array.ndim == 1:
                columns[var] = values
                continue
            labels = [[_label(v) for v in dataset[d].values] for d in array.dims[1:]]
            flat = values.reshape(len(values), -1)
            for k, combo in enumerate(np.ndindex(*values.shape[1:])):
                columns[f"{var}[{','.join(labels[i][j] for i, j in enumerate(combo))}]"] = flat[:, k]
        out[dim] = pd.DataFrame(columns)
    return out


def write_tables(dataset, stem: Path, fmt: str) -> list[Path]:
    """The Dataset's tables (:func:`tables`) as ``<stem>.<dim>.<fmt>`` (parquet or csv) and its attributes as
    ``<stem>.attrs.json``, each written under a temporary name and renamed into place; returns the paths."""
    written = []
    for dim, table in tables(dataset).items():
        path = stem.with_name(f"{stem.name}.{dim}.{fmt}")
        write = (lambda t, p: t.to_parquet(p, index=False)) if fmt == "parquet" else (lambda t, p: t.to_csv(p, index=False))
        _atomic(path, lambda tmp, t=table, w=write: w(t, tmp))
        written.append(path)
    attrs = stem.with_name(f"{stem.name}.attrs.json")
    text = json.dumps({k: (v.tolist() if isinstance(v, np.ndarray) else v.item() if isinstance(v, np.generic) else v)
                       for k, v in dataset.attrs.items()}, indent=1, sort_keys=True)
    _atomic(attrs, lambda tmp: Path(tmp).write_text(text))
    return written + [attrs]


def export_paths(stem: Path, fmt: str, dataset) -> list[Path]:
    """The files :func:`write_netcdf` or :func:`write_tables` would write for ``dataset`` at ``stem``."""
    if fmt == "netcdf":
        return [stem.with_name(f"{stem.name}.nc")]
    return [stem.with_name(f"{stem.name}.{d}.{fmt}") for d in tables_dims(dataset)] + [stem.with_name(f"{stem.name}.attrs.json")]


def tables_dims(dataset) -> list[str]:
    """The row dimensions that :func:`tables` makes a table of (those with at least one variable)."""
    return [d for d in dataset.dims if (d == "time" or d == "weight_time" or d.endswith("_row"))
            and any(a.dims[0] == d for a in dataset.data_vars.values())]


def _atomic(path: Path, write) -> None:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as err:
        raise LogError(f"{path}: cannot be written ({err.strerror or err})") from None
    finally:
        Path(tmp).unlink(missing_ok=True)
