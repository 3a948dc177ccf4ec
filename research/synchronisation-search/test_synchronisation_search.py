"""Smoke test of the synchronisation search's driver (research/synchronisation-search/sync_search.py): `run` for
one candidate network, seed 0, the three architectures, at reduced size (4 s trainings, 6 s scenarios shifted
at 2 s), then `report`: the scenario table has the committed table's columns, one row per architecture x shift
x scenario, and the claims per shift."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

STUDY = Path(__file__).resolve().parent
DRIVER = STUDY / "sync_search.py"


def test_sync_search_runs_and_reports_at_reduced_size(tmp_path):
    out, csv = tmp_path / "search", tmp_path / "search.csv"
    run = subprocess.run([sys.executable, str(DRIVER), "run", str(out), "--network", str(STUDY / "networks" / "paper.yaml"),
                          "--seeds", "0", "--jobs", "1", "--duration", "6", "--training-duration", "4", "--t-shift", "2"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "failed" not in run.stdout, run.stdout
    report = subprocess.run([sys.executable, str(DRIVER), "report", str(out), "--csv", str(csv), "--markdown"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert report.returncode == 0, report.stderr
    table = pd.read_csv(csv)
    assert list(table.columns) == list(pd.read_csv(STUDY / "synchronisation-search.csv", nrows=0).columns)
    assert len(table) == 3 * 3 * 2 and (table["status"] == "complete").all()  # arch x shift x scenario
    assert set(table["arch"]) == {"self-sense", "circ-sense", "proposed"} and set(table["network"]) == {"paper"}
    err = table[["final_error", "final_error_legs345", "final_error_leg6", "peak_error"]].to_numpy(float)
    assert np.isfinite(err).all() and (err >= 0).all() and (err <= 180).all()
    assert "| paper | 6 | 0 | 3 |" in report.stdout  # the Markdown claim rates: 3 (seed, shift) pairs
