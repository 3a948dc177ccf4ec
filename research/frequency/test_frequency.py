"""Smoke tests of the frequency study (research/frequency): the Fig. 12 sweep (sweep.yaml; sweep-drive.yaml is
the same with network adaptive-drive) and the frequency anchor's driver, at reduced size."""

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.studies.sweep import load_sweep

STUDY = Path(__file__).resolve().parent


def test_frequency_sweep_runs_at_reduced_size_and_gives_the_figure_table(tmp_path, reduced_sweep):
    """One architecture, omega frozen and free, two of the four period changes; 4 s training, 8 s scenarios
    changing the period at 2 s: `cpgctl plot SWEEP` reduces it to Fig. 12's table (the committed table's
    columns), frozen omega stays 1 (adaptation off) and the other legs' follow ratio is a ratio of periods."""
    path, spec = reduced_sweep("frequency", tmp_path, keep=("scenario.omega",), training=4.0,
                               scenarios=["period-change", "period-change-faster20"],
                               scenario__duration=[8.0], scenario__t_shift=[2.0])
    assert spec["axes"]["scenario.omega"] == ["frozen", "free"] and len(spec["scenarios"]) == 4
    drive = load_sweep(STUDY / "sweep-drive.yaml")  # validates its 120 points
    assert {p.run.network.adaptation.detector_weights for p in drive.points} == {"drive"}
    out = tmp_path / "sweep"
    runner = CliRunner()
    res = runner.invoke(app, ["sweep", "run", str(path), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["plot", str(out)])
    assert res.exit_code == 0, res.output
    table = pd.read_csv(out / "figures" / "fig12.csv")
    assert list(table.columns) == list(pd.read_csv(STUDY / "frequency-adaptation.csv", nrows=0).columns)
    assert len(table) == 2 * 2 and (table["status"] == "complete").all()
    frozen, free = table[~table["adaptation"]], table[table["adaptation"]]
    assert len(frozen) == len(free) == 2
    assert (frozen["omega_final"] == 1.0).all() and (frozen["pre_shift_error"] == 0.0).all()
    assert np.isfinite(free["omega_final"]).all() and (abs(free["omega_final"] - 1) < 0.5).all()
    ratio = table["follow_ratio"].to_numpy(float)
    assert np.isfinite(ratio).all() and ((ratio > 0.5) & (ratio < 2.0)).all()
    assert np.isfinite(table["final_error"]).all() and (out / "figures" / "fig12.png").stat().st_size > 10_000


def test_frequency_anchor_driver_at_reduced_size(tmp_path, driver):
    """The 2.23 s tripod, seed 0, 8 s, with adaptation and without: two rows of the committed table's columns;
    the motor CPGs' period is near the gait's and omega stays 1 without adaptation."""
    anchor = driver("frequency", "frequency_anchor")
    table = anchor.main([str(tmp_path / "runs"), str(tmp_path / "anchor.csv"), "--gaits", "tripod", "--seeds", "0",
                         "--duration", "8"])
    assert list(pd.read_csv(tmp_path / "anchor.csv").columns) == list(
        pd.read_csv(STUDY / "frequency-anchor.csv", nrows=0).columns) == list(table.columns)
    assert list(table["adaptation"]) == [True, False] and (table["status"] == "complete").all()
    assert (abs(table["learned_period"] - 2.23) < 0.3).all()
    assert table["omega_final"].iloc[1] == 1.0 and np.isfinite(table["omega_final"].iloc[0])
    assert table[[c for c in table if c.startswith("overlap_")]].apply(lambda c: c.between(0, 1)).all().all()
