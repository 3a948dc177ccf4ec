"""The MuJoCo hexapod: the only module that touches MuJoCo physics.

The model is ``cpgctl/robots/<robot.mjcf>`` (a PhantomX-class hexapod, see the comment at the top of
``phantomx.xml``). Its joint axes carry the sign convention of SPEC 1, so angles here are the
controller's angles with no sign arrays: coxa positive = retraction (foot backward), femur
positive = descend (foot down), tibia 0 = the stance.

Every name in the model is resolved once, in :class:`Hexapod`'s constructor, into index arrays;
the per-step calls are a few numpy gathers. Angles at this API are radians; the robot config keeps
degrees (``p_rest``, ``tibia_stance``, ``flip_tilt``).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from cpgctl.config import LEGS, RobotConfig

ROBOTS_DIR = Path(__file__).resolve().parent / "robots"

DESC_DEADBAND = 1e-3
"""rad/s: desc(k) needs femur velocity above this; a servo holding still jitters by ~1e-9 rad/s around 0,
which would otherwise read as a random 0/1. Walking femur speeds are 0.1-10 rad/s."""

_INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}


def build_spec(robot: RobotConfig) -> mujoco.MjSpec:
    """The robot's MJCF with the config applied: timestep, integrator, servo kp / kv / force on all actuators."""
    spec = mujoco.MjSpec.from_file(str(ROBOTS_DIR / robot.mjcf))
    spec.option.timestep = robot.timestep
    spec.option.integrator = _INTEGRATORS[robot.integrator]
    for act in spec.actuators:
        act.set_to_position(kp=robot.servo_kp, kv=robot.servo_kv)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-robot.servo_force, robot.servo_force]
    return spec


class Hexapod:
    """One simulated hexapod: reset, command the 12 controlled joints, step, read the 18 sensors.

    Joint order (SPEC 1): coxa(1..6), femur(1..6). Sensor order: touch(1..6), desc(1..6), back(1..6).
    """

    def __init__(self, robot: RobotConfig):
        self.robot = robot
        spec = build_spec(robot)
        self.model: mujoco.MjModel = spec.compile()
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self.mjcf_xml: str = spec.to_xml()
        """The exact model used (config applied), as MJCF text; reloads with MjModel.from_xml_string."""
        self.n_substeps: int = robot.substeps

        m = self.model
        obj = mujoco.mjtObj

        def ids(kind, names):
            out = np.array([mujoco.mj_name2id(m, kind, n) for n in names], dtype=np.intp)
            if (out < 0).any():
                missing = [n for n, i in zip(names, out) if i < 0]
                raise ValueError(f"{robot.mjcf}: no {kind.name} named {', '.join(missing)}")
            return out

        coxa_j = ids(obj.mjOBJ_JOINT, [f"coxa{k}" for k in LEGS])
        femur_j = ids(obj.mjOBJ_JOINT, [f"femur{k}" for k in LEGS])
        tibia_j = ids(obj.mjOBJ_JOINT, [f"tibia{k}" for k in LEGS])
        self._qadr = m.jnt_qposadr[np.concatenate([coxa_j, femur_j])]  # (12,) coxa, femur
        self._tibia_qadr = m.jnt_qposadr[tibia_j]  # (6,)
        self._coxa_qadr = m.jnt_qposadr[coxa_j]  # (6,)
        self._femur_vadr = m.jnt_dofadr[femur_j]  # (6,)
        self._act = ids(obj.mjOBJ_ACTUATOR, [f"{kind}{k}" for kind in ("coxa", "femur") for k in LEGS])  # (12,)
        self._tibia_act = ids(obj.mjOBJ_ACTUATOR, [f"tibia{k}" for k in LEGS])  # (6,)
        touch = ids(obj.mjOBJ_SENSOR, [f"touch{k}" for k in LEGS])
        self._touch_adr = m.sensor_adr[touch]  # (6,) first value ("found": number of contacts)
        self.foot_geoms = ids(obj.mjOBJ_GEOM, [f"foot{k}" for k in LEGS])  # (6,)
        self.torso_body = int(ids(obj.mjOBJ_BODY, ["torso"])[0])
        root = int(m.body_jntadr[self.torso_body])
        if root < 0 or m.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"{robot.mjcf}: body 'torso' must have a freejoint")
        self._root_qadr = int(m.jnt_qposadr[root])
        self._root_vadr = int(m.jnt_dofadr[root])

        self.rest = np.radians(np.repeat([robot.p_rest.coxa, robot.p_rest.femur], 6))  # (12,) rad
        self.tibia_stance = np.radians(robot.tibia_stance)  # rad
        self._back_threshold = np.radians(robot.p_rest.coxa)  # rad
        self._sensors = np.zeros(18)
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Standing pose (coxa, femur at p_rest; tibia at tibia_stance), feet just touching the floor, at rest."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._qadr] = self.rest
        d.qpos[self._tibia_qadr] = self.tibia_stance
        r = self._root_qadr
        d.qpos[r : r + 3] = (0.0, 0.0, 0.0)
        d.qpos[r + 3 : r + 7] = (1.0, 0.0, 0.0, 0.0)
        mujoco.mj_kinematics(m, d)
        foot_bottom = d.geom_xpos[self.foot_geoms, 2] - m.geom_size[self.foot_geoms, 0]
        d.qpos[r + 2] = -foot_bottom.min()
        d.ctrl[self._act] = self.rest
        d.ctrl[self._tibia_act] = self.tibia_stance
        mujoco.mj_forward(m, d)

    def command(self, p: np.ndarray) -> None:
        """Servo targets p (12,) radians for coxa(1..6), femur(1..6); the tibias stay at tibia_stance."""
        self.data.ctrl[self._act] = p

    def step(self) -> None:
        """Advance the physics by one network step: n_substeps physics steps of robot.timestep."""
        mujoco.mj_step(self.model, self.data, nstep=self.n_substeps)

    # ------------------------------------------------------------------ readings
    def sensors(self) -> np.ndarray:
        """(18,) in {0., 1.}: touch(1..6), desc(1..6), back(1..6) (SPEC 1).

        touch: the foot is in contact with the floor (from the last physics step's contacts);
        desc: femur angular velocity > DESC_DEADBAND (descending); back: coxa angle > p_rest.coxa (behind rest).
        A new array each call.
        """
        d, s = self.data, self._sensors
        s[0:6] = d.sensordata[self._touch_adr] > 0
        s[6:12] = d.qvel[self._femur_vadr] > DESC_DEADBAND
        s[12:18] = d.qpos[self._coxa_qadr] > self._back_threshold
        return s.copy()

    def joint_angles(self) -> np.ndarray:
        """(12,) measured angles, radians, coxa(1..6), femur(1..6)."""
        return self.data.qpos[self._qadr]

    def contact(self) -> np.ndarray:
        """(6,) in {0., 1.}: foot k touches the floor."""
        return (self.data.sensordata[self._touch_adr] > 0).astype(float)

    def base_pos(self) -> np.ndarray:
        """(3,) torso position in the world, metres (a copy)."""
        r = self._root_qadr
        return self.data.qpos[r : r + 3].copy()

    def base_quat(self) -> np.ndarray:
        """(4,) torso orientation quaternion (w, x, y, z) (a copy)."""
        r = self._root_qadr
        return self.data.qpos[r + 3 : r + 7].copy()

    def tilt(self) -> float:
        """Angle between the torso z-axis and world z, degrees."""
        _, x, y, _ = self.data.qpos[self._root_qadr + 3 : self._root_qadr + 7]
        zz = 1.0 - 2.0 * (x * x + y * y)  # world-z component of the torso z-axis (unit quaternion)
        return float(np.degrees(np.arccos(min(1.0, max(-1.0, zz)))))

    def yaw(self) -> float:
        """Heading of the torso x-axis in the world xy-plane, degrees in (-180, 180]."""
        w, x, y, z = self.data.qpos[self._root_qadr + 3 : self._root_qadr + 7]
        return float(np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))))

    def flipped(self) -> bool:
        """True when the torso tilts more than robot.flip_tilt degrees."""
        return self.tilt() > self.robot.flip_tilt

    def is_finite(self) -> bool:
        """qpos and qvel are all finite."""
        return bool(np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all())

    @property
    def time(self) -> float:
        """Simulated time, seconds."""
        return float(self.data.time)

