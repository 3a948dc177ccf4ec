"""A sweep's result table on disk: ``results.parquet`` and ``results.csv`` beside each other, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd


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
