"""Robustness scenarios (beyond the paper, issue 13): configs, worlds made with MjSpec, the disturbance,
the measures, and the evaluation of a trained run folder (short runs)."""

import json

import cpgctl  # noqa: F401  (first: it selects the headless GL backend before mujoco loads)
import mujoco
import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from cpgctl.engine import robustness
from cpgctl.cli.app import app
from cpgctl.config import ROBUSTNESS_KINDS, ConfigError, load, shipped, validate
from cpgctl.engine.disturbance import RobustnessDisturbance
from cpgctl.engine.evaluate import compare_table, evaluate_many
from cpgctl.store.log import load_arrays
from cpgctl.store.runfolder import read_attrs
from cpgctl.robot.world import World, terrain_heights, world_spec
from helpers import assert_logs_equal, copy_run

ROBOT = load("robot", "phantomx")
BASE = dict(duration=5.0, forced_legs=[], cut_legs=[])


def scenario(kind, name=None, **blocks):
    return validate("scenario", {"name": name or kind, "kind": kind, **BASE, **blocks}, "test")


# --------------------------------------------------------------------------- configs
def test_every_kind_is_shipped_and_loads():
    names = shipped("scenario")
    for kind in ROBUSTNESS_KINDS:
        assert kind in names
        sc = load("scenario", kind)
        assert sc.kind == kind and sc.forced_legs == [] and sc.duration > sc.duration / 2
    assert {"rough-terrain-low", "rough-terrain-hard", "slope-down", "leg-damage-locked",
            "leg-damage-short-tibia", "sensor-delay", "payload-heavy"} <= set(names)
    amplitudes = [load("scenario", n).terrain.amplitude for n in
                  ("rough-terrain-low", "rough-terrain", "rough-terrain-high", "rough-terrain-hard")]
    assert amplitudes == sorted(amplitudes) and len(set(amplitudes)) == 4


@pytest.mark.parametrize("kind, block, field, message", [
    ("payload", {"payload": {"mass": -1.0}}, "payload.mass", "must be > 0"),
    ("sensor-noise", {"noise": {"flip_probability": 1.5}}, "noise.flip_probability", "<= 1"),
    ("sensor-noise", {"noise": {"flip_probability": -0.1}}, "noise.flip_probability", ">= 0"),
    ("leg-damage", {"damage": {"leg": 7}}, "damage.leg", "<= 6, got 7"),
    ("leg-damage", {"damage": {"mode": "broken"}}, "damage.mode", "limp"),
    ("slope", {"slope": {"angle": 95.0}}, "slope.angle", "<= 89"),
    ("rough-terrain", {"terrain": {"amplitude": -0.01}}, "terrain.amplitude", ">= 0"),
    ("payload", {}, "payload", "needs its 'payload' block"),
    ("leg-damage", {"damage": {"t_damage": 9.0}}, "damage.t_damage", "before the end of the run"),
])
def test_impossible_values_are_one_line(kind, block, field, message):
    with pytest.raises(ConfigError) as err:
        scenario(kind, **block)
    text = str(err.value)
    assert "\n" not in text and field in text and message in text


def test_kinds_do_not_mix_with_replay():
    with pytest.raises(ConfigError, match="forced_legs: a payload scenario replays no leg"):
        validate("scenario", {"name": "p", "kind": "payload", "payload": {"mass": 1.0}}, "test")
    with pytest.raises(ConfigError, match="forced_legs: must name at least one leg"):
        validate("scenario", {"name": "p", "kind": "phase-shift", "forced_legs": []}, "test")
    with pytest.raises(ConfigError, match="takes none of the blocks"):
        validate("scenario", {"name": "p", "kind": "phase-shift", "slope": {"angle": 3.0}}, "test")


def test_cli_impossible_scenario_exits_2(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"name": "bad", "kind": "payload", **BASE, "payload": {"mass": -2.0}}))
    result = CliRunner().invoke(app, ["evaluate", "payload", "--run", str(tmp_path), "--scenario", str(path)])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "payload.mass" in lines[0] and str(path) in lines[0]
    assert "Traceback" not in result.output and not (tmp_path / "bad.h5").exists()


# --------------------------------------------------------------------------- worlds
def test_terrain_is_seeded_flat_at_the_start_and_of_its_amplitude():
    cfg = load("scenario", "rough-terrain-high").terrain.model_copy(update={"size": 2.0, "seed": 3})
    z, h = terrain_heights(cfg)
    x = (np.arange(z.shape[0]) - z.shape[0] // 2) * h
    r = np.hypot(x[:, None], x[None, :])
    assert np.all(z[r <= cfg.flat_radius] == 0.0)
    far = r > 2 * cfg.flat_radius
    assert z[far].std() == pytest.approx(cfg.amplitude, rel=0.2)
    assert np.array_equal(z, terrain_heights(cfg)[0])
    assert not np.allclose(z, terrain_heights(cfg.model_copy(update={"seed": 4}))[0])
    # a correlation length of 8 cm: neighbours 2 cm apart are alike, points 40 cm apart are not
    a, b, c = z[far.any(axis=1)][:, 20:-25], z[far.any(axis=1)][:, 21:-24], z[far.any(axis=1)][:, 40:-5]
    assert np.corrcoef(a.ravel(), b.ravel())[0, 1] > 0.9 and abs(np.corrcoef(a.ravel(), c.ravel())[0, 1]) < 0.3


def test_world_models_are_mjspec_edits():
    base = mujoco.MjSpec.from_string(world_spec(ROBOT, scenario("slope", slope={"angle": 0.0})).to_xml()).compile()
    terrain = World(ROBOT, scenario("rough-terrain", terrain={"size": 1.0}), 0).model
    floor = mujoco.mj_name2id(terrain, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert terrain.geom_type[floor] == mujoco.mjtGeom.mjGEOM_HFIELD and terrain.nhfield == 1
    slope = World(ROBOT, scenario("slope", slope={"angle": 30.0}), 0).model
    assert slope.opt.gravity == pytest.approx([-9.81 * 0.5, 0.0, -9.81 * np.cos(np.radians(30))])
    heavy = World(ROBOT, scenario("payload", payload={"mass": 1.5}), 0).model
    assert heavy.body_subtreemass[1] == pytest.approx(base.body_subtreemass[1] + 1.5)
    limp = World(ROBOT, scenario("leg-damage", damage={"leg": 2, "mode": "limp", "t_damage": 1.0}), 100)
    for joint in ("coxa2", "femur2", "tibia2", "coxa1"):
        a = mujoco.mj_name2id(limp.damaged, mujoco.mjtObj.mjOBJ_ACTUATOR, joint)
        assert (limp.damaged.actuator_gainprm[a, 0] == 0) == (joint != "coxa1")
        assert limp.model.actuator_gainprm[a, 0] == ROBOT.servo_kp  # the model before the damage is whole
    short = World(ROBOT, scenario("leg-damage", damage={"leg": 5, "mode": "short-tibia", "tibia_scale": 0.5, "t_damage": 1.0}), 0)
    foot = mujoco.mj_name2id(short.damaged, mujoco.mjtObj.mjOBJ_GEOM, "foot5")
    assert short.damaged.geom_pos[foot, 0] == pytest.approx(0.06) and short.model.geom_pos[foot, 0] == pytest.approx(0.12)
    assert World(ROBOT, scenario("leg-damage", damage={"mode": "locked", "t_damage": 1.0}), 0).damaged is None


# --------------------------------------------------------------------------- the disturbance
def test_noise_flips_delays_and_starts_on_time():
    xs = (np.arange(30)[:, None] + np.arange(18)[None]) % 2.0  # alternating readings
    flip_all = RobustnessDisturbance(noisy=[0, 6], flip_p=1.0, noise_from=10)
    none = RobustnessDisturbance(noisy=list(range(18)), flip_p=0.0, noise_from=0)
    delayed = RobustnessDisturbance(noisy=[3], delay=4, noise_from=10)
    for t, x in enumerate(xs):
        out = flip_all.sense(t, x)
        expect = x.copy()
        if t >= 10:
            expect[[0, 6]] = 1 - x[[0, 6]]
        assert np.array_equal(out, expect)
        assert np.array_equal(none.sense(t, x), x)
        d = delayed.sense(t, x)
        assert d[3] == (xs[t - 4, 3] if t >= 10 else x[3]) and np.array_equal(np.delete(d, 3), np.delete(x, 3))
    noisy = RobustnessDisturbance(noisy=list(range(18)), flip_p=0.25, seed=5)
    rate = np.mean([noisy.sense(t, np.zeros(18)) for t in range(2000)])
    assert rate == pytest.approx(0.25, abs=0.02)


def test_locked_leg_holds_its_commanded_angles():
    d = RobustnessDisturbance(locked=[2, 8], lock_from=5)
    held = None
    for t in range(10):
        p = np.full(12, float(t + 1))
        d.force(t, p)
        if t + 1 == 5:
            held = p.copy()
        assert p[0] == t + 1 and p[2] == (held[2] if t + 1 >= 5 else t + 1)


# --------------------------------------------------------------------------- measures
def _walk(n=3000, dt=0.01, speed=0.05, phases=None, turn=0.0):
    t = np.arange(n) * dt
    yaw = np.radians(turn) * t / t[-1]
    base = np.stack([speed * t, np.zeros(n), np.full(n, 0.1)], axis=1)
    quat = np.stack([np.cos(yaw / 2), 0 * t, 0 * t, np.sin(yaw / 2)], axis=1)
    phases = np.linspace(0, np.pi, 12) if phases is None else phases
    y = np.zeros((n, 12, 4))
    y[:, :, 0] = np.sin(2 * np.pi * t[:, None] / 2.23 + phases)
    contact = (np.sin(2 * np.pi * t[:, None] / 2.23 + np.array([0, np.pi, 0, np.pi, np.pi, 0])) > 0).astype(float)
    return {"time": t, "robot/base_pos": base, "robot/quat": quat, "robot/contact": contact, "motor_cpg/y": y}


def test_measures_against_the_reference():
    swing = load("gait", "tripod").swing_start
    ref = _walk()
    same, c = robustness.measures(ref, ref, 0.0, "complete", 2.23, swing)
    assert same["speed_retained"] == pytest.approx(1.0) and same["heading_drift"] == pytest.approx(0.0)
    assert same["coherence"] == pytest.approx(1.0, abs=0.01) and same["coherence"] == same["reference_coherence"] and not same["fell"] and not same["collapsed"]
    assert np.nanmin(c[200:-200]) > 0.99
    slow = _walk(speed=0.02, turn=90.0, phases=np.random.default_rng(0).uniform(0, 2 * np.pi, 12))
    m, c = robustness.measures(slow, ref, 0.0, "complete", 2.23, swing)
    assert m["speed_retained"] == pytest.approx(0.4, rel=0.02) and m["heading_drift"] == pytest.approx(90.0, abs=1)
    assert m["coherence"] < 0.8
    back, _ = robustness.measures(_walk(speed=-0.02), ref, 0.0, "complete", 2.23, swing)  # slides back down
    assert back["speed_retained"] == pytest.approx(-0.4, rel=0.02) and back["net_speed"] == pytest.approx(0.02)
    fell, _ = robustness.measures({k: v[:1000] for k, v in slow.items()}, ref, 0.0, "diverged", 2.23, swing)
    assert fell["fell"] and fell["fall_time"] == pytest.approx(10.0) and np.isnan(fell["net_speed"])
    assert set(same) == set(robustness.NAMES)


# --------------------------------------------------------------------------- evaluation of a run folder
@pytest.fixture(scope="module")
def run_dir(trained_run, tmp_path_factory):  # the tests add logs: a copy of the shared training (tests/conftest.py)
    return copy_run(trained_run.folder, tmp_path_factory.mktemp("robust") / trained_run.folder.name)


def test_evaluate_every_kind(run_dir):
    scs = [
        scenario("sensor-noise", noise={"t_start": 2.0, "flip_probability": 0.2}),
        scenario("leg-damage", damage={"leg": 3, "mode": "limp", "t_damage": 2.0}),
        scenario("payload", payload={"mass": 0.5}),
        scenario("rough-terrain", terrain={"amplitude": 0.01, "size": 1.0}),
        scenario("slope", name="cliff", slope={"angle": 85.0}),  # it cannot stand there: it falls
    ]
    results = evaluate_many(run_dir, scs)
    ref, _ = load_arrays(run_dir / "reference.h5", ["control/p"])
    by = {r.summary.scenario_name: r for r in results}
    for name in ("sensor-noise", "leg-damage"):  # undisturbed, exactly, until the onset (step 200)
        arrays, attrs = load_arrays(by[name].path, ["control/p", "evaluation/coherence"])
        assert np.array_equal(arrays["control/p"][:201], ref["control/p"][:201])
        assert not np.array_equal(arrays["control/p"][201:500], ref["control/p"][201:500])
        assert attrs["onset"] == 2.0 and arrays["evaluation/coherence"].shape == (500,)
    assert json.loads(attrs["scenario"]) == scs[1].model_dump(mode="json")  # the config as given (leg-damage)
    damaged = read_attrs(by["leg-damage"].path)
    assert damaged["damage_step"] == 200 and "mjcf_damaged" in damaged
    assert '<body name="payload"' in read_attrs(by["payload"].path)["mjcf"]
    terrain, attrs = load_arrays(by["rough-terrain"].path, ["world/terrain"])
    assert "hfield" in attrs["mjcf"] and terrain["world/terrain"].size > 1000
    assert json.loads(attrs["random_seeds"]) == {"terrain": 0}
    cliff = by["cliff"]
    assert cliff.status == "diverged" and cliff.path.name == "cliff.diverged.h5"
    assert cliff.summary.robustness["fell"] and np.isnan(cliff.summary.robustness["speed_retained"])
    for name in ("sensor-noise", "leg-damage", "payload", "rough-terrain"):
        m = by[name].summary.robustness
        assert by[name].status == "complete" and not m["fell"] and 0 < m["coherence"] <= 1
        assert np.isfinite(m["speed_retained"]) and np.isfinite(m["torso_height"])
    table = compare_table([run_dir])
    assert {"robustness_speed_retained", "robustness_fell", "robustness_coherence"} <= set(table.columns)
    assert set(table["scenario"]) == {"sensor-noise", "leg-damage", "payload", "rough-terrain", "slope"}
    assert table.set_index("scenario_name").loc["cliff", "robustness_fell"]  # the fall is a result, in the table


def test_batched_with_others_as_alone(run_dir, tmp_path):
    """A robustness scenario run in one batch with a paper scenario and another world logs what it logs alone."""
    noise = scenario("sensor-noise", name="noise-a", noise={"t_start": 1.0, "flip_probability": 0.1, "delay_steps": 3})
    heavy = scenario("payload", name="heavy-a", payload={"mass": 1.0})
    shift = validate("scenario", {"name": "shift-a", "kind": "phase-shift", "t_shift": 2.0, "duration": 5.0}, "t")
    together = {r.summary.scenario_name: r.path for r in evaluate_many(run_dir, [noise, shift, heavy])}
    alone = evaluate_many(run_dir, [noise.model_copy(update={"name": "noise-b"}),
                                    heavy.model_copy(update={"name": "heavy-b"})])
    for a, b in zip(("noise-a", "heavy-a"), alone):
        assert len(assert_logs_equal(together[a], b.path, attrs=False)) > 15  # every dataset; the names differ


def test_cli_evaluate_payload(run_dir, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"name": "cli-payload", "kind": "payload", **BASE, "payload": {"mass": 0.2}}))
    result = CliRunner().invoke(app, ["evaluate", "payload", "--run", str(run_dir), "--scenario", str(path),
                                      "--duration", "3"])
    assert result.exit_code == 0, result.output
    assert "along the undisturbed run's way" in result.output and (run_dir / "cli-payload.h5").is_file()
    wrong = CliRunner().invoke(app, ["evaluate", "slope", "--run", str(run_dir), "--scenario", str(path)])
    assert wrong.exit_code == 2 and "is a 'payload' scenario, not 'slope'" in wrong.output


def test_render_shows_the_world_and_the_damage(run_dir):
    from cpgctl.figures import render

    scs = [scenario("leg-damage", name="limp-r", damage={"leg": 3, "mode": "limp", "t_damage": 2.0}),
           scenario("rough-terrain", name="rough-r", terrain={"amplitude": 0.01, "size": 1.0}),
           scenario("slope", name="slope-r", slope={"angle": 10.0})]
    limp, rough, slope = (r.path for r in evaluate_many(run_dir, scs))
    names = ["time", "robot/base_pos", "robot/quat", "robot/q", "world/terrain"]
    arrays, attrs = load_arrays(rough, names)
    model = render.scenario_model(attrs, arrays["world/terrain"])
    sim = World(ROBOT, scs[1], 0).model
    assert np.array_equal(model.hfield_data, sim.hfield_data) and model.hfield_size == pytest.approx(sim.hfield_size)
    arrays, attrs = load_arrays(limp, names)
    damaged = render.scenario_model(attrs, None, damaged=True)
    g = mujoco.mj_name2id(damaged, mujoco.mjtObj.mjOBJ_GEOM, "tibia3")
    assert tuple(damaged.geom_rgba[g]) == pytest.approx(render.DAMAGED_RGBA)
    assert damaged.actuator_gainprm[mujoco.mj_name2id(damaged, mujoco.mjtObj.mjOBJ_ACTUATOR, "femur3"), 0] == 0
    frames = render.render_scenario_frames(attrs, arrays, np.array([150, 250]), np.radians(70), 0.01, 160, 120)
    assert len(frames) == 2 and frames[0].shape == (120, 160, 3) and frames[0].std() > 0
    _, attrs = load_arrays(slope, ["time"])
    tilt = render.gravity_tilt(render.scenario_model(attrs))
    assert np.degrees(2 * np.arccos(tilt[0])) == pytest.approx(10.0, abs=1e-3)


def _study_rows(scenarios=("payload",)) -> list[dict]:
    """A robustness sweep table's rows, made up: three controllers x 4 seeds per scenario, self-sense falls on seed 0."""
    rows = []
    for scenario in scenarios:
        for arch, network, speed in (("proposed", "paper", 0.9), ("self-sense", "paper", 0.5),
                                     ("proposed", "recommended", 1.0)):
            for seed in range(4):
                fell = arch == "self-sense" and seed == 0
                rows.append({"point": len(rows), "seed": seed, "architecture": arch, "network": network,
                             "scenario": scenario, "scenario_kind": scenario.split("-")[0],
                             "status": "diverged" if fell else "complete",
                             "robustness_speed_retained": np.nan if fell else speed + 0.01 * seed, "robustness_fell": fell,
                             "robustness_gait_phase_error_all_legs": 10.0, "robustness_coherence": 0.99})
    return rows


def test_fig11_from_a_study_table():
    from cpgctl.figures.common import caption_of
    from cpgctl.figures.fig11_robustness import figure_11, reduce_table, stats, wilson

    table = reduce_table(pd.DataFrame(_study_rows()))
    assert "proposed + issue-12 network" in set(table["controller"])
    s = stats(table).set_index("controller")
    assert s.loc["self-sense", "speed"] == pytest.approx((0 + 0.51 + 0.52 + 0.53) / 4)  # a fall counts 0
    assert s.loc["self-sense", "fell"] == 0.25 and s.loc["proposed", "fell"] == 0.0
    assert s.loc["proposed", "speed_lo"] <= s.loc["proposed", "speed"] <= s.loc["proposed", "speed_hi"]
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0 and 0 < wilson(1, 4)[0] < 0.25 < wilson(1, 4)[1]
    assert "95 %" in caption_of(figure_11(table))


def test_plot_draws_fig11_from_a_study_table(tmp_path):
    """`cpgctl plot TABLE` tells a robustness study table (reduced as the study's, research/robustness-study) from a
    synchronisation one and draws Fig. 11 beside it; asking a robustness table for figure 10 is one line, exit 2."""
    from typer.testing import CliRunner

    from cpgctl.cli.app import app
    from cpgctl.figures.fig11_robustness import reduce_table

    reduce_table(pd.DataFrame(_study_rows(("payload", "slope")))).to_csv(tmp_path / "robustness.csv", index=False)
    runner = CliRunner()
    result = runner.invoke(app, ["plot", str(tmp_path / "robustness.csv")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "figures" / "fig11.png").stat().st_size > 10_000
    assert "95 %" in (tmp_path / "figures" / "fig11.txt").read_text()
    result = runner.invoke(app, ["plot", str(tmp_path / "robustness.csv"), "--figure", "10"])
    assert result.exit_code == 2 and "robustness study table" in result.output and "Traceback" not in result.output
