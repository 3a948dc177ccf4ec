"""Every shipped config validates; bad files fail with one line naming the file and the field."""

import pytest
import yaml

from cpgctl.config import ConfigError, load, load_run, shipped

KINDS = ["gait", "architecture", "scenario", "robot", "modulation", "network", "training"]


@pytest.mark.parametrize("kind", KINDS)
def test_every_shipped_config_validates(kind):
    names = shipped(kind)
    assert names
    for name in names:
        load(kind, name)


def test_shipped_names():
    assert shipped("gait") == ["caterpillar", "caterpillar-middle-early-retraction", "ripple", "ripple-short-retraction", "tripod", "tripod-1p6", "tripod-2p0", "tripod-2p8", "tripod-3p2"]
    assert shipped("architecture") == ["circ-sense", "proposed", "self-sense"]
    assert {"phase-shift", "sensory-cut"} <= set(shipped("scenario"))
    assert shipped("robot") == ["phantomx"]
    assert shipped("modulation") == ["coxa-stance", "coxa-stance-ends-middle-sweep", "femur-peak", "phantomx", "recommended"]
    assert shipped("run") == ["recommended-caterpillar", "recommended-ripple", "recommended-tripod"]
    assert shipped("network") == ["adaptive", "adaptive-drive", "paper", "recommended"]  # names say what, not values


OLD_RECOMMENDED = "threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3"


def test_the_renamed_network_loads_by_its_old_name_with_one_line(capsys):
    """network/recommended.yaml was shipped as threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3: the old
    name loads the same file for one release and says so once, one line on stderr."""
    from cpgctl.config import files

    files._warned.clear()
    assert load("network", OLD_RECOMMENDED) == load("network", "recommended")
    assert load_run(network=OLD_RECOMMENDED) == load_run(network="recommended")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"network '{OLD_RECOMMENDED}' is now called 'recommended'" in err, err
    assert OLD_RECOMMENDED not in shipped("network")
    with pytest.raises(ConfigError, match="not a shipped network"):
        load("network", "threshold-per-activation")  # only the old name itself is an alias


def test_cpgctl_train_takes_the_old_network_name(tmp_path):
    from typer.testing import CliRunner

    from cpgctl.cli.app import app
    from cpgctl.config import files

    files._warned.clear()
    res = CliRunner().invoke(app, ["train", "--network", OLD_RECOMMENDED, "--duration", "3", "--log", "summary",
                                   "--out", str(tmp_path / "run")])
    assert res.exit_code == 0, res.output
    assert [line for line in res.stderr.splitlines() if "is now called 'recommended'" in line] == [
        f"cpgctl: network '{OLD_RECOMMENDED}' is now called 'recommended'; the old name will be removed in the next release"]
    assert (tmp_path / "run" / "train.h5").is_file()


def test_paper_values():
    run = load_run()
    m = run.network.matsuoka
    assert (m.tau, m.gamma, m.alpha, m.beta, m.lambda1, m.lambda2) == (0.5, 0.25, 2.5, 2.5, 0.5, 0.05)
    assert (run.network.eps_sensory, run.network.eps_motor, run.network.dt) == (12.0, 4.0, 0.01)
    assert run.training.duration == 400.0 and run.network.eta.kind == "constant" and run.network.eta.eta0 == 1.0
    assert run.gait.period == 2.23
    assert run.modulation.sigma_e.coxa == 1.5 and run.modulation.sigma_e.femur == 3.0
    assert run.modulation.theta1 == pytest.approx(1 / 150)
    assert run.modulation.sigma_f.coxa == -1.5 and run.modulation.sigma_f.femur == -3.0  # sigma_f = -sigma_e (§1)


def test_robot_defaults_are_the_shipped_calibration():
    """The models' defaults and configs/robot/phantomx.yaml, configs/modulation/phantomx.yaml agree (the
    calibration of protocol §5)."""
    from cpgctl.config import ModulationConfig, RobotConfig

    assert load("robot", "phantomx") == RobotConfig()
    assert load("modulation", "phantomx") == ModulationConfig()
    assert ModulationConfig().theta2 == 0.03  # recalibrated from the paper's 0.008 (README: departures)


def test_robot_and_modulation_are_apart():
    """23 robot fields until 0.2, 13 of them eq. 4-6: the robot keeps the 10 that are the robot."""
    from cpgctl.config import MODULATION_FIELDS, ModulationConfig, RobotConfig

    assert len(RobotConfig.model_fields) == 10 and len(MODULATION_FIELDS) == 13
    assert not set(RobotConfig.model_fields) & set(ModulationConfig.model_fields) - {"name"}


def test_old_robot_name_is_robot_and_modulation_with_one_deprecation_line(capsys):
    """--robot phantomx-femur-peak (0.1) is robot phantomx with modulation femur-peak, the same run as naming both,
    with one line on stderr; --modulation beats the alias's modulation."""
    from cpgctl.config import upgrade

    upgrade._SAID.clear()  # said once per process: maybe by another test before
    old = load_run(robot="phantomx-femur-peak", duration=5.0)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "deprecated" in err and "--robot phantomx --modulation femur-peak" in err
    assert old == load_run(robot="phantomx", modulation="femur-peak", duration=5.0)
    assert old.design() == "phantomx-femur-peak" and load_run().design() == "phantomx"
    assert load_run(robot="phantomx-femur-peak", modulation="coxa-stance").modulation.name == "coxa-stance"


def test_a_robot_file_with_modulation_fields_names_where_they_went(tmp_path):
    path = write(tmp_path, {"name": "mine", "kappa": {"coxa": 0.0, "femur": 0.5}}, "robot.yaml")
    with pytest.raises(ConfigError) as err:
        load_run(robot=path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: kappa: a field of the modulation since 0.2") and "\n" not in msg


def test_run_files_carry_a_schema_version_and_a_01_one_is_upgraded(tmp_path):
    """A written run config says its layout; a 0.1 run file (modulation fields in robot, no schema_version) reads
    as the same run; a newer layout is refused with one line naming its version."""
    from cpgctl.config import RunConfig
    from cpgctl.store.runfolder import config_text

    run = load_run(modulation="femur-peak", duration=5.0)
    text = config_text(run)
    assert text.startswith("schema_version: '0.2'\n")
    path = tmp_path / "config.yaml"
    path.write_text(text)
    assert load_run(config=path) == run
    data = yaml.safe_load(text)
    old = {k: v for k, v in data.items() if k not in ("schema_version", "modulation")}
    old["robot"] = {**data["robot"], **{k: v for k, v in data["modulation"].items() if k != "name"},
                    "name": "phantomx-femur-peak"}
    assert load_run(config=write(tmp_path, old, "old.yaml")) == run
    assert RunConfig.from_json(run.to_json()) == run
    with pytest.raises(ConfigError) as err:
        load_run(config=write(tmp_path, {**data, "schema_version": "9.1"}, "new.yaml"))
    assert "new.yaml: run config: schema version 9.1" in str(err.value) and "\n" not in str(err.value)


def write(tmp_path, data, name="bad.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_unknown_key_is_rejected_with_field(tmp_path):
    path = write(tmp_path, {"name": "x", "routing": "all", "colour": "red"})
    with pytest.raises(ConfigError) as err:
        load("architecture", path)
    msg = str(err.value)
    assert str(path) in msg and "colour" in msg and "unknown key" in msg
    assert "\n" not in msg


def test_out_of_range_value_is_rejected_with_field(tmp_path):
    data = load("gait", "tripod").model_dump()
    data["swing_duration"] = 1.5
    path = write(tmp_path, data)
    with pytest.raises(ConfigError) as err:
        load("gait", path)
    assert str(path) in str(err.value) and "swing_duration" in str(err.value) and "less than 1" in str(err.value)


def test_nested_field_is_named(tmp_path):
    path = write(tmp_path, {"matsuoka": {"tau": -1}})
    with pytest.raises(ConfigError, match=r"matsuoka\.tau: must be >= 0.001 and <= 100, got -1"):
        load("network", path)


def test_scenario_shift_must_be_inside_run(tmp_path):
    path = write(tmp_path, {"name": "s", "kind": "phase-shift", "duration": 10, "t_shift": 20})
    with pytest.raises(ConfigError, match="t_shift"):
        load("scenario", path)


def test_unknown_name_lists_the_shipped_ones():
    with pytest.raises(ConfigError, match="tripod"):
        load("gait", "trot")


def test_not_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load("gait", path)


def test_run_file_names_and_inlines_parts(tmp_path):
    path = write(tmp_path, {"gait": "ripple", "architecture": {"name": "mine", "routing": "all"},
                            "training": {"duration": 5.0, "seed": 3}}, "run.yaml")
    run = load_run(config=path)
    assert run.gait.name == "ripple" and run.architecture.name == "mine"
    assert run.training.seed == 3 and run.training.duration == 5.0
    assert load_run(config=path, seed=7).training.seed == 7


def test_run_file_unknown_part(tmp_path):
    path = write(tmp_path, {"gait": "tripod", "optimizer": "adam"}, "run.yaml")
    with pytest.raises(ConfigError, match="optimizer: unknown key"):
        load_run(config=path)


def test_run_config_round_trips_json():
    from cpgctl.config import RunConfig

    run = load_run(gait="caterpillar", architecture="circ-sense")
    assert RunConfig.from_json(run.to_json()) == run


def test_argument_beats_run_file_beats_defaults(tmp_path):
    path = write(tmp_path, {"gait": "ripple", "training": {"seed": 3, "duration": 5.0}}, "run.yaml")
    run = load_run(gait="caterpillar", config=path, seed=7)
    assert (run.gait.name, run.architecture.name) == ("caterpillar", "proposed")
    assert (run.training.seed, run.training.duration) == (7, 5.0)


def test_exponent_without_dot_is_a_number(tmp_path):
    """YAML 1.1 reads 2e-3 as a string; the strict models would then refuse a plain number."""
    path = tmp_path / "robot.yaml"
    path.write_text("timestep: 2e-3\n")
    assert load("robot", path).timestep == 0.002


@pytest.mark.parametrize("kind, data, field", [
    ("training", {"seed": 1.5}, "seed"),
    ("training", {"log_every": True}, "log_every"),
    ("network", {"dt": "0.01"}, "dt"),
    ("gait", {"name": "g", "swing_duration": 0.5, "swing_start": {True: 0, 2: 0, 3: 0, 4: 0, 5: 0, 6: 0}}, "swing_start"),
])
def test_numbers_are_strict(tmp_path, kind, data, field):
    with pytest.raises(ConfigError, match=field):
        load(kind, write(tmp_path, data))


def test_physics_steps_must_make_one_network_step(tmp_path):
    path = write(tmp_path, {"dt": 0.02}, "network.yaml")
    with pytest.raises(ConfigError, match=r"robot.timestep x robot.substeps \(0.002 s x 5\) must equal network.dt"):
        load_run(network=path)


def test_reserved_names_are_the_other_logs_of_a_run_folder():
    from cpgctl.config import RESERVED_NAMES
    from cpgctl.engine.evaluate import REFERENCE_LOG
    from cpgctl.engine.train import TRAIN_LOG

    assert {f"{n}.h5" for n in RESERVED_NAMES} == {TRAIN_LOG, REFERENCE_LOG}


def test_a_scenario_name_may_hold_a_dot(tmp_path):
    """Sweeps name scenario logs after their overrides (phase-shift-delta0.279)."""
    path = write(tmp_path, {"name": "phase-shift-delta0.279", "kind": "phase-shift"})
    assert load("scenario", path).name == "phase-shift-delta0.279"


def test_a_sensory_cut_cuts_a_leg(tmp_path):
    path = write(tmp_path, {"name": "s", "kind": "sensory-cut", "cut_legs": []})
    with pytest.raises(ConfigError, match="cut_legs"):
        load("scenario", path)


def test_a_gait_period_spans_ten_network_steps(tmp_path):
    gait = write(tmp_path, {**load("gait", "tripod").model_dump(), "period": 0.3}, "gait.yaml")
    network = write(tmp_path, {"dt": 0.05}, "network.yaml")
    robot = write(tmp_path, {"timestep": 0.01, "substeps": 5}, "robot.yaml")
    with pytest.raises(ConfigError, match=r"gait.period: must be at least 10 network steps \(10 dt = 0.5 s\), got 0.3"):
        load_run(gait=gait, network=network, robot=robot)


def test_architecture_order_is_the_papers_then_the_others_alphabetically():
    from cpgctl.config import architecture_order

    assert architecture_order(["proposed", "zeta", "self-sense", "alpha", "proposed"]) == \
        ["self-sense", "proposed", "alpha", "zeta"]
