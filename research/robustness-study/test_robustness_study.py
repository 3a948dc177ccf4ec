"""Smoke test of the robustness study (research/robustness-study): its sweep at reduced size (the four
controllers, three of its scenarios that need no onset, 4 s trainings, 6 s scenarios, seed 0) through
`cpgctl sweep run`, then its driver reducing the table and drawing Fig. 11."""

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.figures.fig11_robustness import KEEP

STUDY = Path(__file__).resolve().parent


def test_robustness_sweep_and_table_at_reduced_size(tmp_path, reduced_sweep, driver):
    path, spec = reduced_sweep("robustness-study", tmp_path, training=4.0, scenarios=["rough-terrain", "slope", "payload"],
                               scenario__duration=[6.0])
    assert spec["axes"]["network"][-1] == "recommended" and len(spec["scenarios"]) == 14
    out = tmp_path / "sweep"
    res = CliRunner().invoke(app, ["sweep", "run", str(path), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert "is now called" not in res.stderr  # the study names the network by its current name
    table = driver("robustness-study", "robustness_table").main([str(out / "results.csv"), "--out", str(tmp_path)])
    written = pd.read_csv(tmp_path / "robustness-study.csv")
    assert list(written.columns) == list(pd.read_csv(STUDY / "robustness-study.csv", nrows=0).columns)
    assert len(written) == len(table) == 4 * 3 and (written["status"] == "complete").all()
    assert set(written["controller"]) == {"self-sense", "circ-sense", "proposed", "proposed + issue-12 network"}
    for col in ("robustness_speed_retained", "robustness_coherence", "robustness_net_speed"):
        assert np.isfinite(written[col]).all(), col
    phase = written["robustness_gait_phase_error_all_legs"]  # NaN where 6 s hold too few touch-downs
    assert (phase.isna() | phase.between(0, 180)).all()
    assert written["robustness_coherence"].between(0, 1).all() and (written["robustness_speed_retained"].abs() < 5).all()
    assert not written["robustness_fell"].any()  # 6 s on gentle ground: nobody falls
    assert (tmp_path / "figures" / "fig11.png").stat().st_size > 10_000
    assert set(KEEP) <= set(written.columns)
