"""The public API (cpgctl.api, exported from cpgctl): light import, labelled arrays, the CLI's messages and guarantees."""

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import cpgctl
from cpgctl import api
from cpgctl.cli.app import app
from cpgctl.config import ConfigError, LEGS, joint_names, sensor_names
from cpgctl.store.log import LogError
from cpgctl.store.runfolder import RunExists
from cpgctl.store.table import write_table
from helpers import copy_run

ROOT = Path(__file__).resolve().parents[1]
T_SHIFT, DURATION = 2.0, 5.0


@pytest.fixture(scope="module")
def trained(trained_run):  # the shared 4 s training, seed 0 (tests/conftest.py): its folder holds train.h5 only
    return trained_run


@pytest.fixture(scope="module")
def shifted(shifted_run):  # the shared phase shift (T_SHIFT, DURATION) of a copy of it: train, reference, phase-shift
    return shifted_run


def cli_error(args: list[str]) -> str:
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    return res.stderr.strip()


def test_import_is_light_and_exports_are_lazy():
    code = ("import sys, cpgctl; heavy = [m for m in ('mujoco', 'numba', 'xarray', 'dask', 'h5py') if m in sys.modules]; "
            "assert not heavy, heavy; assert cpgctl.__version__; assert 'open_run' in dir(cpgctl); "
            "cpgctl.open_run; assert 'mujoco' not in sys.modules and 'numba' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
    with pytest.raises(AttributeError):
        cpgctl.no_such_name  # noqa: B018
    from cpgctl import compiled  # a subpackage is still found by name

    assert compiled.__name__ == "cpgctl.compiled"


def test_every_public_name_has_a_docstring_and_a_line_in_docs():
    page = (ROOT / "docs" / "api.md").read_text()
    assert set(cpgctl._API) == set(api.__all__)
    for name in api.__all__:
        obj = getattr(cpgctl, name)
        assert obj is getattr(api, name)
        if callable(obj):
            assert obj.__doc__ and obj.__doc__.strip(), name
        assert f"`{name}" in page, f"docs/api.md does not list {name}"
    for cls in (api.Run, api.SweepFolder, api.TrainResult, api.ScenarioResult):
        for member, value in vars(cls).items():
            if not member.startswith("_") and (callable(value) or isinstance(value, property)):
                assert value.__doc__, f"{cls.__name__}.{member}"


def test_one_exception_type_for_every_user_error():
    for error in (ConfigError, LogError, RunExists):
        assert issubclass(error, cpgctl.CpgctlError)
    from cpgctl.studies.sweep import SweepError

    assert issubclass(SweepError, cpgctl.CpgctlError)


def test_train_result_and_run(trained):
    assert trained.path == trained.folder / "train.h5" and trained.steps == 400 and trained.seconds == pytest.approx(4.0)
    assert trained.summary is not None and trained.config.gait.name == "tripod"
    run = trained.run
    assert run.logs == ["train"] and "train" in run and run.status() == "complete"
    assert run.config == trained.config
    assert run.summary().to_json() == trained.summary.to_json()


def test_train_dataset_is_labelled_and_lazy(trained):
    import dask.array as da

    ds = cpgctl.open_run(trained.folder).train
    with h5py.File(trained.path) as f:
        time, p, y, contact = f["time"][:], f["control/p"][:], f["sensory_cpg/y"][:], f["robot/contact"][:]
        steps, sensory_m = f["weights/step"][:], f["weights/sensory_m"][:]
    assert isinstance(ds.control_p.data, da.Array)  # nothing read until asked for
    np.testing.assert_array_equal(ds.time.values, time)
    assert ds.time.attrs["units"] == "s" and ds.time.values[1] == pytest.approx(0.01)
    assert list(ds.joint.values) == joint_names() and list(ds.sensor.values) == sensor_names()
    assert list(ds.leg.values) == list(LEGS) and list(ds.cpg_state.values) == ["u1", "u2", "v1", "v2"]
    assert list(ds.joint_index.values) == list(range(12)) and list(ds.sensor_index.values) == list(range(18))
    # labels pick the schema's index order: femur(3) is joint 8, desc(2) sensor 7, v1 the CPG's third state
    np.testing.assert_array_equal(ds.control_p.sel(joint="femur(3)").values, p[:, 8])
    np.testing.assert_array_equal(ds.sensory_cpg_y.sel(sensor="desc(2)", cpg_state="v1").values, y[:, 7, 2])
    np.testing.assert_array_equal(ds.robot_contact.sel(leg=5).values, contact[:, 4])
    np.testing.assert_array_equal(ds.weight_step.values, steps)
    np.testing.assert_allclose(ds.weight_time.values, steps * 0.01)
    np.testing.assert_array_equal(ds.weights_sensory_m.sel(sensor="back(6)", joint="coxa(2)").values, sensory_m[:, 17, 1])
    assert ds.control_p.attrs["units"] == "deg" and ds.control_p.attrs["log_name"] == "control/p"
    assert ds.control_p.sel(time=slice(1.0, 1.995)).shape == (100, 12)
    assert ds.attrs["kind"] == "train" and ds.attrs["seed"] == 0 and ds.attrs["name"] == "train"


def test_scenario_dataset_has_the_onset(trained, shifted):
    assert shifted.status == "complete" and shifted.path == shifted.folder / "phase-shift.h5"
    run = cpgctl.open_run(shifted.folder)
    assert run.logs == ["phase-shift", "reference", "train"]
    ds = run["phase-shift"]
    assert ds.attrs["onset"] == T_SHIFT and ds.sizes["time"] == 500
    with h5py.File(shifted.path) as f:
        error = f["evaluation/error"][:]
    np.testing.assert_array_equal(ds.evaluation_error.values, error)
    assert float(ds.evaluation_error.sel(time=slice(0, T_SHIFT - 0.01)).max()) == 0.0  # the replay equals the run
    assert run.summary("phase-shift").final_error == shifted.summary.final_error
    assert "onset" not in run["reference"].attrs
    assert run["phase-shift"] is ds  # opened once per file version


def test_cli_prints_what_the_api_returns(trained, shifted, tmp_path):
    res = CliRunner().invoke(app, ["train", "--seed", "0", "--duration", "4", "--out", str(tmp_path / "cli")])
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines() == [f"wrote {tmp_path / 'cli' / 'train.h5'} (complete, 400 steps)", *trained.lines()]
    res = CliRunner().invoke(app, ["evaluate", "phase-shift", "--run", str(tmp_path / "cli"), "--t-shift", str(T_SHIFT),
                                   "--duration", str(DURATION)])
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[1:] == shifted.lines()


def _same_file(path: Path):
    stat = path.stat()
    return stat.st_ino, stat.st_mtime_ns, stat.st_size


@pytest.mark.parametrize("call, args", [
    (lambda tmp: cpgctl.train(gait="no-such-gait", out=tmp / "x", progress=False), ["train", "--gait", "no-such-gait"]),
    (lambda tmp: cpgctl.train(duration=-1, out=tmp / "x", progress=False), ["train", "--duration", "-1"]),
    (lambda tmp: cpgctl.train(log="most", out=tmp / "x", progress=False), ["train", "--log", "most"]),
    (lambda tmp: cpgctl.evaluate(tmp / "missing", "phase-shift", progress=False),
     ["evaluate", "phase-shift", "--run", "{tmp}/missing"]),
    (lambda tmp: cpgctl.export(tmp / "missing"), ["export", "{tmp}/missing"]),
])
def test_bad_input_raises_the_cli_line(tmp_path, call, args):
    with pytest.raises(cpgctl.CpgctlError) as err:
        call(tmp_path)
    message = str(err.value)
    assert "\n" not in message
    assert cli_error([a.format(tmp=tmp_path) for a in args]) == f"error: {message}"
    assert not (tmp_path / "x").exists() and not (tmp_path / "missing").exists()  # nothing written


def test_impossible_scenario_value_and_existing_results_are_refused(trained, shifted):
    folder = shifted.folder  # the training and its phase shift
    logs = {p: _same_file(p) for f in (trained.folder, folder) for p in f.glob("*.h5")}
    with pytest.raises(cpgctl.CpgctlError) as err:
        cpgctl.evaluate(trained, "phase-shift", delta=99.0, progress=False)
    assert "delta: must be in [0, 2.23) s" in str(err.value)
    assert cli_error(["evaluate", "phase-shift", "--run", str(trained.folder), "--delta", "99"]) == f"error: {err.value}"
    with pytest.raises(RunExists) as err:
        cpgctl.train(seed=0, duration=4, out=folder, progress=False)
    assert str(err.value) == f"{folder / 'train.h5'} exists (status complete); use --force to replace it"
    with pytest.raises(RunExists):
        cpgctl.evaluate(folder, "phase-shift", t_shift=T_SHIFT, duration=DURATION, progress=False)
    with pytest.raises(cpgctl.CpgctlError, match="kind 'sideways'"):
        cpgctl.evaluate(folder, "sideways", progress=False)
    with pytest.raises(cpgctl.CpgctlError, match="RunConfig is resolved already; give seed"):
        cpgctl.train(config=trained.config, seed=1, out=folder / "other", progress=False)
    assert {p: _same_file(p) for f in (trained.folder, folder) for p in f.glob("*.h5")} == logs  # nothing replaced, added


def test_open_run_errors_are_one_line(tmp_path, shifted):
    with pytest.raises(cpgctl.CpgctlError, match="no such run folder"):
        cpgctl.open_run(tmp_path / "nope")
    (tmp_path / "file").write_text("x")
    with pytest.raises(cpgctl.CpgctlError, match="is a file, not a run folder"):
        cpgctl.open_run(tmp_path / "file")
    with pytest.raises(cpgctl.CpgctlError, match="no log in it"):
        cpgctl.open_run(tmp_path)
    with pytest.raises(cpgctl.CpgctlError, match=r"sensory-cut.h5: no such log \(logs in .*: phase-shift, reference, train\)"):
        cpgctl.open_run(shifted.folder)["sensory-cut"]


def test_progress_callable_gets_the_steps(tmp_path):
    seen = []

    def factory(total, desc):
        seen.append((total, desc))
        return lambda t: seen.append(t)

    result = cpgctl.train(seed=1, duration=2.5, out=tmp_path / "p", progress=factory, log="summary")
    assert result.status == "complete"
    assert seen[0] == (250, "train tripod/proposed seed 1") and seen[-1] == 249
    with pytest.raises(cpgctl.CpgctlError, match="progress: must be"):
        cpgctl.train(seed=1, duration=2.5, out=tmp_path / "q", progress="yes")
    assert not (tmp_path / "q").exists()


def test_sweep_table_opens_typed(tmp_path):
    rows = [{"point": 0, "run": "runs/a", "gait": "tripod", "architecture": "proposed", "scenario": "phase-shift",
             "status": "complete", "reason": None, "final_error": 1.5, "recovery_time": None, "steps_cleanly": True,
             "scenario.delta": 0.5575, "host": "h"},
            {"point": 1, "run": "runs/b", "gait": "tripod", "architecture": "self-sense", "scenario": "phase-shift",
             "status": "failed", "reason": "robot model missing", "final_error": float("nan"), "recovery_time": 3.0,
             "steps_cleanly": None, "scenario.delta": 0.279, "host": None}]
    write_table(rows, tmp_path)
    table = cpgctl.open_sweep(tmp_path).table
    assert table["point"].dtype == np.int64 and table["final_error"].dtype == np.float64
    assert table["recovery_time"].dtype == np.float64 and np.isnan(table["recovery_time"][0])
    assert table["steps_cleanly"].dtype == "boolean" and table["steps_cleanly"].isna()[1]
    assert table["reason"].dtype == "string" and table["run"].dtype == "string"
    assert isinstance(table["status"].dtype, pd.CategoricalDtype) and set(table["status"].cat.categories) == {"complete", "failed"}
    assert table["host"].isna()[1]
    (tmp_path / "empty").mkdir()
    with pytest.raises(cpgctl.CpgctlError, match="results.parquet: no such table"):
        cpgctl.open_sweep(tmp_path / "empty")
    with pytest.raises(cpgctl.CpgctlError, match="no such sweep folder"):
        cpgctl.open_sweep(tmp_path / "nope")


@pytest.mark.parametrize("kwargs, message", [
    ({"workers": 0}, "--workers: must be >= 1, got 0"),
    ({"log": "most"}, "--log: must be one of full, compact, summary, got 'most'"),
    ({"workers": 1, "scheduler": "tcp://127.0.0.1:1"}, "--workers: sizes the local cluster only"),
])
def test_sweep_bad_options_write_nothing(tmp_path, kwargs, message):
    spec = tmp_path / "s.yaml"
    spec.write_text("training: {duration: 2}\nscenarios: [phase-shift]\nseeds: [0]\n")
    with pytest.raises(cpgctl.CpgctlError) as err:
        cpgctl.sweep(spec, tmp_path / "out", progress=False, **kwargs)
    assert str(err.value).startswith(message)
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_sweep_runs_and_opens(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("training: {duration: 3}\nscenarios: [phase-shift]\n"
                    "axes: {scenario.duration: [4], scenario.t_shift: [2]}\nseeds: [0]\n")
    folder = cpgctl.sweep(spec, tmp_path / "out", workers=1, progress=False)
    table = folder.table
    assert len(table) == 1 and table["status"][0] == "complete" and table["final_error"].dtype == np.float64
    assert table["reason"].dtype == "string" and table["reason"].isna().all()  # no point failed: text all the same
    run = folder.run(0)
    assert run["train"].sizes["time"] == 300
    assert folder.run(table.iloc[0]).folder == run.folder


def test_interrupted_training_keeps_its_log_and_the_earlier_result(trained, tmp_path):
    """Ctrl-C in a notebook (KeyboardInterrupt, here raised by the progress callback): the log so far is kept as
    train.interrupted.h5, readable as a Dataset, and the complete train.h5 beside it is left as it was."""
    folder = copy_run(trained.folder, tmp_path / "run")
    before = _same_file(folder / "train.h5")

    def factory(total, desc):
        def update(t):
            if t >= 150:
                raise KeyboardInterrupt

        return update

    with pytest.raises(KeyboardInterrupt):
        cpgctl.train(seed=0, duration=4, out=folder, force=True, progress=factory)
    assert _same_file(folder / "train.h5") == before
    run = cpgctl.open_run(folder)
    assert "train.interrupted" in run.logs and run.status("train.interrupted") == "interrupted"
    partial = run["train.interrupted"]
    assert partial.attrs["status"] == "interrupted" and 0 < partial.sizes["time"] < 400
    assert np.isfinite(partial.control_p.values).all()


def test_train_many_trains_each_folder_and_refuses_an_existing_result(tmp_path):
    runs = [(cpgctl.load_config(seed=s, duration=2.5), tmp_path / f"s{s}") for s in (0, 1)]
    seen = []

    def factory(total, desc):
        seen.append((total, desc))
        return lambda t: seen.append(t)

    results = cpgctl.train_many(runs, log="summary", progress=factory, nthread=1)
    assert seen[0] == (250, "train 2 runs") and seen[1] == 0 and seen[-1] == 249  # one batch of two
    assert seen[1:] == sorted(seen[1:])
    counted = []
    running = api._Running(counted.append)  # batch after batch (16 runs each): one count, never back
    for t in [0, 1, 2, 0, 1]:
        running(t)
    assert counted == [0, 1, 2, 3, 4]
    assert [r.folder for r in results] == [tmp_path / "s0", tmp_path / "s1"]
    for (run, folder), r in zip(runs, results):
        assert r.status == "complete" and r.steps == 250 and r.path == folder / "train.h5" and r.config == run
        assert cpgctl.open_run(folder).summary().to_json() == r.summary.to_json()
    assert results[0].summary.to_json() != results[1].summary.to_json()  # each run its own seed
    before = _same_file(tmp_path / "s1" / "train.h5")
    again = [(runs[0][0], tmp_path / "s2"), runs[1]]
    with pytest.raises(cpgctl.CpgctlError, match=r"s1/train.h5 exists; use --force to replace it"):
        cpgctl.train_many(again, progress=False)
    assert not (tmp_path / "s2").exists() and _same_file(tmp_path / "s1" / "train.h5") == before
    with pytest.raises(cpgctl.CpgctlError, match=r"runs\[0\]: must be a \(RunConfig, run folder\) pair"):
        cpgctl.train_many([("tripod", tmp_path / "s3")], progress=False)
    with pytest.raises(cpgctl.CpgctlError, match="--log: must be one of"):
        cpgctl.train_many(again, log="most", progress=False)


def test_metrics_give_the_scenario_summary(shifted):
    s = shifted.summary
    with h5py.File(shifted.path) as f:
        p, target = f["control/p"][()].astype(float), f["evaluation/p_ref_shifted"][()]
        time, err = f["time"][()], f["evaluation/error"][()]
        period = json.loads(f.attrs["config"])["gait"]["period"]
    e = cpgctl.pose_error(p, target, [3, 4, 5, 6])  # the shipped phase shift's error legs
    np.testing.assert_allclose(e, err, rtol=1e-5, atol=1e-5)
    after = time >= T_SHIFT - 1e-9
    assert cpgctl.mean_last(e[after], time[after], cpgctl.FINAL_WINDOW) == pytest.approx(s.final_error, rel=1e-4)
    assert cpgctl.recovery_time(err, time, T_SHIFT, 5.0, period=period) == pytest.approx(s.recovery_time, nan_ok=True)
    assert cpgctl.pose_error(p, target, [6]).shape == time.shape
    with pytest.raises(cpgctl.CpgctlError, match=r"legs: must be legs 1-6, got \[7\]"):
        cpgctl.pose_error(p, target, [7])
    step = np.r_[np.full(10, 9.0), np.zeros(10)]
    assert cpgctl.recovery_time(step, np.arange(20.0), 2.0, 5.0) == pytest.approx(8.0)  # below from t = 10 s


def test_claims_bounds_and_helpers():
    assert set(cpgctl.PAPER_OVERLAP) == {"sensory", "extensor", "flexor"} and cpgctl.PAPER_OVERLAP["sensory"][0] == 0.917
    final = {("self-sense", "phase-shift"): 12.0, ("circ-sense", "phase-shift"): 3.0, ("proposed", "phase-shift"): 1.0,
             ("self-sense", "sensory-cut"): 9.0, ("circ-sense", "sensory-cut"): 8.0, ("proposed", "sensory-cut"): 2.0}
    th = {"phase-shift": 5.0, "sensory-cut": 5.0}
    assert all(cpgctl.synchronisation_claims(final, th).values())
    tie = final | {("circ-sense", "sensory-cut"): 2.0}
    assert cpgctl.lowest_error(tie, "sensory-cut") is None and cpgctl.lowest_error(tie, "phase-shift") == "proposed"
    assert not cpgctl.synchronisation_claims(tie, th)["proposed_lowest_sc"]
    assert cpgctl.training_ok(0.92, 0.996, 0.996, 0.08, 0.9, 10.0, 170.0)
    assert not cpgctl.training_ok(0.90, 0.996, 0.996, 0.08, 0.9, 10.0, 170.0)  # sensory overlap below the paper's
    roll, pitch = cpgctl.roll_pitch_deg(np.array([[1.0, 0, 0, 0], [np.cos(0.1), 0, np.sin(0.1), 0]]))
    np.testing.assert_allclose(roll, [0, 0], atol=1e-9)
    np.testing.assert_allclose(pitch, [0, np.degrees(0.2)])
    dt, t = 0.01, np.arange(0, 20, 0.01)
    y = np.zeros((len(t), 2, 4))
    y[:, 0, 1], y[:, 1, 1] = np.sin(2 * np.pi * t / 2.0), np.sin(2 * np.pi * t / 2.5)  # u2; u1 = 0
    np.testing.assert_allclose(cpgctl.cpg_periods(y, dt), [2.0, 2.5], rtol=1e-3)


def test_robustness_table_helpers(tmp_path):
    rows = [{"point": 0, "seed": seed, "architecture": arch, "network": "paper", "scenario": "slope",
             "scenario_kind": "slope", "status": "complete", "robustness_speed_retained": 0.5 + 0.1 * seed,
             "robustness_fell": seed == 2, "robustness_gait_phase_error_all_legs": 10.0,
             "robustness_coherence": 0.9} for seed in range(3) for arch in ("proposed", "self-sense")]
    table = cpgctl.robustness_table(pd.DataFrame(rows))
    assert set(table["controller"]) == {"proposed", "self-sense"} and len(table) == 6
    stats = cpgctl.robustness_stats(table)
    assert set(stats["n"]) == {3}
    assert cpgctl.robustness_controllers(stats["controller"]) == ["self-sense", "proposed"]  # the paper's order
    assert cpgctl.robustness_controllers(["proposed + issue-12 network", "proposed"]) == [
        "proposed", "proposed + issue-12 network"]
    path = cpgctl.figure_11(table, tmp_path / "figures")
    assert path == tmp_path / "figures" / "fig11.png" and path.stat().st_size > 0
