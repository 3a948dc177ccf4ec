"""`cpgctl sweep`: a tiny sweep on the local Dask cluster and on a real scheduler with two workers,
resume, a failing point, validation, and the report's statistics and claims."""

import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from cpgctl.cli.app import app
from cpgctl.store.table import comparable
from cpgctl.studies.sweep import load_sweep, run_sweep
from cpgctl.analysis.statistics import CLAIMS, bootstrap_ci, claim_groups, claim_rates
from cpgctl.studies.sweep_report import write_report

TINY = """\
training: {duration: 6}
scenarios: [phase-shift, sensory-cut]
axes:
  architecture: [proposed, self-sense]
  scenario.delta: [0.279, 0.5575]
  scenario.duration: [8]
  scenario.t_shift: [3]
seeds: [0]
"""


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    sweep = load_sweep(write(root / "tiny.yaml", TINY))
    table = run_sweep(sweep, root / "local", workers=2, progress=False)
    return root, sweep, table


def test_tiny_sweep_one_row_per_point_and_scenario(tiny):
    root, sweep, table = tiny
    assert len(sweep.points) == 4
    read = pd.read_parquet(root / "local" / "results.parquet")
    assert len(read) == 8 and (read["status"] == "complete").all()
    assert set(read.groupby(["architecture", "scenario.delta"])["scenario_kind"].apply(tuple)) == \
        {("phase-shift", "sensory-cut")}
    for col in ("seed", "final_error", "recovery_time", "overlap_sensory_min", "net_speed", "straightness",
                "contact_phases_6", "wall_time", "train_status"):
        assert col in read, col
    assert np.isfinite(read["final_error"]).all()
    # the larger shift leaves the larger error after 5 s, for every architecture and scenario
    wide = read.pivot_table(index=["architecture", "scenario"], columns="scenario.delta", values="final_error")
    assert (wide[0.5575] > wide[0.279]).all()
    csv = pd.read_csv(root / "local" / "results.csv")
    assert np.allclose(csv["final_error"], read["final_error"])


def test_the_points_of_a_training_run_as_one_batch(tiny):
    """The two points (shifts) of each training, two scenarios each, ran as one batch: one wall time for all four."""
    _, _, table = tiny
    per_run = table.groupby("run")["wall_time"]
    assert per_run.size().eq(4).all() and per_run.nunique().eq(1).all()


def test_shared_training_is_trained_once(tiny):
    root, _, table = tiny
    folders = sorted((root / "local" / "runs").iterdir())
    assert len(folders) == 2  # two architectures; the two shifts share each training
    for folder in folders:
        logs = sorted(p.stem for p in folder.glob("*.h5"))
        assert logs == sorted(["train", "reference", "phase-shift-delta0.279-duration8-t_shift3",
                               "phase-shift-delta0.5575-duration8-t_shift3", "sensory-cut-delta0.279-duration8-t_shift3",
                               "sensory-cut-delta0.5575-duration8-t_shift3"])
    assert table.groupby("run")["train_wall_time"].nunique().eq(1).all()


def test_rerun_skips_complete_points(tiny):
    root, sweep, table = tiny
    logs = sorted((root / "local").glob("runs/*/*.h5"))
    before = {p: p.stat().st_mtime_ns for p in logs}
    again = run_sweep(sweep, root / "local", workers=1, progress=False)
    assert {p: p.stat().st_mtime_ns for p in logs} == before
    pd.testing.assert_frame_equal(again, table)  # wall times too: kept from the first run


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_same_table_on_a_dask_scheduler_with_two_workers(tiny):
    root, sweep, table = tiny
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    procs = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs += [subprocess.Popen([*dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                    "--local-directory", str(root / f"worker{i}")],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(2)]
        from distributed import Client

        with Client(address, timeout="20s") as client:
            client.wait_for_workers(2, timeout=60)
        remote = run_sweep(sweep, root / "remote", scheduler=address, progress=False)
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            proc.wait(timeout=30)
    pd.testing.assert_frame_equal(comparable(remote), comparable(table))


def test_interrupted_sweep_marks_logs_and_resumes(tmp_path):
    from cpgctl.store.log import read_status
    from cpgctl.store.runfolder import is_partial

    path = write(tmp_path / "long.yaml", "training: {duration: 200}\nscenarios: [phase-shift]\n"
                 "axes: {scenario.duration: [8], scenario.t_shift: [3]}\nseeds: [0]\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "cpgctl", "sweep", "run", str(path), "--out", str(out),
                             "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not list(out.glob("runs/*/train.running.h5")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=90)
    assert proc.returncode == 130 and "Traceback" not in err, err
    table = pd.read_parquet(out / "results.parquet")
    assert list(table["status"]) == ["interrupted"]
    (log,) = out.glob("runs/*/train.interrupted.h5")
    with h5py.File(log) as f:
        assert f.attrs["status"] == "interrupted"  # closed by its worker, not left 'running'
    resumed = run_sweep(load_sweep(path), out, workers=1, progress=False)
    assert list(resumed["status"]) == ["complete"]
    assert all(read_status(p) == "complete" for p in out.glob("runs/*/*.h5") if not is_partial(p))


def test_failing_and_diverging_points_are_recorded(tmp_path):
    broken = write(tmp_path / "broken.xml", "<mujoco><worldbody><body name='x'></worldbody></mujoco>")
    path = write(tmp_path / "faults.yaml", f"""\
training: {{duration: 6}}
scenarios: [phase-shift]
axes:
  robot.mjcf: [phantomx.xml, {broken}, phantomx.xml]
  robot.flip_tilt: [80, 80, 0.5]
  scenario.duration: [8]
  scenario.t_shift: [3]
zip: [[robot.mjcf, robot.flip_tilt]]
""")
    res = CliRunner().invoke(app, ["sweep", "run", str(path), "--out", str(tmp_path / "out"), "--workers", "2"])
    assert res.exit_code == 1, res.output
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    assert list(table["status"]) == ["complete", "failed", "diverged"]
    assert table["reason"][1].startswith("training: ") and "broken.xml': XML parse error" in table["reason"][1]
    assert table["reason"][2].startswith("training diverged")
    assert np.isfinite(table["final_error"][0]) and np.isnan(table["final_error"][1:]).all()
    # a rerun keeps the complete and the (deterministically) diverged training, retries the failed one
    logs = {p: p.stat().st_mtime_ns for p in (tmp_path / "out").glob("runs/*/*.h5")}
    run_sweep(load_sweep(path), tmp_path / "out", workers=2, progress=False)
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "out").glob("runs/*/*.h5")} == logs
    again = pd.read_parquet(tmp_path / "out" / "results.parquet")
    pd.testing.assert_frame_equal(comparable(again), comparable(table))


@pytest.mark.parametrize("text, field", [
    ("axes: {network.matsuoka.lambda3: [0]}", "axes.network.matsuoka.lambda3: unknown field"),
    ("axes: {network.matsuoka.lambda2: [0.1, -1]}", "axes.network.matsuoka.lambda2 = -1"),
    ("axes: {architecture: [proposed, nosuch]}", "architecture 'nosuch'"),
    ("axes: {scenario.delta: [0.1, 0.2], modulation.theta2: [0.1]}\nzip: [[scenario.delta, modulation.theta2]]", "zip[0]"),
    ("axes: {scenario.nosuch: [1]}", "axes.scenario.nosuch: unknown scenario field"),
    ("seeds: {start: 3, stop: 3}", "seeds"),
    ("sedes: [0]", "sedes: unknown key"),
    ("scenarios: [phase-shift, nosuch]", "scenarios[1]: scenario 'nosuch'"),
    ("axes: {scenario.t_shift: [3, 200]}", "axes.scenario.t_shift = 200: scenario: t_shift"),
])
def test_bad_sweep_file_is_one_line_before_anything_runs(tmp_path, text, field):
    path = write(tmp_path / "bad.yaml", text + "\n")
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["sweep", "run", str(path), "--out", str(out)])
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.stderr
    assert str(path) in lines[0] and field in lines[0], lines[0]
    assert not out.exists()


def test_seeds_as_count_range_and_zip_points(tmp_path):
    path = write(tmp_path / "s.yaml", "axes: {network.matsuoka.lambda1: [0, 0.5], network.matsuoka.lambda2: "
                 "[0.05, 0.2], modulation.theta2: [0.03, 0.04]}\nzip: [[network.matsuoka.lambda1, "
                 "network.matsuoka.lambda2]]\nseeds: {start: 2, stop: 4}\n")
    points = load_sweep(path).points
    assert len(points) == 2 * 2 * 2
    pairs = {(p.run.network.matsuoka.lambda1, p.run.network.matsuoka.lambda2) for p in points}
    assert pairs == {(0, 0.05), (0.5, 0.2)}
    assert sorted({p.run.training.seed for p in points}) == [2, 3]
    assert sorted({p.run.modulation.theta2 for p in points}) == [0.03, 0.04]
    write(path, "seeds: 3\n")
    assert [p.run.training.seed for p in load_sweep(path).points] == [0, 1, 2]


def test_a_01_sweep_file_reads_as_02(tmp_path, capsys):
    """A sweep file of 0.1 (a 0.1 robot name, an axis robot.<modulation field>, zipped) gives the points of its
    0.2 spelling: robot phantomx, modulation femur-peak, axis modulation.theta2; deprecation lines on stderr."""
    old = write(tmp_path / "old.yaml", "robot: phantomx-femur-peak\naxes: {robot.theta2: [0.03, 0.04], "
                "scenario.delta: [0.1, 0.2]}\nzip: [[robot.theta2, scenario.delta]]\n")
    new = write(tmp_path / "new.yaml", "robot: phantomx\nmodulation: femur-peak\naxes: {modulation.theta2: [0.03, "
                "0.04], scenario.delta: [0.1, 0.2]}\nzip: [[modulation.theta2, scenario.delta]]\n")
    a, b = load_sweep(old).points, load_sweep(new).points
    assert [(p.run, p.values, p.folder) for p in a] == [(p.run, p.values, p.folder) for p in b] and len(a) == 2
    assert a[0].run.modulation.name == "femur-peak" and "deprecated" in capsys.readouterr().err


# --------------------------------------------------------------------------- report
def test_bootstrap_ci_pinned():
    # two values: a resample is all-0 or all-10 with probability 1/4 each, so both ends are 2.5 % quantiles
    assert bootstrap_ci([0.0, 10.0]) == (0.0, 10.0)
    assert bootstrap_ci([3.0, 3.0, 3.0]) == (3.0, 3.0)
    assert all(np.isnan(bootstrap_ci([1.0, np.nan])))
    lo, hi = bootstrap_ci(np.arange(20.0))
    assert 5.9 < lo < 9.5 < hi < 13.1  # mean 9.5, standard error 1.29


def synthetic_table(finals: dict) -> pd.DataFrame:
    """Rows of a sweep over lambda1 and seeds: finals[(lambda1, seed)] = {(arch, kind): final error}."""
    rows = []
    for (lam, seed), errors in finals.items():
        for (arch, kind), value in errors.items():
            rows.append({"point": len(rows), "run": f"runs/{lam}-{arch}-{seed}", "network.matsuoka.lambda1": lam,
                         "architecture": arch, "seed": seed, "scenario": kind, "scenario_kind": kind,
                         "status": "complete", "reason": None, "final_error": value, "recovery_threshold": 5.0,
                         "recovery_time": 10.0 + seed if value < 5 else np.nan,
                         "train_status": "complete", "net_speed": 0.05 + 0.01 * seed})
    return pd.DataFrame(rows)


PAPER = {("self-sense", "phase-shift"): 20.0, ("circ-sense", "phase-shift"): 3.0, ("proposed", "phase-shift"): 1.0,
         ("self-sense", "sensory-cut"): 20.0, ("circ-sense", "sensory-cut"): 15.0, ("proposed", "sensory-cut"): 4.0}


def test_claims_per_cell():
    worse = {**PAPER, ("circ-sense", "phase-shift"): 6.0}  # circ-sense does not recover; proposed still lowest
    tie = {**PAPER, ("proposed", "sensory-cut"): 15.0}  # a tie is not 'lowest'
    table = synthetic_table({(0.0, 0): PAPER, (0.0, 1): worse, (0.5, 0): tie, (0.5, 1): PAPER})
    table.loc[(table["seed"] == 1) & (table["network.matsuoka.lambda1"] == 0.5)
              & (table["architecture"] == "proposed") & (table["scenario_kind"] == "phase-shift"), "status"] = "diverged"
    rates = claim_rates(claim_groups(table, ["network.matsuoka.lambda1", "architecture"]),
                        ["network.matsuoka.lambda1"]).set_index("network.matsuoka.lambda1")
    assert rates.loc[0.0, "circ_recovers_ps"] == 0.5 and rates.loc[0.0, "all_claims"] == 0.5
    assert rates.loc[0.0, "proposed_lowest_ps"] == 1.0
    assert rates.loc[0.5, "proposed_lowest_sc"] == 0.5 and rates.loc[0.5, "proposed_lowest_sc_n"] == 2
    assert rates.loc[0.5, "proposed_lowest_ps_n"] == 1  # the group with a diverged row does not count
    assert rates.loc[0.5, "all_claims"] == 0.0 and rates.loc[0.5, "all_claims_n"] == 1


def test_report_writes_markdown_heatmap_and_lines(tmp_path):
    finals = {(lam, seed): {k: v + seed + 10 * lam for k, v in PAPER.items()} for lam in (0.0, 0.5) for seed in (0, 1)}
    table = synthetic_table(finals)
    table["robot.theta2"] = np.where(table["seed"] == 0, 0.03, 0.04)
    table.to_parquet(tmp_path / "results.parquet")
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(
        {"name": "syn", "axes": {"network.matsuoka.lambda1": [0.0, 0.5], "robot.theta2": [0.03, 0.04],
                                 "architecture": ["self-sense", "circ-sense", "proposed"]}}))
    text = write_report(tmp_path).read_text()
    assert "| network.matsuoka.lambda1 | robot.theta2 | scenarios | phase-shift: self-sense fails" in text
    # lambda1 = 0.5, self-sense phase-shift: 25 and 26 over the seeds (one seed per theta2 cell)
    assert "| 0.5 | 0.04 | phase-shift | 26 [n/a, n/a] (1) |" in text
    for name in ("sweep-heatmap", "sweep-lines"):
        assert (tmp_path / "figures" / f"{name}.png").is_file()
        assert f"figures/{name}.png" in text and (tmp_path / "figures" / f"{name}.txt").read_text().strip() in text
    res = CliRunner().invoke(app, ["sweep", "report", str(tmp_path), "--by", "network.matsuoka.lambda1"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "report.md").read_text()
    assert "| 0.5 | phase-shift | 25.5 [25, 26] (2) |" in text
    assert "| 0.5 | proposed | 0.055 [0.05, 0.06] (2) |" in text  # one net speed per training, not per scenario
    assert "| 0 | phase-shift | 0/2 | 2/2 (10.5) | 2/2 (10.5) |" in text  # recovered (below 5 deg) on both seeds


def test_other_sweep_in_the_same_folder_is_refused(tiny):
    root, _, _ = tiny
    before = (root / "local" / "results.parquet").stat().st_mtime_ns
    other = write(root / "other.yaml", TINY.replace("seeds: [0]", "seeds: [1]"))
    res = CliRunner().invoke(app, ["sweep", "run", str(other), "--out", str(root / "local")])
    assert res.exit_code == 2 and len(res.stderr.strip().splitlines()) == 1
    assert "--force" in res.stderr and (root / "local" / "results.parquet").stat().st_mtime_ns == before


def test_report_of_a_folder_without_table_is_one_line(tmp_path):
    res = CliRunner().invoke(app, ["sweep", "report", str(tmp_path)])
    assert res.exit_code == 2 and res.stderr.count("\n") == 1 and "results.parquet: no such table" in res.stderr


def test_runs_are_logged_at_the_sweep_log_level(tiny):
    root, _, _ = tiny
    for log in (root / "local").glob("runs/*/*.h5"):
        with h5py.File(log) as f:
            assert f.attrs["log_level"] == "summary", log  # run_sweep's default


def test_bad_log_level_is_one_line(tmp_path):
    res = CliRunner().invoke(app, ["sweep", "run", "example", "--log", "most", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and res.stderr.strip() == "error: --log: must be one of full, compact, summary, got 'most'"


def test_claims_per_pair_of_scenarios_say_why_not(tmp_path):
    """[phase-shift, sensory-cut, phase-shift-lead]: the phase shift is judged with its sensory cut (same shift
    and duration), the lead shift alone (its phase-shift claims only); the report names what is missing."""
    lead = {("self-sense", "phase-shift"): 24.0, ("circ-sense", "phase-shift"): 17.0, ("proposed", "phase-shift"): 13.0}
    table = synthetic_table({(0.0, s): PAPER for s in (0, 1)})
    table = table.assign(delta=0.5575, t_shift=44.6, scenario_duration=150.0)
    extra = synthetic_table({(0.0, s): lead for s in (0, 1)}).assign(
        scenario="phase-shift-lead", delta=1.6725, t_shift=44.6, scenario_duration=600.0)
    table = pd.concat([table, extra], ignore_index=True).assign(point=lambda t: range(len(t)))
    table.loc[(table["architecture"] == "circ-sense") & (table["scenario"] == "sensory-cut")
              & (table["seed"] == 1), "status"] = "failed"
    groups = claim_groups(table, ["network.matsuoka.lambda1", "architecture"])
    assert sorted(groups["scenarios"].unique()) == ["phase-shift + sensory-cut", "phase-shift-lead"]
    rates = claim_rates(groups, ["scenarios"]).set_index("scenarios")
    assert rates.loc["phase-shift + sensory-cut", "all_claims"] == 1.0
    assert rates.loc["phase-shift + sensory-cut", "all_claims_n"] == 1  # seed 1 lacks circ-sense's sensory cut
    assert rates.loc["phase-shift-lead", "self_fails_ps"] == 1.0 and rates.loc["phase-shift-lead", "self_fails_ps_n"] == 2
    assert rates.loc["phase-shift-lead", "circ_recovers_ps"] == 0.0 and rates.loc["phase-shift-lead", "all_claims_n"] == 0
    why = groups.set_index(["scenarios", "seed"])["why"]
    assert pd.isna(why["phase-shift + sensory-cut", 0])
    assert why["phase-shift + sensory-cut", 1] == "missing: circ-sense sensory-cut (failed)"
    assert why["phase-shift-lead", 0] == "missing: no sensory-cut scenario with this shift and duration"
    # two phase shifts of the same shift and duration: ambiguous, and said so
    twin = table.assign(scenario=np.where(table["scenario"] == "phase-shift-lead", "phase-shift-twin", table["scenario"]),
                        delta=0.5575, scenario_duration=150.0)
    twins = claim_groups(twin, ["network.matsuoka.lambda1", "architecture"])
    assert len(twins) == 2 and twins[[c for c, _, _ in CLAIMS]].isna().all().all()
    assert twins["why"][0] == ("ambiguous: 2 phase-shift scenarios with this shift and duration (phase-shift, phase-shift-twin): "
                               "which to compare?")
    table.to_parquet(tmp_path / "results.parquet")
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump({"name": "pairs", "axes": {
        "network.matsuoka.lambda1": [0.0], "architecture": ["self-sense", "circ-sense", "proposed"]}}))
    text = write_report(tmp_path).read_text()
    assert "| phase-shift-lead | 1 | 0 | n/a | 1 | n/a | n/a | 0 |" in text, text
    assert "| phase-shift-lead | missing: no sensory-cut scenario with this shift and duration | 2 |" in text
    assert "| phase-shift + sensory-cut | missing: circ-sense sensory-cut (failed) | 1 |" in text


FELL = """\
training: {duration: 4}
scenarios: [leg-damage]
axes:
  robot.flip_tilt: [8]
  scenario.duration: [6]
  scenario.damage: [{leg: 3, mode: limp, t_damage: 1.0}]
seeds: [0]
"""


def test_a_run_that_fell_is_a_result_a_rerun_keeps(tmp_path):
    """Issue 24.1: a scenario whose robot falls is deterministic, so its diverged log is a result: a rerun keeps it
    while its config and code fingerprint are those of now; an interrupted log, or one made by other code, is redone."""
    from cpgctl.studies.sweep import folder_task

    path = write(tmp_path / "fell.yaml", FELL)
    out = tmp_path / "out"
    table = run_sweep(load_sweep(path), out, workers=1, progress=False)
    assert list(table["status"]) == ["diverged"] and table["reason"][0].startswith("leg-damage")
    (fell,) = out.glob("runs/*/leg-damage*.diverged.h5")
    logs = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/*.h5")}
    again = run_sweep(load_sweep(path), out, workers=1, progress=False)
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/*/*.h5")} == logs  # nothing simulated
    pd.testing.assert_frame_equal(comparable(again), comparable(table))

    (point,) = load_sweep(path).points
    scenarios = [[sc.model_dump(mode="json") for _, sc in point.scenarios]]
    trained = {"status": "complete", "reason": None}

    def rerun() -> dict:
        ((row,),) = [p["scenarios"] for p in folder_task(scenarios, str(fell.parent), trained, None)]
        return row

    assert rerun()["kept"] and fell.stat().st_mtime_ns == logs[fell]
    with h5py.File(fell, "r+") as f:  # as if the code had changed since it fell
        f.attrs["reference_fingerprint"] = "0" * 64
    row = rerun()
    assert not row.get("kept") and row["status"] == "diverged" and fell.stat().st_mtime_ns != logs[fell]
    interrupted = fell.with_name(fell.name.replace(".diverged", ".interrupted"))
    fell.rename(interrupted)
    with h5py.File(interrupted, "r+") as f:
        f.attrs["status"] = "interrupted"
    row = rerun()
    assert not row.get("kept") and row["status"] == "diverged" and fell.is_file()  # made again, and fell again
