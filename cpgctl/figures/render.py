"""MuJoCo offscreen rendering of the hexapod from a log (Fig. 2c, ``--video``).

The logs do not hold the full qpos, so a pose is rebuilt from what they do hold: the torso
position ``robot/base_pos`` (m) and orientation ``robot/quat`` (w, x, y, z), the measured coxa and
femur angles ``robot/q`` (rad), and the tibia at the robot config's stance angle. Rendering uses
the headless backend that ``cpgctl/__init__.py`` selects (MUJOCO_GL=egl) before mujoco loads.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np

from cpgctl.analysis.metrics import yaw_deg
from cpgctl.config import LEGS, ROBUSTNESS_KINDS, load
from cpgctl.robot.hexapod import Hexapod
from cpgctl.robot.world import model_from_log
from cpgctl.store.log import LogError, load_arrays, open_log

#: Frames per second of ``walk.mp4``; log rows are sampled every 1 / (fps * dt) steps.
VIDEO_FPS = 25
TRAIL_SECONDS = 20.0
"""Length of the torso path drawn on the floor behind the robot, seconds."""
TRAIL_SEGMENTS = 80
"""At most this many capsules draw the path (each costs render time)."""


def model_from_attrs(attrs: dict) -> mujoco.MjModel:
    """The exact model a log was made with (its ``mjcf`` attribute), else the shipped robot."""
    xml = attrs.get("mjcf")
    if xml:
        return mujoco.MjModel.from_xml_string(xml)
    return Hexapod(load("robot", "phantomx")).model


class Poser:
    """Writes a logged pose into qpos; joint and body names resolved once."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        j = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)  # noqa: E731
        names = [f"{kind}{k}" for kind in ("coxa", "femur") for k in LEGS]
        ids = np.array([j(n) for n in names] + [j(f"tibia{k}") for k in LEGS])
        if (ids < 0).any():
            raise ValueError("model lacks the coxaK / femurK / tibiaK joints")
        self._q_adr = model.jnt_qposadr[ids[:12]]
        self._tibia_adr = model.jnt_qposadr[ids[12:]]
        torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self._root = int(model.jnt_qposadr[model.body_jntadr[torso]])

    def qpos(self, base_pos: np.ndarray, quat: np.ndarray, q: np.ndarray, tibia: float) -> np.ndarray:
        """qpos for torso at ``base_pos`` (3,) m with orientation ``quat`` (w, x, y, z); joints ``q``
        (12,) rad in the order coxa(1..6), femur(1..6), every tibia at ``tibia`` rad."""
        qpos = self.model.qpos0.copy()
        r = self._root
        qpos[r : r + 3] = base_pos
        qpos[r + 3 : r + 7] = np.asarray(quat, float) / np.linalg.norm(quat)
        qpos[self._q_adr] = q
        qpos[self._tibia_adr] = tibia
        return qpos


class FrameRenderer:
    """Offscreen frames of the hexapod: an oblique camera that follows the torso, with the torso's
    recent path drawn on the floor."""

    def __init__(self, model: mujoco.MjModel, width: int = 800, height: int = 600, shadows: bool = True):
        width = min(width, model.vis.global_.offwidth)
        height = min(height, model.vis.global_.offheight)
        model = copy.copy(model)  # brighter headlight for offscreen frames, the caller's model untouched
        model.vis.headlight.ambient[:] = 0.35
        model.vis.headlight.diffuse[:] = 0.7
        self.model = model
        self.data = mujoco.MjData(model)
        self.renderer = mujoco.Renderer(model, height, width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = 0.85
        self.camera.elevation = -28.0
        self.shadows = shadows
        """Shadows triple the time of a software-rendered frame; videos go without."""

    def render(self, qpos: np.ndarray, lookat: np.ndarray, azimuth: float, trail: np.ndarray | None = None) -> np.ndarray:
        """One RGB frame (H, W, 3) uint8 of pose ``qpos``, the camera aimed at ``lookat`` (3,) m from
        ``azimuth`` degrees. trail: (n, 3) torso positions (m) drawn as a line on the floor.
        """
        d = self.data
        d.qpos[:] = qpos
        mujoco.mj_forward(self.model, d)
        self.camera.lookat[:] = (lookat[0], lookat[1], 0.6 * lookat[2])
        self.camera.azimuth = azimuth
        self.renderer.update_scene(d, camera=self.camera)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        if trail is not None and len(trail) > 1:
            self._add_trail(np.asarray(trail, float))
        return self.renderer.render().copy()

    def _add_trail(self, trail: np.ndarray) -> None:
        scene = self.renderer.scene
        pts = trail[:: max(1, len(trail) // TRAIL_SEGMENTS)].copy()
        pts[:, 2] = 0.002
        rgba = np.array([0.85, 0.15, 0.1, 0.9], np.float32)
        for a, b in zip(pts[:-1], pts[1:]):
            if scene.ngeom >= scene.maxgeom or np.allclose(a, b):
                continue
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, 3.0, a, b)
            scene.ngeom += 1

    def close(self) -> None:
        self.renderer.close()


def render_log_frames(model: mujoco.MjModel, base_pos: np.ndarray, quat: np.ndarray, q: np.ndarray, *,
                      rows: np.ndarray, tibia: float, dt: float, width: int = 800, height: int = 600,
                      azimuth: float | None = None, trail_seconds: float = TRAIL_SECONDS,
                      shadows: bool = True) -> list[np.ndarray]:
    """Frames of the logged rows ``rows`` (indices into base_pos (T, 3) m, quat (T, 4), q (T, 12) rad);
    tibia in rad, dt the log's step (s).

    ``azimuth`` None: the camera looks at the robot's front-left side (heading of the first frame
    + 210 deg) and keeps that direction, so that turning shows.
    """
    poser = Poser(model)
    fr = FrameRenderer(model, width, height, shadows)
    try:
        az = float(yaw_deg(quat[rows[0]])) + 210.0 if azimuth is None else azimuth
        n_trail = int(round(trail_seconds / dt))
        frames = []
        for r in rows:
            qpos = poser.qpos(base_pos[r], quat[r], q[r], tibia)
            trail = base_pos[max(0, r - n_trail) : r + 1]
            frames.append(fr.render(qpos, base_pos[r], az, trail))
        return frames
    finally:
        fr.close()


def write_video(path: Path, frames: list[np.ndarray], fps: int = VIDEO_FPS) -> Path:
    """An H.264 MP4 of the frames (imageio with imageio-ffmpeg)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with imageio.get_writer(path, fps=fps, codec="libx264", quality=7, macro_block_size=8) as w:
        for f in frames:
            w.append_data(f)
    return path


# --------------------------------------------------------------------------- robustness scenarios (issue 13)
DAMAGED_RGBA = (0.9, 0.1, 0.1, 1.0)
"""Colour of the damaged leg in a leg-damage video, from the step of the damage on."""


def scenario_model(attrs: dict, terrain: np.ndarray | None = None, damaged: bool = False) -> mujoco.MjModel:
    """The model a robustness scenario log ran on (``cpgctl.robot.world``): its world, its terrain restored from the
    log's ``world/terrain``, and with ``damaged`` the damaged model, the damaged leg drawn red."""
    model = model_from_log(attrs, terrain, damaged and "mjcf_damaged" in attrs)
    scenario = json.loads(attrs.get("scenario", "{}"))
    leg = (scenario.get("damage") or {}).get("leg")
    if damaged and leg is not None:
        for part in ("coxa", "femur", "tibia"):
            g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{part}{leg}")
            if g >= 0:
                model.geom_rgba[g] = DAMAGED_RGBA
    return model


def gravity_tilt(model: mujoco.MjModel) -> np.ndarray:
    """Quaternion (w, x, y, z) that turns the model's gravity to -z (a slope made by tilted gravity drawn tilted)."""
    g = np.asarray(model.opt.gravity, float)
    if not np.linalg.norm(g[:2]):
        return np.array([1.0, 0.0, 0.0, 0.0])
    a = np.arctan2(-g[0], -g[2])  # the slope angle about y
    return np.array([np.cos(-a / 2), 0.0, np.sin(-a / 2), 0.0])


def render_scenario_frames(attrs: dict, arrays: dict, rows: np.ndarray, tibia: float, dt: float,
                           width: int = 640, height: int = 480) -> list[np.ndarray]:
    """Frames of a robustness scenario log's rows: its world (terrain, payload; a slope drawn tilted) and, from
    its ``damage_step`` on, the damaged model's geometry with the damaged leg red (one renderer: the damaged
    model has the same layout, its drawn fields are copied in at that step)."""
    terrain = arrays.get("world/terrain")
    step = int(attrs.get("damage_step", -1)) if "mjcf_damaged" in attrs else -1
    damaged = scenario_model(attrs, terrain, True) if step >= 0 else None
    model = scenario_model(attrs, terrain)
    poser, fr = Poser(model), FrameRenderer(model, width, height, shadows=False)
    tilt = gravity_tilt(model)
    frames = []
    try:
        az = float(yaw_deg(arrays["robot/quat"][rows[0]])) + 210.0
        for r in rows:
            if damaged is not None and r >= step:
                for name in _DRAWN:
                    getattr(fr.model, name)[...] = getattr(damaged, name)
                damaged = None
            qpos = poser.qpos(arrays["robot/base_pos"][r], arrays["robot/quat"][r], arrays["robot/q"][r], tibia)
            frames.append(_render_tilted(fr, qpos, arrays["robot/base_pos"][r], az, tilt,
                                         arrays["robot/base_pos"][max(0, r - int(TRAIL_SECONDS / dt)):r + 1]))
    finally:
        fr.close()
    return frames


_DRAWN = ("geom_size", "geom_pos", "geom_quat", "geom_rgba", "geom_rbound", "geom_aabb", "body_pos", "body_quat")
"""Model fields a frame draws from that a damage may change (a shorter tibia, the red leg)."""


def _rotate(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, np.asarray(v, float), np.asarray(quat, float))
    return out


def _render_tilted(fr: FrameRenderer, qpos, lookat, azimuth, tilt, trail) -> np.ndarray:
    """A frame with the whole scene turned by ``tilt`` (mjvScene's model transform) and the camera aimed at the
    turned torso."""
    d = fr.data
    d.qpos[:] = qpos
    mujoco.mj_forward(fr.model, d)
    turned = _rotate(tilt, lookat)
    fr.camera.lookat[:] = (turned[0], turned[1], turned[2] - 0.4 * lookat[2])
    fr.camera.azimuth = azimuth
    fr.renderer.update_scene(d, camera=fr.camera)
    scene = fr.renderer.scene
    scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = fr.shadows
    if tilt[0] != 1.0:
        scene.enabletransform = 1
        scene.rotate[:] = tilt
        scene.translate[:] = 0.0
        scene.scale = 1.0
    if trail is not None and len(trail) > 1:
        fr._add_trail(np.asarray(trail, float))
    return fr.renderer.render().copy()


def scenario_videos(folder: Path, out: Path, seconds: float = 8.0) -> list[Path]:
    """``out/<scenario>.mp4`` for every robustness scenario log of a run folder that holds the joint angles
    (``--log full``): 8 s in real time from 2 s before the onset (a damage, the noise), or the last 8 s (a world)."""
    written = []
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            with open_log(path) as f:
                if f.attrs.get("kind") not in ROBUSTNESS_KINDS or "robot/q" not in f:
                    continue
        except LogError:
            continue
        arrays, attrs = load_arrays(path, ["time", "robot/base_pos", "robot/quat", "robot/q", "world/terrain"])
        dt, n = float(attrs.get("dt", 0.01)), len(arrays["time"])
        onset = float(attrs.get("onset", 0.0))
        first = int(round((onset - 2.0) / dt)) if onset > 0 else n - int(round(seconds / dt))
        first = min(max(first, 0), max(n - 1, 0))
        every = max(1, int(round(1.0 / (VIDEO_FPS * dt))))
        rows = np.arange(first, min(n, first + int(round(seconds / dt))), every)
        rows = rows[np.all([np.isfinite(arrays[k][rows]).all(axis=1) for k in ("robot/base_pos", "robot/quat", "robot/q")], axis=0)]
        if not len(rows):
            continue
        tibia = np.radians(json.loads(attrs["config"])["robot"]["tibia_stance"])
        frames = render_scenario_frames(attrs, arrays, rows, tibia, dt)
        written.append(write_video(out / f"{path.stem}.mp4", frames, fps=int(round(1.0 / (every * dt)))))
    return written
