"""Fig. 10 (the synchronisation study) from a synthetic sweep table: claim rates, training check, CLI."""

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.figures.fig10_synchronisation_study import DELTA, L1, L2, study_groups

GOOD = {("self-sense", "phase-shift"): 20.0, ("circ-sense", "phase-shift"): 3.0, ("proposed", "phase-shift"): 1.0,
        ("self-sense", "sensory-cut"): 25.0, ("circ-sense", "sensory-cut"): 15.0, ("proposed", "sensory-cut"): 4.0}
TRAINING = {"overlap_sensory_min": 0.93, "overlap_extensor_min": 0.996, "overlap_flexor_min": 0.996,
            "net_speed": 0.07, "straightness": 0.97, "steps_cleanly": True, "tripod_spread": 10.0,
            "tripod_antiphase": 175.0, "train_status": "complete"}


def finals(l1: float, l2: float, delta: float, seed: int) -> dict:
    """The paper's point (0.5, 0.05): circ-sense never recovers. Lead shift at l2 = 0.2: seed 2's proposed
    ties circ-sense in the sensory cut. Elsewhere every claim holds."""
    f = dict(GOOD)
    if (l1, l2) == (0.5, 0.05):
        f["circ-sense", "phase-shift"] = 12.0
    if delta > 1 and l2 == 0.2 and seed == 2:
        f["proposed", "sensory-cut"] = 15.0
    return f


def synthetic_table() -> pd.DataFrame:
    rows = []
    for l1 in (0.0, 0.5):
        for l2 in (0.05, 0.2):
            for delta in (0.5575, 1.6725):
                for seed in range(3):
                    for (arch, kind), value in finals(l1, l2, delta, seed).items():
                        training = dict(TRAINING)
                        if (l1, l2, seed) == (0.0, 0.2, 1) and arch == "proposed":
                            training["overlap_flexor_min"] = 0.994  # below the paper's 0.995
                        rows.append({"point": len(rows) // 2, "run": f"runs/{l1}-{l2}-{arch}-{seed}", L1: l1, L2: l2,
                                     DELTA: delta, "architecture": arch, "seed": seed, "gait": "tripod",
                                     "scenario": kind, "scenario_kind": kind, "status": "complete",
                                     "final_error": value + 0.1 * seed, "recovery_threshold": 5.0,
                                     "recovery_time": 30.0 if value < 5 else np.nan,
                                     "scenario_duration": 150.0, "t_shift": 44.6, **training})
    return pd.DataFrame(rows)


def test_study_groups_judge_each_claim_and_the_training():
    g = study_groups(synthetic_table()).set_index([L1, L2, DELTA, "seed"])
    assert len(g) == 2 * 2 * 2 * 3
    paper = g.xs((0.5, 0.05), level=[L1, L2])
    assert (paper["a"] == 1).all() and (paper["b"] == 0).all() and (paper["all"] == 0).all()
    assert g.loc[(0.0, 0.2, 1.6725, 2), "c"] == 0  # a tie in the sensory cut
    assert g.loc[(0.0, 0.2, 0.5575, 1), "c"] == 1 and g.loc[(0.0, 0.2, 0.5575, 1), "all"] == 0  # training out of bounds
    assert g.loc[(0.0, 0.05, 0.5575, 0), "all"] == 1
    assert g["all"].sum() == 24 - 6 - 2 - 2  # the paper's point, the untrained seed at both shifts, the ties (l1 0, 0.5)


def test_a_missing_run_counts_for_no_claim():
    table = synthetic_table()
    drop = (table[L1] == 0.0) & (table[L2] == 0.05) & (table["seed"] == 0) & (table["architecture"] == "circ-sense")
    table.loc[drop & (table["scenario_kind"] == "phase-shift"), "status"] = "diverged"
    g = study_groups(table).set_index([L1, L2, DELTA, "seed"])
    row = g.loc[(0.0, 0.05, 0.5575, 0)]
    assert row["a"] == 1 and np.isnan(row["b"]) and np.isnan(row["all"])


def test_plot_draws_fig10_from_a_csv_and_refuses_mixtures(tmp_path):
    synthetic_table().to_csv(tmp_path / "study.csv", index=False)
    runner = CliRunner()
    result = runner.invoke(app, ["plot", str(tmp_path / "study.csv")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "figures" / "fig10.png").stat().st_size > 10_000
    caption = (tmp_path / "figures" / "fig10.txt").read_text()
    assert "seeds 0, 1, 2 (36 trainings)" in caption and "paper's point (lambda1 = 0.5, lambda2 = 0.05)" in caption
    run = tmp_path / "run"
    run.mkdir()
    for args in (["plot", str(run), "--figure", "10"], ["plot", str(tmp_path / "study.csv"), "--figure", "8"],
                 ["plot", str(tmp_path / "study.csv"), str(run)]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2 and "Traceback" not in result.output, args
        assert "figure 10" in result.output, args
    synthetic_table().drop(columns=[L2]).to_csv(tmp_path / "other.csv", index=False)
    result = runner.invoke(app, ["plot", str(tmp_path / "other.csv")])
    assert result.exit_code == 2 and L2 in result.output and "other.csv" in result.output


def test_sweep_report_draws_fig10_for_a_synchronisation_sweep(tmp_path):
    import yaml

    from cpgctl.studies.sweep_report import write_report

    synthetic_table().to_parquet(tmp_path / "results.parquet")
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(
        {"name": "syn", "axes": {L1: [0.0, 0.5], L2: [0.05, 0.2], "architecture": ["self-sense", "circ-sense", "proposed"],
                                 DELTA: [0.5575, 1.6725]}}))
    text = write_report(tmp_path, by=[L1, L2]).read_text()
    assert "figures/fig10.png" in text and (tmp_path / "figures" / "fig10.png").is_file()
    (tmp_path / "figures" / "fig10.png").unlink()
    result = CliRunner().invoke(app, ["plot", str(tmp_path), "--format", "svg"])  # the sweep folder itself
    assert result.exit_code == 0 and (tmp_path / "figures" / "fig10.svg").is_file(), result.output
