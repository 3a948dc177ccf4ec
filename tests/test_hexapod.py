"""The MuJoCo hexapod: the model, the standing pose, the protocol §1 sign convention and sensors."""

import mujoco
import numpy as np
import pytest

from cpgctl.config import PerJoint, RobotConfig
from cpgctl.robot.hexapod import Hexapod

LEGS = range(6)  # index k-1 of leg k


@pytest.fixture(scope="module")
def hexapod():
    """The shipped robot (configs/robot/phantomx.yaml calibration)."""
    return Hexapod(RobotConfig())


@pytest.fixture(scope="module")
def model_pose():
    """The model's own reference pose (tibia 0, femur +40), for its kinematic conventions."""
    return Hexapod(RobotConfig(tibia_stance=0.0), p_rest=PerJoint(coxa=0.0, femur=40.0))


def hold(h: Hexapod, p: np.ndarray, seconds: float) -> None:
    h.command(p)
    for _ in range(round(seconds / (h.model.opt.timestep * h.n_substeps))):
        h.step()


def foot_xyz(h: Hexapod, coxa_deg=0.0, femur_deg=40.0, leg=None) -> np.ndarray:
    """(6, 3) foot centres, metres, from kinematics alone with the torso at its reset placement."""
    h.reset()
    q = h.rest.copy()
    legs = list(LEGS) if leg is None else [leg]
    q[legs] = np.radians(coxa_deg)
    q[[6 + k for k in legs]] = np.radians(femur_deg)
    h.data.qpos[h._qadr] = q
    mujoco.mj_kinematics(h.model, h.data)
    return h.data.geom_xpos[h.foot_geoms].copy()


def test_model(hexapod):
    m = hexapod.model
    assert 1.5 <= mujoco.mj_getTotalmass(m) <= 2.2
    hinges = m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    assert hinges.sum() == 18
    assert m.jnt_limited[hinges].all()
    assert m.nu == 18
    robot = hexapod.robot
    assert m.opt.timestep == robot.timestep
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], robot.servo_kp)
    np.testing.assert_allclose(m.actuator_biasprm[:, 1:3], [[-robot.servo_kp, -robot.servo_kv]] * 18)
    np.testing.assert_allclose(m.actuator_forcerange, [[-robot.servo_force, robot.servo_force]] * 18)
    assert m.actuator_forcelimited.all()


def test_config_applied_at_load():
    h = Hexapod(RobotConfig(servo_kp=9.0, servo_force=1.0, timestep=0.001, integrator="Euler"))
    assert h.model.opt.timestep == 0.001
    assert h.model.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    np.testing.assert_allclose(h.model.actuator_gainprm[:, 0], 9.0)
    np.testing.assert_allclose(h.model.actuator_forcerange[:, 1], 1.0)


def test_mjcf_xml_reloads(hexapod):
    m2 = mujoco.MjModel.from_xml_string(hexapod.mjcf_xml)
    m = hexapod.model
    assert (m2.nq, m2.nv, m2.nu, m2.nsensor) == (m.nq, m.nv, m.nu, m.nsensor)
    # to_xml writes angles in radians with 6 significant digits
    np.testing.assert_allclose(m2.jnt_range, m.jnt_range, atol=1e-5)
    np.testing.assert_allclose(m2.body_quat, m.body_quat, atol=1e-5)
    np.testing.assert_allclose(m2.jnt_axis, m.jnt_axis)
    np.testing.assert_allclose(m2.actuator_gainprm, m.actuator_gainprm)
    np.testing.assert_allclose(m2.body_mass, m.body_mass)
    assert m2.opt.timestep == m.opt.timestep


def test_reset_pose(hexapod):
    h = hexapod
    h.reset()
    np.testing.assert_allclose(h.joint_angles(), h.rest)
    np.testing.assert_allclose(h.data.ctrl[h._act], h.rest)
    bottom = h.data.geom_xpos[h.foot_geoms, 2] - h.model.geom_size[h.foot_geoms, 0]
    np.testing.assert_allclose(bottom, 0.0, atol=1e-9)
    assert h.time == 0.0 and not h.data.qvel.any()
    assert 0.08 < h.base_pos()[2] < 0.15


def test_standing_still(hexapod):
    h = hexapod
    h.reset()
    start = h.base_pos()
    hold(h, h.rest, 2.0)
    pos = h.base_pos()
    assert pos[2] > 0.07
    assert np.linalg.norm(pos[:2] - start[:2]) < 0.01
    assert h.tilt() < 5.0
    assert not h.flipped() and h.is_finite()
    np.testing.assert_array_equal(h.sensors()[0:6], 1.0)
    np.testing.assert_array_equal(h.contact(), 1.0)
    np.testing.assert_array_equal(h.sensors()[6:12], 0.0)  # a femur held still is not descending
    # only the feet touch the floor: the foot sphere is the outermost geometry at the tip
    geoms = {int(g) for c in h.data.contact[: h.data.ncon] for g in (c.geom1, c.geom2)}
    assert geoms <= set(h.foot_geoms.tolist()) | {mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")}
    np.testing.assert_allclose(h.joint_angles(), h.rest, atol=np.radians(3))


@pytest.mark.parametrize("leg", [0, 1, 3, 4])  # legs 1, 2, 4, 5
def test_touch_and_desc(hexapod, leg):
    h = hexapod
    h.reset()
    hold(h, h.rest, 0.3)
    lifted = h.rest.copy()
    lifted[6 + leg] = np.radians(0.0)  # femur flexion = lift
    h.command(lifted)
    going_up = []
    for _ in range(30):
        h.step()
        going_up.append(h.sensors()[6 + leg])
    hold(h, lifted, 0.5)
    s = h.sensors()
    expected = np.ones(6)
    expected[leg] = 0.0
    np.testing.assert_array_equal(s[0:6], expected)
    np.testing.assert_array_equal(h.contact(), expected)
    h.command(h.rest)  # descend again
    going_down = []
    for _ in range(4):  # the servo brings the foot down in about 0.05 s
        h.step()
        going_down.append(h.sensors()[6 + leg])
    assert not any(going_up[:4]) and all(going_down)
    hold(h, h.rest, 0.5)
    assert h.sensors()[leg] == 1.0


def test_back(hexapod):
    h = hexapod
    h.reset()
    for deg, expected in ((20.0, 1.0), (-20.0, 0.0)):
        p = h.rest.copy()
        p[:6] = np.radians(deg)
        hold(h, p, 0.5)
        np.testing.assert_array_equal(h.sensors()[12:18], expected)
        np.testing.assert_allclose(h.joint_angles()[:6], np.radians(deg), atol=np.radians(4))


def test_sign_convention_kinematics(model_pose):
    h = model_pose
    rest = foot_xyz(h)
    retracted = foot_xyz(h, coxa_deg=20.0)
    descended = foot_xyz(h, femur_deg=50.0)
    assert (retracted[:, 0] < rest[:, 0] - 0.01).all()  # coxa + moves every foot backward
    assert (descended[:, 2] < rest[:, 2] - 0.01).all()  # femur + moves every foot down
    # tibia 0 at the stance: the tibia points down (foot below the knee) and outward
    for k in LEGS:
        assert rest[k, 2] < h.data.xpos[h.model.geom_bodyid[h.foot_geoms[k]], 2] - 0.05
    # left legs on the left, right legs on the right, front ahead of hind (protocol §1 numbering)
    assert (rest[[0, 2, 4], 1] > 0.1).all() and (rest[[1, 3, 5], 1] < -0.1).all()
    assert rest[0, 0] > rest[4, 0] > rest[2, 0] and rest[1, 0] > rest[5, 0] > rest[3, 0]


def test_retraction_pushes_body_forward(model_pose):
    """A crude open-loop tripod (retract in stance, lift and protract in swing) walks towards +x."""
    h = model_pose
    h.reset()
    group_a = np.array([1, 0, 1, 0, 0, 1], bool)  # legs 1, 3, 6
    period, dt = 2.23, h.model.opt.timestep * h.n_substeps
    for i in range(round(3 * period / dt)):
        phase = 2 * np.pi * i * dt / period
        s = np.where(group_a, np.sin(phase), -np.sin(phase))
        c = np.where(group_a, np.cos(phase), -np.cos(phase))
        coxa = np.radians(25) * s
        femur = np.radians(40) - np.radians(25) * np.clip(-c, 0, None)  # lift while protracting
        h.command(np.concatenate([coxa, femur]))
        h.step()
    assert h.base_pos()[0] > 0.1
    assert h.tilt() < 10 and h.is_finite()


def test_batch_read_is_one_robot_read():
    """HexapodBatch.read (one gather from the state rows) gives each member the sensors and pose that
    Hexapod's own readings give for the same motion, bit for bit, in every sensor state."""
    from cpgctl.robot.hexapod import HexapodBatch

    robot = RobotConfig()
    batch, alone = HexapodBatch(robot, 3), [Hexapod(robot) for _ in range(3)]
    rng = np.random.default_rng(1)
    rest = np.degrees(alone[0].rest)
    seen = set()
    for t in range(150):
        p = rest + rng.uniform(-25, 25, size=(3, 12)) * (t % 40 < 20)  # swing, then hold still
        batch.read()
        for b, h in enumerate(alone):
            np.testing.assert_array_equal(batch.x[b], h.sensors())
            np.testing.assert_array_equal(batch.pose[b], np.concatenate(
                [h.joint_angles(), h.contact(), h.base_pos(), h.base_quat()]))
            seen.update((i, v) for i, v in enumerate(batch.x[b]))
            h.command(np.radians(p[b]))
            h.step()
        batch.command(p)
        batch.step()
    assert len(seen) == 36  # every sensor read both 0 and 1: each comparison was exercised
