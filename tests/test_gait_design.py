"""Options of issue 15 (gaits that walk beyond the paper): the phase control's peak threshold kappa, the femur
lift window of a gait, and the torso roll and pitch of the summary. Each default is the paper's form."""

import numpy as np
import pytest
import yaml

from cpgctl.config import ConfigError, load
from cpgctl.neuro.modulation import Modulation, peak, phase_control
from cpgctl.analysis.summary import roll_pitch_deg
from cpgctl.neuro.targets import gait_events


def _modulation(tmp_path, **over):
    data = load("modulation", "phantomx").model_dump()
    data.update(over)
    path = tmp_path / "modulation.yaml"
    path.write_text(yaml.safe_dump(data))
    return load("modulation", path)


def test_peak_keeps_the_part_above_kappa_rescaled():
    a = np.array([0.0, 0.4, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(peak(a, 0.5), [0.0, 0.0, 0.0, 0.5, 1.0])
    np.testing.assert_array_equal(peak(a, 0.0), a)


def test_kappa_zero_is_the_papers_phase_control():
    mod = Modulation.from_config(load("modulation", "phantomx"))
    assert not mod.kappa.any()
    rng = np.random.default_rng(0)
    a_e, a_f, touch = rng.uniform(0, 1, 12), rng.uniform(0, 1, 12), (rng.uniform(0, 1, 6) > 0.5).astype(float)
    ext = a_e.copy()
    ext[6:] = np.maximum(a_e[6:] - touch, 0.0)  # eq. (5)
    np.testing.assert_array_equal(phase_control(a_e, a_f, touch, mod), ext * mod.sigma_e + a_f * mod.sigma_f)


def test_femur_kappa_moves_the_femur_only_with_the_peak(tmp_path):
    mod = Modulation.from_config(_modulation(tmp_path, kappa={"coxa": 0.0, "femur": 0.8}))
    broad = phase_control(np.zeros(12), np.full(12, 0.7), np.zeros(6), mod)  # flanks of a flexor activation
    np.testing.assert_allclose(broad[:6], 0.7 * mod.sigma_f[:6])  # the coxa as in eq. (4)
    np.testing.assert_array_equal(broad[6:], 0.0)  # below kappa the femur does not move
    top = phase_control(np.zeros(12), np.full(12, 0.9), np.zeros(6), mod)
    np.testing.assert_allclose(top[6:], 0.5 * mod.sigma_f[6:])  # (0.9 - 0.8) / (1 - 0.8)
    stacked = Modulation.stack([mod, Modulation.from_config(load("modulation", "phantomx"))])
    assert stacked.kappa.shape == (2, 12) and stacked.kappa[0, 6] == 0.8 and not stacked.kappa[1].any()


@pytest.mark.parametrize("kappa", [1.0, -0.1])
def test_kappa_outside_0_1_is_refused_naming_the_field(tmp_path, kappa):
    with pytest.raises(ConfigError) as err:
        _modulation(tmp_path, kappa={"coxa": 0.0, "femur": kappa})
    msg = str(err.value)
    assert "modulation.yaml" in msg and "kappa" in msg and "\n" not in msg


def test_lift_fraction_widens_the_femur_lift_event_only(tmp_path):
    data = load("gait", "ripple").model_dump()
    paper = gait_events(load("gait", "ripple"))
    data["lift_fraction"] = 2 / 3
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data))
    ev = gait_events(load("gait", path))
    w, s = 1 / 6, data["swing_start"][1]  # leg 1 swings over [2/3, 5/6)
    assert ev.start_f[6] == pytest.approx(s) and ev.end_f[6] == pytest.approx(s + 2 * w / 3)
    assert paper.end_f[6] == pytest.approx(s + w / 3)
    keep = np.ones(12, bool)
    keep[6:] = False
    for name in ("start_e", "end_e", "start_f"):
        np.testing.assert_array_equal(getattr(ev, name), getattr(paper, name))
    np.testing.assert_array_equal(ev.end_f[keep], paper.end_f[keep])
    data["lift_fraction"] = 1.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="lift_fraction"):
        load("gait", path)


def test_roll_and_pitch_of_known_rotations():
    half = np.radians(10.0) / 2
    about_x = np.array([np.cos(half), np.sin(half), 0, 0])
    about_y = np.array([np.cos(half), 0, np.sin(half), 0])
    yaw = np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])  # 90 deg heading, level
    roll, pitch = roll_pitch_deg(np.stack([about_x, about_y, yaw]))
    np.testing.assert_allclose(roll, [10.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(pitch, [0.0, 10.0, 0.0], atol=1e-9)


def test_theta2_coxa_pulls_only_the_coxa_with_its_own_rate(tmp_path):
    from cpgctl.neuro.modulation import velocity

    paper = Modulation.from_config(load("modulation", "phantomx"))
    assert np.ndim(paper.theta2) == 0  # one theta2 for all joints: the paper's form
    mod = Modulation.from_config(_modulation(tmp_path, theta2_coxa=0.008))
    p = mod.p_rest + 10.0  # every joint 10 deg past its rest, no activation
    nu = velocity(np.zeros(12), p, mod)
    np.testing.assert_allclose(nu[:6], -0.08)  # theta2_coxa (p_rest - p)
    np.testing.assert_allclose(nu[6:], -10.0 * paper.theta2)
    assert Modulation.stack([mod, mod]).theta2.shape == (2, 12)


def test_retract_shift_moves_the_power_stroke_within_the_stance(tmp_path):
    data = load("gait", "tripod").model_dump()
    data["retract_shift"] = 1 / 3
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data))
    ev, paper = gait_events(load("gait", path)), gait_events(load("gait", "tripod"))
    # leg 1 swings over [0, 1/2): protocol §2 retracts in [4/6, 5/6), shifted by a third of the stance: [5/6, 1)
    assert (paper.start_e[0], paper.end_e[0]) == pytest.approx((4 / 6, 5 / 6))
    assert ev.start_e[0] == pytest.approx(5 / 6) and ev.end_e[0] % 1 == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_array_equal(ev.start_e[6:], paper.start_e[6:])
    np.testing.assert_array_equal(ev.start_f, paper.start_f)


def test_retract_fraction_shortens_the_power_stroke_around_the_same_centre(tmp_path):
    data = load("gait", "ripple").model_dump()
    data["retract_fraction"] = 0.2
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data))
    ev, paper = gait_events(load("gait", path)), gait_events(load("gait", "ripple"))
    # leg 1 swings over [2/3, 5/6): its stance (5/6 long) is centred at 1/4; protocol §2: [1/9, 7/18) (5/18 long)
    assert (paper.start_e[0], paper.end_e[0]) == pytest.approx((1 / 9, 7 / 18))
    assert (ev.start_e[0], ev.end_e[0]) == pytest.approx((1 / 6, 1 / 3))  # 0.2 of the stance = 1/6 of the cycle
    np.testing.assert_array_equal(ev.start_e[6:], paper.start_e[6:])
    np.testing.assert_array_equal(ev.start_f, paper.start_f)
    np.testing.assert_array_equal(ev.end_f, paper.end_f)
    data["retract_fraction"] = 0.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="retract_fraction"):
        load("gait", path)


def test_search_pushes_an_airborne_femur_down_and_never_a_touching_one(tmp_path):
    mod = Modulation.from_config(_modulation(tmp_path, search=0.3))
    a_e, a_f = np.zeros(12), np.zeros(12)
    air = phase_control(a_e, a_f, np.zeros(6), mod)
    ground = phase_control(a_e, a_f, np.ones(6), mod)
    np.testing.assert_allclose(air[6:], 0.3 * mod.sigma_e[6:])  # h(max(0, 0.3) - 0)
    np.testing.assert_array_equal(air[:6], 0.0)  # the coxa has no search
    np.testing.assert_array_equal(ground[6:], 0.0)  # h(0.3 - 1) = 0 on the ground
    strong = phase_control(np.full(12, 0.8), a_f, np.zeros(6), mod)
    np.testing.assert_allclose(strong[6:], 0.8 * mod.sigma_e[6:])  # above rho the extensor is eq. (5)'s


def test_stance_reflex_retracts_a_stance_coxa_and_cuts_its_protraction_only_on_the_ground(tmp_path):
    paper = Modulation.from_config(load("modulation", "phantomx"))
    assert not paper.stance.any() and not paper.cut.any()
    mod = Modulation.from_config(_modulation(tmp_path, stance_retract=0.4, protract_cut=1.0))
    a_e, a_f = np.full(12, 0.1), np.full(12, 0.7)
    touch = np.array([1.0, 0, 1, 0, 1, 0])
    a = phase_control(a_e, a_f, touch, mod)
    ground, air = touch == 1, touch == 0
    np.testing.assert_allclose(a[:6][ground], 0.4 * mod.sigma_e[:6][ground])  # max(0.1, 0.4), h(0.7 - 1) = 0
    np.testing.assert_allclose(a[:6][air], 0.1 * mod.sigma_e[:6][air] + 0.7 * mod.sigma_f[:6][air])  # eq. (4)
    np.testing.assert_array_equal(a[6:], phase_control(a_e, a_f, touch, paper)[6:])  # the femur as the paper's
    stacked = Modulation.stack([mod, paper])
    both = phase_control(np.stack([a_e, a_e]), np.stack([a_f, a_f]), np.stack([touch, touch]), stacked)
    np.testing.assert_array_equal(both[0], a)
    np.testing.assert_array_equal(both[1], phase_control(a_e, a_f, touch, paper))
    with pytest.raises(ConfigError, match="stance_retract"):
        _modulation(tmp_path, stance_retract=1.5)
    ends = Modulation.from_config(_modulation(tmp_path, stance_retract={1: 0.4, 2: 0.4, 3: 0.4, 4: 0.4}, protract_cut={5: 1.0}))
    np.testing.assert_array_equal(ends.stance[:6], [0.4, 0.4, 0.4, 0.4, 0.0, 0.0])  # per leg, left out: 0
    np.testing.assert_array_equal(ends.cut[:6], [0, 0, 0, 0, 1, 0])
    for bad in ({7: 1.0}, {1: 1.5}, True):
        with pytest.raises(ConfigError) as err:
            _modulation(tmp_path, protract_cut=bad)
        msg = str(err.value)
        assert "modulation.yaml: protract_cut: must be a number in [0, 1], or one per leg" in msg and "\n" not in msg


def test_summary_reports_the_largest_roll_and_pitch_of_the_window():
    import json

    from cpgctl.config import load_run
    from cpgctl.analysis.summary import TrainSummary, train_summary

    n, dt = 2000, 0.01
    time = np.arange(n) * dt
    half = np.radians(np.where(time < 10.0, 30.0, 4.0 * np.sin(time))) / 2  # 30 deg roll only before the window
    quat = np.c_[np.cos(half), np.sin(half), np.zeros(n), np.zeros(n)]
    d = (np.sin(2 * np.pi * time) > 0).astype(float)[:, None].repeat(12, axis=1)
    contact = (np.sin(2 * np.pi * time) > 0).astype(float)[:, None].repeat(6, axis=1)
    arrays = {"time": time, "sensory_rbf/a": np.zeros((n, 18, 12)), "motor_rbf/a_e": d, "motor_rbf/a_f": d,
              "targets/d_e": d, "targets/d_f": d, "robot/contact": contact,
              "robot/base_pos": np.c_[0.1 * time, np.zeros(n), np.full(n, 0.1)], "robot/quat": quat}
    config = json.loads(load_run(gait="tripod").to_json())
    s = train_summary(arrays, config, last=10.0)
    assert s.roll_max == pytest.approx(4.0, abs=0.01) and s.pitch_max == pytest.approx(0.0, abs=1e-9)
    back = TrainSummary.from_json(s.to_json())  # (NaN fields: compared as JSON)
    assert back.to_json() == s.to_json() and back.roll_max == s.roll_max


def test_reproduce_adds_the_gait_designs_and_keeps_them(tmp_path):
    import json

    import h5py

    from cpgctl.config import load_run
    from cpgctl.engine.train import train_many
    from cpgctl.studies.reproduce import GAIT_DESIGNS, add_gait_designs, design_folder, paper_gait

    for gait, modulation, network in GAIT_DESIGNS:  # as the reproduction's studies train them
        run = load_run(gait=gait, architecture="proposed", modulation=modulation, network=network, duration=3.0)
        train_many([(run, design_folder(tmp_path, gait, modulation, network, 0))], log="summary")
    report = tmp_path / "report.md"
    report.write_text("# report\n")
    add_gait_designs(report, tmp_path, 1)
    text = report.read_text()
    assert text.startswith("# report\n") and "## Beyond the paper: gaits that walk (issue 15)" in text
    for gait, modulation, network in GAIT_DESIGNS:
        log = tmp_path / "designs" / f"{gait}-phantomx-{modulation}-{network}-seed0" / "train.h5"  # the 0.1 names
        with h5py.File(log) as f:
            assert json.loads(f.attrs["config"])["modulation"] == load("modulation", modulation).model_dump(mode="json")
        assert f"- {gait}, phantomx-{modulation} / {network}, seed 0: net " in text
        assert f"- {paper_gait(gait)}, phantomx / paper (the paper's), seed 0: no complete log" in text  # not trained here
        before = log.stat().st_mtime_ns
        add_gait_designs(report, tmp_path, 1)
        assert log.stat().st_mtime_ns == before  # read, never trained by the report


def test_per_leg_coxa_sweep_and_rest_are_the_papers_by_default_and_only_touch_their_legs(tmp_path):
    """modulation.coxa_sweep scales sigma_e, sigma_f of a leg's coxa, modulation.coxa_rest moves its p_rest (beyond the paper,
    research/gait-study/README.md §6); {} leaves every constant bit for bit, the other legs and the femurs keep theirs."""
    paper = Modulation.from_config(load("modulation", "phantomx"))
    same = Modulation.from_config(_modulation(tmp_path, coxa_sweep={}, coxa_rest={}))
    for name in ("sigma_e", "sigma_f", "p_rest"):
        assert getattr(same, name).tobytes() == getattr(paper, name).tobytes()
    mod = Modulation.from_config(_modulation(tmp_path, coxa_sweep={5: 0.5, 6: 0.0}, coxa_rest={5: -10.0}))
    np.testing.assert_array_equal(mod.sigma_e, paper.sigma_e * np.r_[1, 1, 1, 1, 0.5, 0.0, np.ones(6)])
    np.testing.assert_array_equal(mod.sigma_f, paper.sigma_f * np.r_[1, 1, 1, 1, 0.5, 0.0, np.ones(6)])
    np.testing.assert_array_equal(mod.p_rest, np.r_[0, 0, 0, 0, -10, 0, np.full(6, 20.0)])
    a_e, a_f, touch = np.full(12, 0.9), np.full(12, 0.2), np.zeros(6)
    a = phase_control(a_e, a_f, touch, mod)
    np.testing.assert_allclose(a[4], 0.5 * 0.7 * paper.sigma_e[4])  # half the paper's drive on coxa 5
    assert a[5] == 0.0 and a[0] == phase_control(a_e, a_f, touch, paper)[0]
    for over, field in (({"coxa_sweep": {7: 1.0}}, "coxa_sweep"), ({"coxa_sweep": {5: -1.0}}, "coxa_sweep"),
                        ({"coxa_rest": {5: 200.0}}, "coxa_rest")):
        with pytest.raises(ConfigError) as err:
            _modulation(tmp_path, **over)
        msg = str(err.value)
        assert f"modulation.yaml: {field}" in msg and "\n" not in msg, msg
