"""Synchronisation scenarios (protocol §7): protocol, logs, reuse of the reference, CLI errors."""

import json
import re

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from cpgctl.analysis import metrics
from cpgctl.cli.app import app
from cpgctl.config import ConfigError
from cpgctl.engine.evaluate import (
    REFERENCE_LOG,
    ScenarioSummary,
    compare_table,
    cut_sensor_indices,
    evaluate,
    format_scenario_summary,
    leg_joints,
)
from cpgctl.store.log import LogError, load_arrays
from cpgctl.engine.train import RunExists
from helpers import copy_run

T_SHIFT, DURATION, DT = 2.0, 5.0, 0.01
N0 = int(round(T_SHIFT / DT))
SCEN = dict(t_shift=T_SHIFT, duration=DURATION)


@pytest.fixture(scope="module")
def run_dir(evaluated_run):  # the shared 4 s training with both scenarios of SCEN (tests/conftest.py); read-only
    return evaluated_run.folder


@pytest.fixture(scope="module")
def phase_shift(shifted_run):  # the shared phase shift (SCEN), the first scenario of its folder
    return shifted_run


@pytest.fixture(scope="module")
def sensory_cut(evaluated_run):  # the shared sensory cut (SCEN), made after the phase shift: reuses its reference
    return evaluated_run


def read(path, names):
    arrays, attrs = load_arrays(path, names)
    return arrays, attrs


def test_helpers_index_order():
    assert leg_joints([1, 2]) == [0, 1, 6, 7]
    assert cut_sensor_indices([6]) == [5, 11, 17]


def test_phase_shift_log_and_error(phase_shift, run_dir):
    assert phase_shift.path == phase_shift.folder / "phase-shift.h5"
    assert phase_shift.status == "complete"
    arrays, attrs = read(phase_shift.path, ["time", "control/p", "evaluation/error", "evaluation/p_ref_shifted"])
    n = int(round(DURATION / DT))
    assert attrs["kind"] == "phase-shift" and attrs["status"] == "complete"
    assert attrs["t_shift"] == T_SHIFT and attrs["delta"] == pytest.approx(0.5575)
    assert list(attrs["forced_legs"]) == [1, 2] and list(attrs["error_legs"]) == [3, 4, 5, 6]
    assert len(attrs["cut_legs"]) == 0
    with h5py.File(run_dir / "train.h5", "r") as f:
        assert attrs["config"] == f.attrs["config"] and attrs["seed"] == f.attrs["seed"]
    with h5py.File(phase_shift.path, "r") as f:
        assert "weights" not in f and "sensors/x" in f and "robot/base_pos" in f
    err = arrays["evaluation/error"]
    assert err.shape == (n,) and arrays["evaluation/p_ref_shifted"].shape == (n, 12)
    assert np.abs(err[:N0]).max() < 1e-6  # ~0 before t_shift by construction
    assert err[N0:].max() > 1.0  # the shift is visible to the controlled legs
    # evaluation/error is the protocol §7 pose error against the reference Delta = 0.5575 s = 56 rows earlier
    ref, _ = read(run_dir / REFERENCE_LOG, ["control/p"])
    shifted = ref["control/p"][:n].copy()
    shifted[N0:] = ref["control/p"][N0 - 56 : n - 56]
    np.testing.assert_array_equal(shifted, arrays["evaluation/p_ref_shifted"])
    np.testing.assert_allclose(err, metrics.pose_error(arrays["control/p"], shifted, leg_joints([3, 4, 5, 6])))


def test_forced_legs_replay_shifted_reference(phase_shift):
    arrays, _ = read(phase_shift.path, ["control/p", "evaluation/p_ref_shifted"])
    forced = leg_joints([1, 2])
    p, target = arrays["control/p"], arrays["evaluation/p_ref_shifted"]
    assert p.dtype == np.float64
    np.testing.assert_array_equal(p[:, forced], target[:, forced])
    # and after t_shift that is really the reference Delta earlier
    n = metrics.shift_steps(0.5575, DT)
    assert np.abs(target[N0 + 5:, forced] - target[N0 + 5 - n:-n, forced]).max() > 1.0


def test_summary(phase_shift):
    s = phase_shift.summary
    with h5py.File(phase_shift.path, "r") as f:
        assert ScenarioSummary.from_json(f.attrs["summary"]).to_json() == s.to_json()
    assert s.architecture == "proposed" and s.gait == "tripod" and s.seed == 0
    assert s.pre_shift_error < 1e-6
    assert np.isfinite(s.final_error)
    arrays, attrs = read(phase_shift.path, ["time", "evaluation/error"])
    err, time = arrays["evaluation/error"], arrays["time"]
    period = json.loads(attrs["config"])["gait"]["period"]
    assert s.recovery_time == pytest.approx(  # recovery judged on the cycle RMS
        metrics.cycle_recovery_time(err, time, T_SHIFT, attrs["recovery_threshold"], period), nan_ok=True)
    last = (time >= time[-1] - metrics.FINAL_WINDOW) & (np.arange(len(time)) >= N0)  # after the shift only
    assert s.final_error == pytest.approx(err[last].mean())
    lines = format_scenario_summary(s)
    assert 2 <= len(lines) <= 3 and all("\n" not in line for line in lines)


def test_summary_lines_leave_out_an_undefined_pre_shift_error(phase_shift):
    from dataclasses import replace

    s = phase_shift.summary
    assert "before the shift" in format_scenario_summary(s)[1]
    fell = {"fell": True, "fall_time": 30.0, "onset": 0.0, "min_torso_height": 0.02}  # a robustness run from t = 0
    lines = format_scenario_summary(replace(s, pre_shift_error=float("nan"), robustness=fell))
    assert not any("before the" in line or "shift nan" in line for line in lines)
    assert "before the onset 0.5" in format_scenario_summary(replace(s, pre_shift_error=0.5, robustness=fell))[-1]


def test_sensory_cut_zeroes_leg6_after_shift(sensory_cut):
    arrays, attrs = read(sensory_cut.path, ["sensors/x", "control/p", "evaluation/error", "evaluation/p_ref_shifted"])
    assert attrs["kind"] == "sensory-cut" and list(attrs["cut_legs"]) == [6]
    x = arrays["sensors/x"]
    cut = [5, 11, 17]  # touch(6), desc(6), back(6)
    assert (x[N0:, cut] == 0).all()
    assert x[:N0, cut].any(axis=0).any()  # leg 6 senses something before the cut
    assert x[N0:, [i for i in range(18) if i not in cut]].any()  # the others still sense
    assert np.abs(arrays["evaluation/error"][:N0]).max() < 1e-6
    forced = leg_joints([1, 2])
    np.testing.assert_array_equal(arrays["control/p"][:, forced], arrays["evaluation/p_ref_shifted"][:, forced])


def test_reference_reused(run_dir, phase_shift, sensory_cut, tmp_path):
    run_dir = copy_run(run_dir, tmp_path / "run")  # forced scenarios below: on a copy of the shared run
    ref = run_dir / REFERENCE_LOG
    assert not phase_shift.reference_reused
    assert sensory_cut.reference_reused
    with h5py.File(ref, "r") as f:
        created, steps, kind = f.attrs["created"], f.attrs["steps"], f.attrs["kind"]
    assert kind == "reference" and steps == int(round(DURATION / DT))
    mtime = ref.stat().st_mtime_ns
    again = evaluate(run_dir, "phase-shift", force=True, t_shift=T_SHIFT, duration=DURATION - 1.0)
    assert again.reference_reused and ref.stat().st_mtime_ns == mtime
    with h5py.File(ref, "r") as f:
        assert f.attrs["created"] == created
    evaluate(run_dir, "phase-shift", force=True, **SCEN)  # the scenario with the full duration again
    assert ref.stat().st_mtime_ns == mtime


def _scenario_file(tmp_path, kind, name):
    """A scenario YAML of ``kind`` (the default log path is DIR/<kind>.h5, so use a copy of the run)."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"name: {name}\nkind: {kind}\nt_shift: {T_SHIFT}\nduration: {DURATION}\n")
    return str(path)


@pytest.fixture
def run_copy(run_dir, tmp_path):
    return copy_run(run_dir, tmp_path / "copy", drop=("phase-shift.h5", "sensory-cut.h5"))


def test_delta_zero_on_copy(run_copy, tmp_path):
    r = evaluate(run_copy, "phase-shift", delta=0.0, scenario=_scenario_file(tmp_path, "phase-shift", "d0"))
    assert r.reference_reused  # copied along with the run
    err, _ = read(r.path, ["evaluation/error"])
    assert np.abs(err["evaluation/error"]).max() < 1e-6
    assert r.summary.recovery_time == 0.0 and r.summary.final_error < 1e-6


def test_no_overwrite_without_force(phase_shift, run_dir):
    with pytest.raises(RunExists):
        evaluate(run_dir, "phase-shift", **SCEN)
    runner = CliRunner()
    res = runner.invoke(app, ["evaluate", "phase-shift", "--run", str(run_dir), "--t-shift", "2", "--duration", "5"])
    assert res.exit_code == 2  # a user mistake, not a crash (exit 1)
    assert "--force" in res.output and "Traceback" not in res.output


def test_missing_train_log_cli(tmp_path):
    runner = CliRunner()
    empty = tmp_path / "empty"
    empty.mkdir()
    res = runner.invoke(app, ["evaluate", "phase-shift", "--run", str(empty)])
    assert res.exit_code == 2  # a user mistake, not a crash (exit 1)
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "train.h5" in lines[0]
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
    with pytest.raises(LogError, match=re.escape(str(empty / "train.h5"))):
        evaluate(empty, "sensory-cut")


def test_incomplete_train_log(run_copy):
    with h5py.File(run_copy / "train.h5", "a") as f:
        f.attrs["status"] = "interrupted"
    with pytest.raises(LogError) as info:
        evaluate(run_copy, "phase-shift", **SCEN)
    assert "\n" not in str(info.value) and "train.h5" in str(info.value)


def test_scenario_overrides_validated(run_dir):
    with pytest.raises(ConfigError):
        evaluate(run_dir, "phase-shift", t_shift=10.0, duration=5.0)
    with pytest.raises(ConfigError):
        evaluate(run_dir, "phase-shift", scenario="sensory-cut")


def test_compare_table(run_dir, phase_shift, sensory_cut, tmp_path):
    table = compare_table([run_dir])
    assert list(table["scenario"]) == ["phase-shift", "sensory-cut"]
    assert {"final_error", "recovery_time", "pre_shift_error", "architecture", "gait", "seed"} <= set(table.columns)
    assert (table["pre_shift_error"] < 1e-6).all()
    runner = CliRunner()
    res = runner.invoke(app, ["evaluate", "compare", str(run_dir), "--csv", str(tmp_path / "compare.csv")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "compare.csv").is_file()


class _Interrupt:
    """A progress factory whose bar raises KeyboardInterrupt at step ``at`` of the run named ``desc_start``."""

    def __init__(self, desc_start, at=200):
        self.desc_start, self.at = desc_start, at

    def __call__(self, total, desc):
        target = desc.startswith(self.desc_start)

        def bar(t):
            if target and t >= self.at:
                raise KeyboardInterrupt

        bar.close = lambda: None
        return bar


def test_interrupted_scenario_log(run_copy):
    with pytest.raises(KeyboardInterrupt):
        evaluate(run_copy, "sensory-cut", progress_factory=_Interrupt("sensory-cut"), **SCEN)
    assert not (run_copy / "sensory-cut.h5").exists()  # <name>.h5 only ever holds a complete log
    _, attrs = load_arrays(run_copy / "sensory-cut.interrupted.h5", ["time"])
    assert attrs["status"] == "interrupted" and attrs["kind"] == "sensory-cut"
    assert evaluate(run_copy, "sensory-cut", **SCEN).status == "complete"  # a partial log is no result
    with pytest.raises(RunExists):
        evaluate(run_copy, "sensory-cut", **SCEN)


def test_interrupted_reference_is_remade(run_copy):
    (run_copy / REFERENCE_LOG).unlink()
    with pytest.raises(KeyboardInterrupt):
        evaluate(run_copy, "phase-shift", progress_factory=_Interrupt("reference"), **SCEN)
    assert not (run_copy / "phase-shift.h5").exists() and not (run_copy / REFERENCE_LOG).exists()
    assert load_arrays(run_copy / "reference.interrupted.h5", [])[1]["status"] == "interrupted"
    r = evaluate(run_copy, "phase-shift", **SCEN)
    assert not r.reference_reused and r.summary.pre_shift_error < 1e-6


def test_stale_reference_is_remade(run_copy):
    with h5py.File(run_copy / REFERENCE_LOG, "a") as f:
        f.attrs["fingerprint"] = "another start"
    assert not evaluate(run_copy, "phase-shift", **SCEN).reference_reused
    assert evaluate(run_copy, "sensory-cut", **SCEN).reference_reused


def test_code_fingerprint_ignores_docstrings_and_comments_not_code():
    import ast

    from cpgctl.engine.reference import _strip_docstrings

    def dump(src):
        return ast.dump(_strip_docstrings(ast.parse(src)))

    base = 'def f(x):\n    """Doubles."""\n    return 2 * x\n'
    assert dump(base) == dump('"""Module."""\ndef f(x):\n    """Twice x, reworded."""\n    return 2 * x  # why\n')
    assert dump(base) != dump('def f(x):\n    """Doubles."""\n    return 3 * x\n')
    assert dump('def g():\n    """Only a docstring."""\n') == dump("def g():\n    pass\n")
