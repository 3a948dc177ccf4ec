"""A sweep's result table on disk: ``results.parquet`` and ``results.csv`` beside each other, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from cpgctl.store.log import LogError


RESULTS = "results"


#: Columns that differ between two runs of the same sweep (left out when comparing tables).
VOLATILE_COLUMNS = ("wall_time", "host", "train_wall_time", "train_host")


def write_table(rows: list[dict], out: Path) -> pd.DataFrame:
    """Write ``out/results.parquet`` and ``out/results.csv`` atomically (temporary file, then rename)."""
    table = pd.DataFrame(rows)
    if not table.empty:
        table = table.sort_values("point", kind="stable").reset_index(drop=True)
        table = table.astype({c: "float64" for c in ("wall_time", "train_wall_time") if c in table})
    for suffix, write in ((".parquet", lambda df, p: df.to_parquet(p, index=False)),
                          (".csv", lambda df, p: df.to_csv(p, index=False))):
        final = out / f"{RESULTS}{suffix}"
        tmp = out / f".{RESULTS}.{os.getpid()}{suffix}"
        write(table, tmp)
        os.replace(tmp, final)
    return table


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    """A results table without the columns that differ between two runs of the same sweep."""
    return table.drop(columns=[c for c in VOLATILE_COLUMNS if c in table])


#: Text columns of a few values each (the table's identity of a row): pandas categories.
CATEGORY_COLUMNS = ("gait", "architecture", "scenario", "scenario_kind", "scenario_log", "status", "train_status",
                    "host", "train_host")
#: Text columns that may be empty in every row (no point failed): ``string`` all the same.
TEXT_COLUMNS = ("run", "reason")


def typed(table: pd.DataFrame) -> pd.DataFrame:
    """The table with a type per column: text as pandas ``string`` (TEXT_COLUMNS even when empty, CATEGORY_COLUMNS
    as ``category``), true/false as ``boolean``, numbers as ``int64`` or ``float64`` (NaN where a point has none);
    a missing value is NA, not ``None`` in an ``object`` column."""
    out = table.copy()
    for col in out.columns:
        values = out[col]
        if pd.api.types.is_bool_dtype(values) or pd.api.types.is_numeric_dtype(values):
            continue
        present = values.dropna()
        if col in TEXT_COLUMNS + CATEGORY_COLUMNS and present.map(lambda v: isinstance(v, str)).all():
            out[col] = values.astype("string")
        elif present.empty:
            out[col] = values.astype("float64")
        elif present.map(lambda v: isinstance(v, (bool, np.bool_))).all():
            out[col] = values.astype("boolean")
        elif present.map(lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)).all():
            out[col] = pd.to_numeric(values, errors="coerce").astype("float64")
        else:
            out[col] = values.map(lambda v: v if v is None or isinstance(v, str) or v != v else str(v)).astype("string")
        if col in CATEGORY_COLUMNS and out[col].dtype == "string":
            out[col] = out[col].astype("category")
    return out


def read_table(folder: Path) -> pd.DataFrame:
    """The typed table (:func:`typed`) of a sweep folder's ``results.parquet``; LogError (one line) when missing."""
    path = Path(folder) / f"{RESULTS}.parquet"
    if not path.is_file():
        raise LogError(f"{path}: no such table (run the sweep first: cpgctl sweep run SWEEP --out {folder})")
    try:
        table = pd.read_parquet(path)
    except (OSError, ValueError) as err:
        raise LogError(f"{path}: not a readable parquet table ({' '.join(str(err).split())[:120]})") from None
    return typed(table)
