"""The MuJoCo Warp backend of the loop's physics: B hexapods as B worlds of one ``mujoco_warp`` Data, stepped
together by Warp kernels in float32, on the GPU when one is present, else on Warp's CPU device.

The model is the same compiled MjModel as MuJoCo C's (``hexapod.Hexapod``: the config and a scenario's
world applied) and the worlds start from the same standing pose. Per network step, two small kernels of
this module do what ``HexapodBatch.read/command`` do, on the device and without a per-robot loop: one
gathers the sensors x (B, 18) and the pose (B, 25) from ``qpos``, ``qvel`` and ``sensordata`` (one
copy to the host), one writes the commanded angles (B, 12), degrees, into ``ctrl`` as radians.

Contact and constraint buffers are sized from the model (:func:`buffer_sizes`), and every network step
checks Warp's overflow flags: an overflow raises ``PhysicsError`` (one line) instead of letting the worlds
go on with contacts or constraints dropped.

Warp compiles its kernels once (30-90 s on a CPU) into its user cache (``warp.config.kernel_cache_dir``,
by default ``~/.cache/warp/<version>``); later processes load them from there (seconds; tens of seconds on a
loaded 2-core machine, docs/warp.md).
"""

from __future__ import annotations

from importlib import metadata

import mujoco
import mujoco_warp as mjw
import numpy as np
import warp as wp

from cpgctl.config import PerJoint, RobotConfig
from cpgctl.robot.hexapod import DESC_DEADBAND, POSE_SIZE, Hexapod, PhysicsError, tilt_deg

wp.config.quiet = True  # no start-up banner and no line per module loaded (the progress bar is the user's view)
wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)

BUFFER_FLAGS = (mjw.OverflowType.NEFC | mjw.OverflowType.NJMAX_NNZ | mjw.OverflowType.BROADPHASE
                | mjw.OverflowType.NARROWPHASE | mjw.OverflowType.CCD | mjw.OverflowType.HFIELD
                | mjw.OverflowType.CONTACT_MATCH | mjw.OverflowType.NVMAX | mjw.OverflowType.EPA_HORIZON)
"""The overflows that mean lost contacts or constraints (not the solver's iteration limits, which MuJoCo C
reaches silently too)."""

_PLANE_CONTACTS = {int(mujoco.mjtGeom.mjGEOM_SPHERE): 1, int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): 1,
                   int(mujoco.mjtGeom.mjGEOM_CAPSULE): 2}
"""Most contacts of a geom with a plane (else 4: a box, cylinder or mesh); two convex geoms make at most 8,
a pair with a height field up to ``mujoco.mjMAXCONPAIR``."""


def _version() -> str:
    try:
        return metadata.version("mujoco-warp")
    except metadata.PackageNotFoundError:
        return getattr(mjw, "__version__", "unknown")


def device() -> wp.context.Device:
    """Where the worlds run: the first GPU when one is present, else the CPU."""
    wp.init()
    return wp.get_device("cuda:0") if wp.is_cuda_available() else wp.get_device("cpu")


def label() -> str:
    """``mujoco-warp <version> (<device>)``, e.g. ``mujoco-warp 4.0.0 (cpu)``, ``... (cuda:0 NVIDIA H100)``."""
    dev = device()
    where = f"{dev.alias} {dev.name}" if dev.is_cuda else "cpu"
    return f"mujoco-warp {_version()} ({where})"


def buffer_sizes(model: mujoco.MjModel) -> tuple[int, int]:
    """(nconmax, njmax) per world: the most contacts the model's geom pairs can make (every pair that passes the
    contype/conaffinity filter, and the explicit pairs, at their most contacts each) and the constraint rows
    they and the model's limits, friction losses and equalities can take."""
    t, ct, ca, body = model.geom_type.tolist(), model.geom_contype, model.geom_conaffinity, model.geom_bodyid
    G = mujoco.mjtGeom
    hfield, plane, sphere = int(G.mjGEOM_HFIELD), int(G.mjGEOM_PLANE), int(G.mjGEOM_SPHERE)

    def most(g1: int, g2: int) -> int:
        if hfield in (t[g1], t[g2]):
            return mujoco.mjMAXCONPAIR
        if plane in (t[g1], t[g2]):  # the other geom's contacts with a plane
            return _PLANE_CONTACTS.get(t[g2] if t[g1] == plane else t[g1], 4)
        return 1 if sphere in (t[g1], t[g2]) else 8  # two convex geoms (box-box: up to 8)

    ncon = sum(most(i, j) for i in range(model.ngeom) for j in range(i + 1, model.ngeom)
               if body[i] != body[j] and ((ct[i] & ca[j]) or (ct[j] & ca[i])))
    ncon += sum(most(int(g1), int(g2)) for g1, g2 in zip(model.pair_geom1, model.pair_geom2))
    ncon = max(ncon, 1)
    condim = int(model.geom_condim.max(initial=3))
    rows = 1 if condim == 1 else condim if model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else 2 * (condim - 1)
    njmax = (ncon * rows + int(model.jnt_limited.sum()) + int((model.dof_frictionloss > 0).sum())
             + int(model.tendon_limited.sum()) + 6 * model.neq)
    return ncon, max(njmax, 1)


@wp.kernel
def _read_kernel(qpos: wp.array2d(dtype=wp.float32), qvel: wp.array2d(dtype=wp.float32),
                 sensordata: wp.array2d(dtype=wp.float32), pose_qadr: wp.array(dtype=wp.int32),
                 touch_adr: wp.array(dtype=wp.int32), femur_vadr: wp.array(dtype=wp.int32),
                 coxa_qadr: wp.array(dtype=wp.int32), back: wp.float32, deadband: wp.float32,
                 out: wp.array2d(dtype=wp.float32)):
    """One world's row of ``out``: pose (25) = q (12), contact (6), base_pos (3), quat (4) | x (18)."""
    w = wp.tid()
    for j in range(12):
        out[w, j] = qpos[w, pose_qadr[j]]
    for j in range(7):
        out[w, 18 + j] = qpos[w, pose_qadr[12 + j]]
    for k in range(6):
        touch = wp.where(sensordata[w, touch_adr[k]] > 0.0, 1.0, 0.0)
        out[w, 12 + k] = touch
        out[w, 25 + k] = touch
        out[w, 31 + k] = wp.where(qvel[w, femur_vadr[k]] > deadband, 1.0, 0.0)
        out[w, 37 + k] = wp.where(qpos[w, coxa_qadr[k]] > back, 1.0, 0.0)


@wp.kernel
def _command_kernel(p_deg: wp.array2d(dtype=wp.float32), act: wp.array(dtype=wp.int32),
                    ctrl: wp.array2d(dtype=wp.float32)):
    w, j = wp.tid()
    ctrl[w, act[j]] = p_deg[w, j] * wp.float32(0.017453292519943295)  # degrees -> radians


class WarpBatch:
    """B hexapods of one robot config as B worlds of MuJoCo Warp; the loop's ``Physics`` (see ``HexapodBatch``).

    :meth:`read` fills ``x`` (B, 18) and ``pose`` (B, 25) (float64 on the host, from float32 physics);
    :meth:`command` takes commanded angles (B, 12), degrees; :meth:`step` advances every world by one
    network step (robot.substeps physics steps) and raises ``PhysicsError`` on a buffer overflow of a
    member still running. Warp steps all worlds at once: a member that stopped goes on being simulated,
    unread (its flags are not checked)."""

    def __init__(self, robot: RobotConfig, n: int = 1, spec: mujoco.MjSpec | None = None,
                 p_rest: PerJoint | None = None):
        self.template = Hexapod(robot, spec, p_rest)
        self.robot, self.n = robot, n
        self.model, self.mjcf_xml = self.template.model, self.template.mjcf_xml
        if self.model.nhfield:
            raise PhysicsError("--physics warp: a model with a height field is refused (world.check_physics)")
        self.device = device()
        self.label = label()
        self.nconmax, self.njmax = buffer_sizes(self.model)
        h = self.template
        with wp.ScopedDevice(self.device):
            try:
                self.mw = mjw.put_model(self.model)
                self.mw.opt.warn_overflow = 0  # Warp's own printf per kernel; step() raises one line instead
            except (NotImplementedError, ValueError) as err:
                raise PhysicsError(f"--physics warp: MuJoCo Warp cannot simulate {robot.mjcf} as changed here: "
                                   f"{str(err).splitlines()[0]}") from None
            try:
                self.data = mjw.put_data(self.model, h.data, nworld=n, nconmax=self.nconmax, njmax=self.njmax)
            except ValueError as err:  # the standing pose alone overflows the buffers
                raise PhysicsError(f"--physics warp: {str(err).splitlines()[0]} (nconmax {self.nconmax}, "
                                   f"njmax {self.njmax} per world)") from None
            i32 = lambda a: wp.array(np.asarray(a, dtype=np.int32))  # noqa: E731
            r = h._root_qadr
            self._read_args = [self.data.qpos, self.data.qvel, self.data.sensordata,
                               i32(np.concatenate([h._qadr, np.arange(r, r + 7)])), i32(h._touch_adr),
                               i32(h._femur_vadr), i32(h._coxa_qadr), float(h._back_threshold), DESC_DEADBAND]
            self._out = wp.zeros((n, POSE_SIZE + 18), dtype=wp.float32)
            self._p = wp.zeros((n, 12), dtype=wp.float32)
            self._act = i32(h._act)
        cuda = self.device.is_cuda
        # host sides of the two transfers (on the CPU device, the device arrays themselves)
        self._out_host = wp.zeros_like(self._out, device="cpu", pinned=True) if cuda else self._out
        self._p_host = wp.zeros_like(self._p, device="cpu", pinned=True) if cuda else self._p
        self._out_np, self._p_np = self._out_host.numpy(), self._p_host.numpy()
        self._overflow = wp.zeros(n, dtype=wp.int32, device="cpu", pinned=cuda) if cuda else self.data.overflow
        self._graph = None  # the substeps as one CUDA graph (on a GPU), captured at the first step
        raw = np.zeros((n, POSE_SIZE + 18))
        self.pose, self.x = raw[:, :POSE_SIZE], raw[:, POSE_SIZE:]
        self._raw = raw

    def read(self) -> None:
        """Fill ``x`` and ``pose`` from the current state (the sensors of the last physics step)."""
        wp.launch(_read_kernel, dim=self.n, inputs=self._read_args, outputs=[self._out], device=self.device)
        if self._out_host is not self._out:
            wp.copy(self._out_host, self._out)
        wp.synchronize_device(self.device)
        self._raw[...] = self._out_np

    def command(self, p_deg: np.ndarray) -> None:
        """Servo targets from commanded angles p (B, 12), degrees, coxa(1..6), femur(1..6)."""
        self._p_np[...] = p_deg
        if self._p_host is not self._p:
            wp.copy(self._p, self._p_host)
        wp.launch(_command_kernel, dim=(self.n, 12), inputs=[self._p, self._act], outputs=[self.data.ctrl],
                  device=self.device)

    def _substeps(self) -> None:
        for _ in range(self.robot.substeps):
            mjw.step(self.mw, self.data)

    def step(self, members: np.ndarray | None = None) -> None:
        """Advance every world by one network step (robot.substeps physics steps); PhysicsError on an overflow
        of one of ``members`` (indices; None: all)."""
        with wp.ScopedDevice(self.device):
            if not self.device.is_cuda:
                self._substeps()
            else:
                if self._graph is None:
                    with wp.ScopedCapture() as capture:
                        self._substeps()
                    self._graph = capture.graph
                wp.capture_launch(self._graph)
                wp.copy(self._overflow, self.data.overflow)
        wp.synchronize_device(self.device)
        flags = self._overflow.numpy() if members is None else self._overflow.numpy()[members]
        if (bad := np.flatnonzero(flags & int(BUFFER_FLAGS))).size:
            b = int(bad[0]) if members is None else int(members[bad[0]])
            what = mjw.OverflowType(int(flags[bad[0]]) & int(BUFFER_FLAGS))
            raise PhysicsError(f"--physics warp: member {b} overflowed MuJoCo Warp's buffers ({what.name}; "
                               f"nconmax {self.nconmax}, njmax {self.njmax} per world): the run is stopped")

    def healthy(self) -> np.ndarray:
        """(B,) the member's qpos and qvel are finite and its torso tilts at most robot.flip_tilt degrees."""
        qpos, qvel = self.data.qpos.numpy(), self.data.qvel.numpy()
        finite = np.isfinite(qpos).all(axis=1) & np.isfinite(qvel).all(axis=1)
        r = self.template._root_qadr
        with np.errstate(invalid="ignore"):
            return finite & ~(tilt_deg(qpos[:, r + 3:r + 7].astype(np.float64)) > self.robot.flip_tilt)

    def set_model(self, model: mujoco.MjModel) -> None:
        """Go on with every world on ``model`` (the same layout: a damaged robot)."""
        with wp.ScopedDevice(self.device):
            self.mw = mjw.put_model(model)
            self.mw.opt.warn_overflow = 0
        self._graph = None
