"""The MuJoCo hexapod: the only module that touches MuJoCo physics.

The model is ``cpgctl/robot/models/<robot.mjcf>`` (a PhantomX-class hexapod, see the comment at the top of
``phantomx.xml``). Its joint axes carry the sign convention of protocol §1, so angles here are the
controller's angles with no sign arrays: coxa positive = retraction (foot backward), femur
positive = descend (foot down), tibia 0 = the stance.

Every name in the model is resolved once, in :class:`Hexapod`'s constructor, into index arrays;
the per-step calls are a few numpy gathers. Angles at this API are radians; the configs keep
degrees (the robot's ``tibia_stance``, ``flip_tilt``; the standing pose ``p_rest``, the modulation's resting
position of eq. 6).

:class:`Hexapod` is one robot on one MjData (tests, rendering, the standing pose); :class:`HexapodBatch`
is the physics of the closed loop: B robots of one config stepped together by ``mujoco.batch.Batch``
on a thread pool (bit-identical to one MjData each), read as (B, ...) arrays. It is the CPU backend
of the loop's ``Physics`` interface (``cpgctl.robot.physics``); ``cpgctl.robot.warp`` offers the same on MuJoCo Warp.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import mujoco.batch
import numpy as np

from cpgctl import compiled
from cpgctl.config import LEGS, CpgctlError, ModulationConfig, PerJoint, RobotConfig

ROBOTS_DIR = Path(__file__).resolve().parent / "models"

DESC_DEADBAND = 1e-3
"""rad/s: desc(k) needs femur velocity above this; a servo holding still jitters by ~1e-9 rad/s around 0,
which would otherwise read as a random 0/1. Walking femur speeds are 0.1-10 rad/s."""


class PhysicsError(CpgctlError, RuntimeError):
    """The physics cannot run (a missing extra, a model it cannot simulate) or overflowed its buffers: one line
    (raised by either backend of ``cpgctl.robot.physics``)."""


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


def sense(touch: np.ndarray, femur_qvel: np.ndarray, coxa_qpos: np.ndarray, back_threshold: float,
          out: np.ndarray) -> np.ndarray:
    """The 18 sensors (..., 18) in {0., 1.} of protocol §1 into ``out``, from the touch sensors' contact counts
    (..., 6), the femur velocities (..., 6, rad/s) and the coxa angles (..., 6, rad)."""
    np.greater(touch, 0, out=out[..., 0:6])
    np.greater(femur_qvel, DESC_DEADBAND, out=out[..., 6:12])
    np.greater(coxa_qpos, back_threshold, out=out[..., 12:18])
    return out


def tilt_deg(quat: np.ndarray) -> np.ndarray:
    """Angle between the torso z-axis and world z, degrees, from quaternions (..., 4) (w, x, y, z)."""
    x, y = quat[..., 1], quat[..., 2]
    zz = 1.0 - 2.0 * (x * x + y * y)  # world-z component of the torso z-axis (unit quaternion)
    return np.degrees(np.arccos(np.clip(zz, -1.0, 1.0)))


class Hexapod:
    """One simulated hexapod: reset, command the 12 controlled joints, step, read the 18 sensors.

    Joint order (protocol §1): coxa(1..6), femur(1..6). Sensor order: touch(1..6), desc(1..6), back(1..6).
    """

    def __init__(self, robot: RobotConfig, spec: mujoco.MjSpec | None = None, p_rest: PerJoint | None = None):
        """``p_rest``: the standing pose, the run's ``modulation.p_rest`` (None: the shipped calibration's)."""
        self.robot = robot
        p_rest = ModulationConfig().p_rest if p_rest is None else p_rest
        spec = build_spec(robot) if spec is None else spec  # another spec: a changed world (cpgctl.robot.world)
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

        self.rest = np.radians(np.repeat([p_rest.coxa, p_rest.femur], 6))  # (12,) rad
        self.tibia_stance = np.radians(robot.tibia_stance)  # rad
        self._back_threshold = np.radians(p_rest.coxa)  # rad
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
        """(18,) in {0., 1.}: touch(1..6), desc(1..6), back(1..6) (protocol §1).

        touch: the foot is in contact with the floor (from the last physics step's contacts);
        desc: femur angular velocity > DESC_DEADBAND (descending); back: coxa angle > p_rest.coxa (behind rest).
        A new array each call.
        """
        d = self.data
        return sense(d.sensordata[self._touch_adr], d.qvel[self._femur_vadr], d.qpos[self._coxa_qadr],
                     self._back_threshold, np.empty(18))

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
        return float(tilt_deg(self.data.qpos[self._root_qadr + 3 : self._root_qadr + 7]))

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



POSE_SIZE = 25
"""A pose row: q (12, rad), contact (6), base_pos (3, m), quat (4) (``HexapodBatch.pose``)."""


class HexapodBatch:
    """B hexapods of one robot config, stepped together on ``nthread`` threads (default: one per core).

    Per step: :meth:`read` fills ``x`` (B, 18) sensors and ``pose`` (B, 25) = q (12), contact (6),
    base_pos (3), quat (4) in one gather from the simulations' state rows (``pose`` is a view of the gathered
    rows); :meth:`command` sets the servo
    targets from commanded angles in degrees (B, 12); :meth:`step` advances the given members by one
    network step (robot.substeps physics steps). Starts at the standing pose (:meth:`Hexapod.reset`).
    """

    def __init__(self, robot: RobotConfig, n: int = 1, nthread: int | None = None,
                 spec: mujoco.MjSpec | None = None, p_rest: PerJoint | None = None):
        self.template = Hexapod(robot, spec, p_rest)
        self.robot, self.n = robot, n
        self.model, self.mjcf_xml = self.template.model, self.template.mjcf_xml
        self.label = f"mujoco {mujoco.__version__} (C)"  # the logs' physics attribute (physics.label)
        nthread = min(n, os.cpu_count() or 1) if nthread is None else nthread
        self.sims = mujoco.batch.Batch(self.model, n, nthread=nthread if n > 1 else 1)
        self._sensordata = self.sims.bind("sensordata")  # bound before the first call (outputs refresh per call)
        self._ctrl = self.sims.bind("ctrl")
        h = self.template
        state = self.sims.state

        def offset(name):  # column of a state field inside the state rows
            return (self.sims.bind(name).ctypes.data - state.ctypes.data) // state.itemsize

        qpos, qvel = offset("qpos"), offset("qvel")
        self._qpos, self._qvel = self.sims.bind("qpos"), self.sims.bind("qvel")
        r = h._root_qadr
        # one gather from the state rows into raw = pose (25: q, contact, base_pos, quat) | femur qvel (6) | coxa
        # qpos (6); the contact columns gather a placeholder (column 0) that read() overwrites
        self._gather = np.concatenate([qpos + h._qadr, np.zeros(6, dtype=np.intp), qpos + np.arange(r, r + 7),
                                       qvel + h._femur_vadr, qpos + h._coxa_qadr])
        self._raw = np.empty((n, len(self._gather)))
        self.pose = self._raw[:, :POSE_SIZE]
        self._motion = self._raw[:, POSE_SIZE:]  # femur qvel, coxa qpos: the desc and back sensors' inputs
        self._motion_threshold = np.repeat([DESC_DEADBAND, h._back_threshold], 6)  # as sense() compares them
        self.x = np.empty((n, 18))
        self.q, self.contact = self.pose[:, 0:12], self.pose[:, 12:18]
        self.base_pos, self.quat = self.pose[:, 18:21], self.pose[:, 21:25]
        touch = h._touch_adr
        step = touch[1] - touch[0] if len(touch) > 1 else 1
        regular = step > 0 and np.array_equal(touch, touch[0] + step * np.arange(len(touch)))
        self._touch = slice(touch[0], touch[-1] + 1, step) if regular else touch  # a view when evenly spaced
        act = h._act
        self._act = slice(act[0], act[0] + 12) if np.array_equal(act, act[0] + np.arange(12)) else act
        self._ctrl_act = self._ctrl[:, self._act] if isinstance(self._act, slice) else None  # a view of the rows
        self._rad = np.empty((n, 12))
        copies = compiled.copies()  # None: numpy below
        self._copies = copies
        if copies is not None:  # the compiled calls' arguments, bound once (all updated in place)
            self._read_args = (self.sims.state, self._sensordata, self._gather, np.array(touch, dtype=np.intp),
                               self._motion_threshold, self._raw, self.x)
            self._ctrl_cols = np.asarray(offset("ctrl") + act, dtype=np.intp)  # the actuators' columns of the rows
            self._p_shape = (n, 12)
        self.reset()

    def reset(self) -> None:
        """Every member at the standing pose, at rest."""
        self.template.reset()
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        row = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.template.data, row, spec)
        self.sims.state[:] = row
        self.sims.forward()

    def read(self) -> None:
        """Fill ``x`` and ``pose`` from the current state (the sensors of the last physics step): one gather
        from the state rows and two comparisons, the values of :func:`sense` (compiled: ``cpgctl.compiled.rows``)."""
        if self._copies is not None:
            self._copies.read(*self._read_args)
            return
        self.sims.state.take(self._gather, axis=1, out=self._raw)
        np.greater(self._sensordata[:, self._touch], 0, out=self.x[:, 0:6])
        np.greater(self._motion, self._motion_threshold, out=self.x[:, 6:18])
        self.contact[...] = self.x[:, 0:6]

    def command(self, p_deg: np.ndarray) -> None:
        """Servo targets from commanded angles p (B, 12), degrees, coxa(1..6), femur(1..6)."""
        if self._copies is not None and type(p_deg) is np.ndarray and p_deg.shape == self._p_shape \
                and p_deg.dtype == np.float64:  # the loop's p (else numpy converts and broadcasts)
            self._copies.command(p_deg, self.sims.state, self._ctrl_cols)
        elif self._ctrl_act is not None:  # the actuators' controls are adjacent: convert into the state rows
            np.radians(p_deg, out=self._ctrl_act)
        else:
            self._ctrl[:, self._act] = np.radians(p_deg, out=self._rad)

    def step(self, members: np.ndarray | None = None) -> None:
        """Advance the members (indices; None: all) by one network step: robot.substeps physics steps."""
        self.sims.step(members, nstep=self.robot.substeps)

    def set_model(self, model: mujoco.MjModel) -> None:
        """Go on with every member on ``model`` (the same layout: a damaged robot)."""
        self.sims.set_models(model)

    def get_state(self, b: int) -> np.ndarray:
        """A copy of member b's mjSTATE_INTEGRATION row (what ``mujoco.mj_getState`` gives)."""
        return self.sims.state[b].copy()

    def set_state(self, b: int, row: np.ndarray) -> None:
        """Member b's mjSTATE_INTEGRATION row (as ``mujoco.mj_setState``); the derived fields (sensordata) follow
        at its next step."""
        self.sims.state[b] = row

    def healthy(self) -> np.ndarray:
        """(B,) the member's qpos and qvel are finite and its torso tilts at most robot.flip_tilt degrees."""
        qpos, qvel = self._qpos, self._qvel
        finite = np.isfinite(qpos).all(axis=1) & np.isfinite(qvel).all(axis=1)
        r = self.template._root_qadr
        with np.errstate(invalid="ignore"):
            return finite & ~(tilt_deg(qpos[:, r + 3:r + 7]) > self.robot.flip_tilt)
