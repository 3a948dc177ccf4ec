"""Frequency adaptation (issue 14, beyond the paper): the option, its rule, its logs and the period-change scenario."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from cpgctl.neuro.adaptation import Adaptation, free_cycle, reference_steps, scaled_reference, source_time
from cpgctl.config import (
    AdaptationConfig, ConfigError, MatsuokaConfig, NetworkConfig, RunConfig, ScenarioConfig, load, load_run, validate,
)
from cpgctl.neuro.controller import PhaseController
from cpgctl.neuro.matsuoka import Coefficients, derivative, period, simulate, uv
from cpgctl.engine.train import train_many
from helpers import assert_logs_equal


def adaptive(run: RunConfig, **gains) -> RunConfig:
    net = run.network.model_copy(update={"adaptation": AdaptationConfig(enabled=True, **gains)})
    return RunConfig.model_validate(json.loads(run.model_copy(update={"network": net}).to_json()))


def test_off_by_default_leaves_the_paper_path_and_its_json():
    run = load_run()
    assert PhaseController.from_run(run).adaptation is None
    assert json.loads(run.to_json())["network"]["adaptation"]["enabled"] is False  # every field written (0.2)
    assert json.loads(adaptive(run).to_json())["network"]["adaptation"]["enabled"] is True
    assert load("scenario", "phase-shift").model_dump()["period_factor"] == 1.0


def test_free_cycle_tables():
    p, dt = MatsuokaConfig(), 0.01
    cyc = free_cycle(p, dt)
    y = simulate(np.array([0.1, 0.0, 0.0, 0.0]), np.zeros(6000), p, dt)[3000:]
    assert cyc.period == pytest.approx(period(uv(y)[0], dt), rel=1e-3)
    # the phase of a state advances by dt / T0 a step, all round the cycle
    adv = np.diff(cyc.phase_of(y[:400]))
    adv = (adv + 0.5) % 1.0 - 0.5
    assert np.all(np.abs(adv - dt / cyc.period) < 0.3 * dt / cyc.period)
    # the response to a push on u2 advances some phases and delays others
    assert cyc.prc.max() > 0.1 and cyc.prc.min() < -0.1


def run_single(period_s: float, seconds: float, cfg: AdaptationConfig, train: bool = True) -> Adaptation:
    """One member's 30 CPGs under square-wave inputs of period period_s (pulse on the first quarter cycle)."""
    net = NetworkConfig(adaptation=cfg)
    ad, coef = Adaptation([net]), Coefficients([net.matsuoka])
    y = np.random.default_rng(0).uniform(-0.1, 0.1, (1, 30, 4))
    eta = np.array([1.0 if train else 0.0])
    for t in range(int(seconds / net.dt)):
        pulse = float((t * net.dt / period_s) % 1.0 < 0.25)
        inputs, d = np.full((1, 30), pulse), np.zeros((1, 24))
        d[:, :12] = pulse
        dy = derivative(y, inputs, coef) * (net.dt * ad.omega)[:, None, None]
        ad.update(y, inputs, d, eta)
        y = y + dy
    return ad


def test_the_detector_locks_omega_to_the_target_pulses():
    ad = run_single(1.6, 150.0, AdaptationConfig(enabled=True, hebbian_gain=0.0))
    t0 = ad.t0[0]
    assert abs(ad.omega[0] - t0 / 1.6) < 0.03 * t0 / 1.6  # the time scaling (input, Euler) within 3 %
    assert abs(ad.df[0]) < 2e-3  # the detected frequency error is gone
    tail = np.array(ad.history[-3000:])[:, 0]
    assert np.ptp(tail) < 0.01  # and omega stays put


def test_the_detector_reads_the_whole_error_beside_cpgs_that_keep_their_own_rhythm():
    """(A4) at a 0.1 Hz error: 6 sensory CPGs driven at 1/T0 + 0.1 Hz, 12 by pulses at their own phase (the
    legs that follow the CPGs). Df is the drive-weighted mean rate, 0.1 x 6 / 18; weighting by |z_j|^2
    (detector_weights: phasor), which the low-pass shrinks the faster z_j turns, reads 0.001 (omega reached
    1.10 of 1.25 at -20 %, issue 14)."""
    nets = [NetworkConfig(adaptation=AdaptationConfig(enabled=True, follow_gain=0.0, warmup=0.0, detector_weights=w))
            for w in ("drive", "phasor")]
    ad, net = Adaptation(nets), nets[0]
    dt = net.dt
    t0, n = ad.t0[0], int(80 / dt)
    free = simulate(np.array([0.1, 0.0, 0.0, 0.0]), np.zeros(n + 4000), net.matsuoka, dt)[4000:]
    own = ad.cycles[0].phase_of(free) < 0.25
    for step in range(n):
        inputs = np.full((2, 30), 0.5)
        inputs[:, :6] += (((1 / t0 + 0.1) * step * dt) % 1.0 < 0.25)
        inputs[:, 6:18] += own[step]
        ad.update(np.broadcast_to(free[step], (2, 30, 4)).copy(), inputs, np.zeros((2, 24)), np.zeros(2))
    assert ad.df[0] == pytest.approx(0.1 * 6 / 18, rel=0.05)
    assert 0 < ad.df[1] < 0.1 * 0.05  # detector_weights: phasor, the first rule
    assert (ad.omega == 1.0).all() and len(ad.history) == n  # follow_gain 0: omega frozen, exactly
    assert nets[1].model_dump()["adaptation"]["detector_weights"] == "phasor" and "drive" in json.dumps(nets[0].model_dump())


def test_a_frozen_scenario_keeps_omega_and_the_default_dump(tmp_path):
    """Scenario ``omega: frozen``: the evaluation's controller has no follow or Hebbian gain (omega + dt 0,
    exactly: the run without adaptation, from the same training); the dump says which (every field, 0.2)."""
    from cpgctl.neuro.controller import initial_state
    from cpgctl.engine.evaluate import make_controller
    from cpgctl.neuro.modulation import Modulation

    sc = load("scenario", "period-change")
    assert sc.model_dump()["omega"] == "free" == sc.omega
    frozen = sc.model_copy(update={"omega": "frozen"})
    assert frozen.model_dump()["omega"] == "frozen"
    with pytest.raises(ConfigError, match=r"omega.*'free' or 'frozen'"):
        validate("scenario", {**sc.model_dump(), "omega": "fixed"}, "sc.yaml")
    run = adaptive(load_run(), follow_gain=0.3, hebbian_gain=0.5)
    state = initial_state(run.network, Modulation.from_config(run.modulation), np.random.default_rng(0))
    for flag, k_f, eps in ((True, 0.0, 0.0), (False, 0.3, 0.5)):
        ad = make_controller(run, state, 1.05, frozen=flag).adaptation
        assert (ad.k_f[0], ad.eps_h[0], ad.omega[0]) == (k_f, eps, 1.05)
    assert make_controller(load_run(), state, None, frozen=True).adaptation is None  # no adaptation: the paper's


def test_omega_is_clipped_and_the_log_says_so(tmp_path):
    cfg = AdaptationConfig(enabled=True, detector_gain=10.0, omega_max=1.05, warmup=0.0)
    ad = run_single(1.6, 20.0, cfg)
    assert ad.omega[0] == 1.05 and ad.clipped[0] > 0
    run = adaptive(load_run(gait="tripod-1p6", duration=4.0), detector_gain=10.0, omega_max=1.05, omega0=1.0, warmup=0.0)
    (res,) = train_many([(run, tmp_path / "r")], log="summary")
    with h5py.File(res.path) as f:
        omega = f["adaptation/omega"][:]
        info = json.loads(f.attrs["adaptation"])
    assert len(omega) == 400 and omega[0] == 1.0 and np.isin(omega, [0.5, 1.05]).any() and omega.max() <= 1.05
    assert info["clipped_steps"] > 0 and "clipped" in info["warning"]


def test_mixed_batch_members_equal_their_runs_alone(tmp_path):
    """An adaptive member beside a paper member: each log is the one made alone (tests/test_batch.py)."""
    runs = [adaptive(load_run(gait="tripod-2p0", seed=1, duration=2.5)), load_run(seed=2, duration=2.3)]
    alone = [train_many([(r, tmp_path / f"a{i}")], log="full")[0] for i, r in enumerate(runs)]
    together = train_many([(r, tmp_path / f"b{i}") for i, r in enumerate(runs)], log="full")
    names = [assert_logs_equal(one.path, m.path) for one, m in zip(alone, together)]  # all but the wall time
    assert "adaptation/omega" in names[0] and {"motor_cpg/y", "control/p", "robot/base_pos"} <= set(names[1])
    with h5py.File(together[1].path) as f:
        assert "adaptation" not in f and "adaptation" not in f.attrs


def test_time_scaled_reference():
    dt, t_shift, factor = 0.01, 1.0, 1.25
    n = 400
    n_ref = reference_steps(n, dt, t_shift, factor)
    time_ref = np.arange(n_ref) * dt
    p_ref = np.stack([np.sin(2 * np.pi * time_ref / 0.8)] * 12, axis=1)
    time = np.arange(n) * dt
    target = scaled_reference(p_ref, time, t_shift, factor, dt)
    assert np.array_equal(target[:100], p_ref[:100])  # before t_shift, the reference itself
    expected = np.sin(2 * np.pi * source_time(time, t_shift, factor) / 0.8)
    assert np.max(np.abs(target[:, 3] - expected)) < 1e-3  # after it, the rhythm of period 0.8 x 1.25 s
    faster = reference_steps(n, dt, t_shift, 0.8)
    assert faster > n and source_time(np.array([(n - 1) * dt]), t_shift, 0.8)[0] / dt <= faster - 1


def test_bad_adaptation_and_period_change_values_are_one_line(tmp_path):
    with pytest.raises(ConfigError, match=r"adaptation.*omega0 .* must lie in"):
        validate("network", {"adaptation": {"enabled": True, "omega0": 3.0}}, "net.yaml")
    with pytest.raises(ConfigError, match=r"adaptation.detector_gain: must be >= 0 and <= 10"):
        validate("network", {"adaptation": {"detector_gain": -1.0}}, "net.yaml")
    with pytest.raises(ConfigError, match="omega_max x dt"):
        validate("network", {"dt": 0.05, "matsuoka": {"tau": 0.5, "gamma": 0.06},
                             "adaptation": {"enabled": True, "omega_max": 2.0}}, "net.yaml")
    run_file = tmp_path / "run.yaml"
    run_file.write_text("gait: {name: slow, period: 10.0, swing_duration: 0.5,\n"
                        "       swing_start: {1: 0.0, 6: 0.0, 3: 0.0, 2: 0.5, 5: 0.5, 4: 0.5}}\n"
                        "network: {adaptation: {enabled: true}}\n")
    with pytest.raises(ConfigError, match=r"gait.period: frequency adaptation starts at omega = 0.223 for 10 s"):
        load_run(config=run_file)
    base = load("scenario", "period-change").model_dump()
    with pytest.raises(ConfigError, match="period_factor: a period-change scenario changes the period"):
        validate("scenario", {**base, "period_factor": 1.0}, "s.yaml")
    with pytest.raises(ConfigError, match="period_factor: must be >= 0.5 and <= 2"):
        validate("scenario", {**base, "period_factor": 3.0}, "s.yaml")
    with pytest.raises(ConfigError, match="period_factor"):
        validate("scenario", {**load("scenario", "phase-shift").model_dump(), "period_factor": 1.1}, "s.yaml")
    factors = {n: load("scenario", n).period_factor for n in
               ("period-change", "period-change-faster10", "period-change-slower20", "period-change-faster20")}
    assert factors == {"period-change": 1.1, "period-change-faster10": 0.9, "period-change-slower20": 1.2,
                       "period-change-faster20": 0.8}
    assert all(isinstance(load("scenario", n), ScenarioConfig) for n in factors)


def test_cli_impossible_gain_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "net.yaml"
    bad.write_text("adaptation: {enabled: true, hebbian_gain: 1000}\n")
    r = subprocess.run([sys.executable, "-m", "cpgctl", "train", "--network", str(bad), "--duration", "3",
                        "--out", str(tmp_path / "r")], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "adaptation.hebbian_gain" in r.stderr and "<= 100" in r.stderr
    assert not (tmp_path / "r").exists()


def test_fig12_follow_ratio_and_stats(tmp_path):
    from cpgctl.figures.fig12_frequency_adaptation import ENABLED, add_follow, error_stats

    t = np.arange(16000) * 0.01
    rows = []
    for k, (factor, on) in enumerate([(1.0, True), (1.1, False)]):  # the controlled joint at the forced period, or not
        p = np.zeros((len(t), 12))
        p[:, 0] = np.sin(2 * np.pi * t / (2.23 * 1.1))
        p[:, 2] = np.sin(2 * np.pi * t / (2.23 * 1.1 / factor))
        (tmp_path / f"runs/r{k}").mkdir(parents=True)
        with h5py.File(tmp_path / f"runs/r{k}/period-change.h5", "w") as f:
            f["control/p"] = p
            f["evaluation/error"] = np.where(t < 150, 8.0, 4.0) + (not on)  # the error over 130-150 s: 8 (9 off)
            f.attrs["dt"] = 0.01
        for seed, err in enumerate((10.0, 12.0, 14.0)):
            rows.append({"scenario": "period-change", "architecture": "proposed", ENABLED: on, "seed": seed,
                         "status": "complete", "final_error": err + 5 * (not on), "recovery_time": float("nan"),
                         "run": f"runs/r{k}", "scenario_log": "period-change"})
    import pandas as pd
    stats = error_stats(add_follow(pd.DataFrame(rows), tmp_path)).set_index("adaptation")
    assert stats.loc[True, "error_150"] == 8.0 and stats.loc[False, "error_150"] == 9.0
    assert stats.loc[True, "error_after_150"] == 4.0  # from 150 s to the end of these 160 s logs
    assert stats.loc[True, "omega_final"] == 1.0  # the logs hold no adaptation attribute
    assert stats.loc[True, "follow_ratio"] == pytest.approx(1.0, abs=2e-3)
    assert stats.loc[False, "follow_ratio"] == pytest.approx(1 / 1.1, abs=2e-3)
    assert stats.loc[True, "final_error"] == pytest.approx(12.0) and stats.loc[False, "final_error"] == pytest.approx(17.0)
    assert stats.loc[True, "ci_lo"] < 12.0 < stats.loc[True, "ci_hi"] and stats.loc[True, "recovered"] == 0.0


def test_plot_draws_fig12_from_a_frequency_table(tmp_path):
    """`cpgctl plot TABLE` tells a frequency study table (Fig. 12's, as research/frequency/frequency-adaptation.csv:
    TABLE_COLUMNS, made up here) from Fig. 10 / 11 tables and draws Fig. 12 beside it."""
    import pandas as pd
    from typer.testing import CliRunner

    from cpgctl.cli.app import app
    from cpgctl.figures.fig12_frequency_adaptation import TABLE_COLUMNS

    factors = {"period-change": 1.1, "period-change-faster10": 0.9, "period-change-slower20": 1.2,
               "period-change-faster20": 0.8}
    rows = [{"scenario": sc, "architecture": arch, "adaptation": on, "seed": seed, "status": "complete",
             "final_error": 5.0 + 10 * (not on) + seed, "error_150": 6.0, "error_after_150": 5.0,
             "recovery_time": 80.0 if on else float("nan"), "peak_error": 40.0, "pre_shift_error": 0.0,
             "follow_ratio": 1.0 if on else 1 / f, "omega_final": 1 / f if on else 1.0, "net_speed": 0.075}
            for sc, f in factors.items() for arch in ("self-sense", "circ-sense", "proposed") for on in (False, True)
            for seed in range(2)]
    pd.DataFrame(rows, columns=TABLE_COLUMNS).to_csv(tmp_path / "frequency.csv", index=False)
    robustness = tmp_path / "robustness.csv"
    pd.DataFrame([{"scenario": "slope", "architecture": "proposed", "seed": 0, "status": "complete",
                   "robustness_speed_retained": 0.9}]).to_csv(robustness, index=False)
    runner = CliRunner()
    result = runner.invoke(app, ["plot", str(tmp_path / "frequency.csv")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "figures" / "fig12.png").stat().st_size > 10_000
    assert "follow ratio" in (tmp_path / "figures" / "fig12.txt").read_text()
    result = runner.invoke(app, ["plot", str(tmp_path / "frequency.csv"), "--figure", "11"])
    assert result.exit_code == 2 and "frequency study table" in result.output and "Traceback" not in result.output
    result = runner.invoke(app, ["plot", str(robustness), "--train", str(tmp_path)])
    assert result.exit_code == 2 and "only for figure 12" in result.output
