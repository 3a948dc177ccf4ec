"""The MuJoCo Warp backend (``--physics warp``) on Warp's CPU device: the same sensors, pose and closed loop as
MuJoCo C within float32 tolerances, buffers sized from the model and an overflow that stops the run in one line.

Skipped without the ``warp`` extra. Warp compiles its kernels once (about 30 s on a CPU, into its user cache);
warm, this module runs in about a minute on a shared 2-core machine, most of it in the closed-loop run.
"""

import h5py
import numpy as np
import pytest

pytest.importorskip("mujoco_warp")

from typer.testing import CliRunner  # noqa: E402

from cpgctl.cli.app import app  # noqa: E402
from cpgctl.config import load, load_run  # noqa: E402
from cpgctl.engine.train import train_many  # noqa: E402
from cpgctl.robot import warp  # noqa: E402
from cpgctl.robot.hexapod import HexapodBatch, Hexapod, PhysicsError  # noqa: E402
from cpgctl.robot.physics import kind_of, label, make_physics  # noqa: E402
from cpgctl.robot.world import World, check_physics  # noqa: E402
from cpgctl.store import runfolder  # noqa: E402
from cpgctl.store.log import LogError  # noqa: E402
from cpgctl.studies.sweep import train_batch_task  # noqa: E402

BASE_POS_TOL = 1e-4
"""m: the torso of a closed-loop run on MuJoCo Warp (float32) against MuJoCo C (float64) over its first 2.5 s
(measured: 1.5e-7 m at 3 s, seeds 0 and 1)."""
Q_TOL = 1e-3
"""rad: the measured joint angles over the same run."""


@pytest.fixture(scope="module")
def robot():
    return load_run().robot


def test_buffer_sizes_count_the_model_pairs(robot):
    """Hexapod on a plane: the torso box 4 contacts, 18 capsules 2 each, 6 foot spheres 1 each = 46; pyramidal
    friction cones of condim 3 take 4 rows per contact, and the 18 limited joints 1 row each: 46 x 4 + 18."""
    model = Hexapod(robot).model
    assert warp.buffer_sizes(model) == (46, 46 * 4 + 18)


def step_both(ours, theirs, p: np.ndarray, n: int) -> None:
    """n network steps of both physics with the same commands p, then a last read of each."""
    for _ in range(n):
        for ph in (ours, theirs):
            ph.read()
            ph.command(p)
            ph.step()
    ours.read(), theirs.read()


def test_read_gives_the_sensors_and_pose_of_mujoco_c(robot):
    """At the standing pose and after steps of the same commands, x and pose agree with ``HexapodBatch``."""
    ours, theirs = make_physics("warp", robot, 3), HexapodBatch(robot, 3)
    p = np.degrees(ours.template.rest) + np.array([[0.0], [3.0], [-3.0]]) * np.ones(12)
    step_both(ours, theirs, p, 5)
    assert ours.x.shape == (3, 18) and ours.pose.shape == (3, 25)
    np.testing.assert_allclose(ours.pose, theirs.pose, atol=1e-5)
    np.testing.assert_array_equal(ours.x[:, :12], theirs.x[:, :12])  # touch, desc (back: coxa at its threshold)
    assert ours.healthy().all()
    assert ours.label == label("warp") and label("warp").startswith("mujoco-warp 4.0.0 (")


@pytest.mark.slow
def test_a_short_training_agrees_with_mujoco_c(tmp_path):
    """The closed loop (controller, sensors, learning) of 2.5 s on both physics: the torso within BASE_POS_TOL,
    the joints within Q_TOL, nearly every sensor reading equal; each log names its physics. The Warp side runs
    as a sweep's worker runs it (``train_batch_task``: two trainings, one Warp batch), and again as a resumed
    sweep does: the kept logs are reused, not made again."""
    runs = [load_run(seed=s, duration=2.5) for s in (1, 2)]
    folders = [str(tmp_path / f"warp{s}") for s in (1, 2)]
    rows = train_batch_task(list(zip([r.to_json() for r in runs], folders)), None, "full", physics="warp")
    assert [r["status"] for r in rows] == ["complete", "complete"]
    (c,) = train_many([(runs[0], tmp_path / "mujoco")])
    with h5py.File(c.path) as fc, h5py.File(tmp_path / "warp1" / "train.h5") as fw:
        assert fc.attrs["physics"].startswith("mujoco 4.0.1 (C)")
        assert fw.attrs["physics"] == label("warp")
        assert np.abs(fc["robot/base_pos"][:] - fw["robot/base_pos"][:]).max() < BASE_POS_TOL
        assert np.abs(fc["robot/q"][:] - fw["robot/q"][:]).max() < Q_TOL
        assert (fc["sensors/x"][:] != fw["sensors/x"][:]).mean() < 0.01
        assert np.ptp(fw["robot/base_pos"][:, 0]) > 0.01  # it walked: the comparison is of motion, not of rest
        created = fw.attrs["created"]
    assert (tmp_path / "warp1" / "config.yaml").read_text().startswith(f"# physics: {label('warp')}\n")
    again = train_batch_task(list(zip([r.to_json() for r in runs], folders)), None, "full", physics="warp")
    assert [r["status"] for r in again] == ["complete", "complete"]
    with h5py.File(tmp_path / "warp1" / "train.h5") as fw:
        assert fw.attrs["created"] == created  # kept, not trained again
    assert kind_of(runfolder.read_attrs(c.path).get("physics")) == "mujoco" and kind_of(None) == "mujoco"


def test_an_overflow_stops_the_run_as_failed(tmp_path, monkeypatch):
    """Buffers that hold the six feet standing but not the 25 geom pairs the broadphase finds: the first step
    raises one line, the log is kept as failed."""
    monkeypatch.setattr(warp, "buffer_sizes", lambda model: (6, 24))
    with pytest.raises(LogError) as err:
        train_many([(load_run(duration=2.5), tmp_path / "run")], physics="warp")
    message = str(err.value)
    assert "\n" not in message and "overflowed MuJoCo Warp's buffers" in message and "status failed" in message
    assert (tmp_path / "run" / "train.failed.h5").is_file() and not (tmp_path / "run" / "train.h5").exists()


def test_the_robustness_worlds_run_or_are_refused(robot):
    """Slope, payload and damage step on Warp as on MuJoCo C; a height field is refused in one line."""
    for name in ("slope", "payload", "leg-damage"):
        sc = load("scenario", name)
        check_physics("warp", sc)
        world = World(robot, sc, damage_step=1)
        ours, theirs = world.physics(robot, 1, None, "warp"), world.physics(robot, 1, None, "mujoco")
        p = np.degrees(Hexapod(robot).rest)[None]
        step_both(ours, theirs, p, 3)
        np.testing.assert_allclose(ours.pose, theirs.pose, atol=1e-5, err_msg=name)
    with pytest.raises(PhysicsError, match="height field is refused"):
        check_physics("warp", load("scenario", "rough-terrain"))
    check_physics("mujoco", load("scenario", "rough-terrain"))


def test_cli_refuses_warp_without_the_extra(tmp_path, monkeypatch):
    import sys

    import cpgctl.robot

    monkeypatch.setitem(sys.modules, "cpgctl.robot.warp", None)  # as if mujoco-warp were not installed
    monkeypatch.delattr(cpgctl.robot, "warp", raising=False)
    result = CliRunner().invoke(app, ["train", "--physics", "warp", "--duration", "3", "--out", str(tmp_path / "r")])
    assert result.exit_code == 2
    assert "pip install 'cpgctl[warp]'" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "r").exists()
    result = CliRunner().invoke(app, ["bench", "--physics", "bullet"])
    assert result.exit_code == 2 and "must be one of mujoco, warp" in result.output
