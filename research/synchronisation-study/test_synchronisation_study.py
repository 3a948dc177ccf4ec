"""Smoke test of the synchronisation study (Fig. 10's sweep, research/synchronisation-study/sweep.yaml): its
sweep file at reduced size (4 s trainings, 6 s scenarios shifted at 2 s, seed 0, the first value of each
coupling and shift, the three architectures) through `cpgctl sweep run`, `sweep report` and `plot`."""

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.figures import fig10_synchronisation_study as fig10


def test_synchronisation_study_sweep_runs_at_reduced_size(tmp_path, reduced_sweep):
    path, spec = reduced_sweep("synchronisation-study", tmp_path, training=4.0, scenario__duration=[6.0],
                               scenario__t_shift=[2.0])
    assert set(spec["axes"]) >= {"network.motor_coupling.lambda1", "network.motor_coupling.lambda2", "scenario.delta"}
    out = tmp_path / "sweep"
    runner = CliRunner()
    res = runner.invoke(app, ["sweep", "run", str(path), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    table = pd.read_parquet(out / "results.parquet")
    assert len(table) == 3 * len(spec["scenarios"])  # 3 architectures x the study's two scenarios, one point each
    assert set(table["architecture"]) == {"self-sense", "circ-sense", "proposed"}
    assert set(table["scenario"]) == set(spec["scenarios"]) and (table["status"] == "complete").all()
    assert all(c in table for c in fig10.NEEDED)
    err = table["final_error"].to_numpy(float)
    assert np.isfinite(err).all() and (err >= 0).all() and (err <= 180).all()
    res = runner.invoke(app, ["sweep", "report", str(out), "--by", "network.motor_coupling.lambda1",
                              "--by", "network.motor_coupling.lambda2", "--by", "scenario.delta"])
    assert res.exit_code == 0, res.output
    assert (out / "report.md").stat().st_size > 0
    table.to_csv(tmp_path / "synchronisation-study.csv", index=False)
    res = runner.invoke(app, ["plot", str(tmp_path / "synchronisation-study.csv")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "figures" / "fig10.png").stat().st_size > 10_000
