"""The changed worlds and bodies of the robustness scenarios (beyond the paper), made with ``mujoco.MjSpec``.

Every change starts from the robot's own spec (``hexapod.build_spec``: the config applied) and is
an edit of it, never a hand-written XML copy:

* ``terrain`` (rough-terrain): the floor plane becomes a height field of the same name (so the touch
  sensors, ``geom2="floor"``, still see it) of seeded random bumps: white noise on a square grid of
  spacing correlation_length / 4, smoothed by a Gaussian of standard deviation correlation_length (an
  FFT convolution, periodic), scaled to the RMS height ``amplitude``, and faded to 0 within
  ``flat_radius`` of the start (a ramp of the same width), so every run starts from the standing pose
  on flat ground. Beyond the field's edge (``size``) the robot would walk off it.
* ``slope``: gravity tilted by ``angle`` about the y axis, g = |g| (-sin a, 0, -cos a): physically the
  same as an infinite plane tilted uphill along +x (the walking direction) for a > 0, while the floor,
  the standing pose and the torso-tilt test of a flip keep their frame (the floor's normal).
* ``payload``: a body of ``mass`` kg (a box that collides with nothing) fixed to the torso at ``offset``.
* ``damage`` (leg-damage): ``limp`` = the servo gains of the leg's coxa, femur and tibia set to 0
  (gainprm, biasprm), ``short-tibia`` = the leg's tibia capsule, its mass and the foot shortened to
  ``tibia_scale``; either is a second model of the same layout that the batch switches to from
  t_damage (``DamagedPhysics``). ``locked`` is no model change (the disturbance holds the servos).

A log of such a scenario holds the model it ran on as its ``mjcf`` attribute (the height field's
elevation left out: it is the dataset ``world/terrain``, the float32 ``hfield_data`` of the physics),
the damaged model as ``mjcf_damaged`` and the step it took over as ``damage_step``
(:func:`model_from_log` rebuilds either).
"""

from __future__ import annotations

import json
import re

import mujoco
import numpy as np

from cpgctl.config import PerJoint, RobotConfig, ScenarioConfig, TerrainConfig
from cpgctl.robot.hexapod import build_spec
from cpgctl.robot.physics import PhysicsError, make_physics

TERRAIN = "terrain"
"""Name of the height field asset; the floor geom keeps its name ``floor``."""
TERRAIN_BASE = 0.05
"""Thickness of the height field's base below its lowest point, metres."""
TERRAIN_DATASET = "world/terrain"
WORLD_BLOCKS = ("terrain", "slope", "payload", "damage")
"""The blocks that change the model: scenarios of one robot share a physics batch only when these are equal."""


# --------------------------------------------------------------------------- terrain
def terrain_heights(cfg: TerrainConfig, seed: int = 0) -> tuple[np.ndarray, float]:
    """Heights (n, n), metres, of the rough terrain on a grid of spacing ``h`` over [-size, size]^2; (heights, h).
    ``seed``: the trained run's, used when the config gives none."""
    h = cfg.correlation_length / 4
    n = 2 * int(round(cfg.size / h)) + 1
    rng = np.random.default_rng(cfg.seed if cfg.seed is not None else seed)
    noise = rng.standard_normal((n, n))
    k = np.fft.fftfreq(n, d=h) * 2 * np.pi  # rad/m
    kernel = np.exp(-0.5 * (k[:, None] ** 2 + k[None, :] ** 2) * cfg.correlation_length ** 2)
    field = np.fft.ifft2(np.fft.fft2(noise) * kernel).real
    rms = field.std()
    field = field / rms * cfg.amplitude if rms > 0 else np.zeros_like(field)
    x = (np.arange(n) - n // 2) * h
    r = np.hypot(x[:, None], x[None, :])
    ramp = max(cfg.flat_radius, h)
    fade = np.clip((r - cfg.flat_radius) / ramp, 0.0, 1.0)
    return field * fade, h


def add_terrain(spec: mujoco.MjSpec, cfg: TerrainConfig, seed: int = 0) -> None:
    """The floor plane as a height field of :func:`terrain_heights` (its z = 0 where the field is flat)."""
    z, _ = terrain_heights(cfg, seed)
    lo, hi = float(z.min()), float(z.max())
    top = max(hi - lo, 1e-9)
    elevation = (z - lo) / top  # MuJoCo's elevation data is in [0, 1], scaled by size[2] above the geom
    n = z.shape[0]
    spec.add_hfield(name=TERRAIN, nrow=n, ncol=n, size=[cfg.size, cfg.size, top, TERRAIN_BASE],
                    userdata=elevation.ravel().tolist())
    floor = spec.geom("floor")
    floor.type = mujoco.mjtGeom.mjGEOM_HFIELD
    floor.hfieldname = TERRAIN
    floor.pos = [0.0, 0.0, lo]


# --------------------------------------------------------------------------- the world
def world_spec(robot: RobotConfig, sc: ScenarioConfig, seed: int = 0) -> mujoco.MjSpec:
    """The robot's spec with the scenario's world and payload (not its damage) applied; ``seed``: the trained
    run's (the terrain's when its config gives none)."""
    spec = build_spec(robot)
    if sc.terrain is not None:
        add_terrain(spec, sc.terrain, seed)
    if sc.slope is not None:
        g = float(np.linalg.norm(spec.option.gravity))
        a = np.radians(sc.slope.angle)
        spec.option.gravity = [-g * np.sin(a), 0.0, -g * np.cos(a)]
    if sc.payload is not None:
        body = spec.body("torso").add_body(name="payload", pos=list(sc.payload.offset))
        body.add_geom(name="payload", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.04, 0.04, 0.015],
                      mass=sc.payload.mass, contype=0, conaffinity=0, rgba=[0.85, 0.65, 0.1, 1])
    return spec


def damage(spec: mujoco.MjSpec, sc: ScenarioConfig) -> bool:
    """Apply a limp or short-tibia damage to ``spec`` in place; False when the damage is no model change."""
    d = sc.damage
    if d is None or d.mode == "locked":
        return False
    k = d.leg
    if d.mode == "limp":
        for joint in ("coxa", "femur", "tibia"):
            act = spec.actuator(f"{joint}{k}")
            act.gainprm[0] = 0.0
            act.biasprm[1] = 0.0
            act.biasprm[2] = 0.0
    else:
        tibia, foot = spec.geom(f"tibia{k}"), spec.geom(f"foot{k}")
        length = float(tibia.fromto[3]) * d.tibia_scale
        tibia.fromto = [0.0, 0.0, 0.0, length, 0.0, 0.0]
        tibia.mass = tibia.mass * d.tibia_scale
        foot.pos = [length, 0.0, 0.0]
    return True


def world_key(sc: ScenarioConfig) -> str:
    """What decides the physics model of a scenario (equal keys share a batch)."""
    return json.dumps({b: (getattr(sc, b).model_dump(mode="json") if getattr(sc, b) is not None else None)
                       for b in WORLD_BLOCKS}, sort_keys=True)


def check_physics(kind: str, sc: ScenarioConfig) -> None:
    """PhysicsError (one line) for a scenario whose world ``kind`` (``physics.KINDS``) does not simulate as MuJoCo C
    does: a height field on MuJoCo Warp. Slope, payload and damage run on both."""
    if kind == "warp" and sc.terrain is not None:
        raise PhysicsError(f"--physics warp: {sc.name}: a height field is refused: MuJoCo Warp's height-field "
                           f"contacts differ from MuJoCo C's (the torso 1.5 mm apart after 40 ms of standing, "
                           f"docs/warp.md); run it with --physics mujoco")


def changes_model(sc: ScenarioConfig) -> bool:
    return any(getattr(sc, b) is not None for b in WORLD_BLOCKS)


def xml_of(spec: mujoco.MjSpec) -> str:
    """The spec as MJCF, a height field's elevation left out (the log keeps it as a dataset)."""
    return re.sub(r'\s+elevation="[^"]*"', "", spec.to_xml())


class World:
    """A scenario's physics: the world model, the damaged model (or None) and the step it takes over."""

    def __init__(self, robot: RobotConfig, sc: ScenarioConfig, damage_step: int, seed: int = 0):
        spec = world_spec(robot, sc, seed)
        self.robot, self.key = robot, world_key(sc)
        self.model = spec.compile()
        self.spec = spec
        self.mjcf_xml = xml_of(spec)
        self.terrain = self.model.hfield_data.copy() if sc.terrain is not None else None
        damaged = world_spec(robot, sc, seed)
        self.damaged = damaged.compile() if damage(damaged, sc) else None
        self.damaged_xml = xml_of(damaged) if self.damaged is not None else None
        self.damage_step = int(damage_step)

    def attrs(self) -> dict:
        """The log attributes that describe the world (``mjcf`` replaces the plain robot's)."""
        out = {"mjcf": self.mjcf_xml, "world": self.key}
        if self.damaged is not None:
            out.update(mjcf_damaged=self.damaged_xml, damage_step=self.damage_step)
        return out

    def physics(self, robot: RobotConfig, n: int, nthread: int | None, kind: str = "mujoco",
                p_rest: PerJoint | None = None):
        """The loop's physics of ``kind`` (``physics.KINDS``) for ``n`` members of this world (``batch.run_jobs``)."""
        batch = make_physics(kind, robot, n, nthread, spec=self.spec, p_rest=p_rest)
        return DamagedPhysics(batch, self.damaged, self.damage_step) if self.damaged is not None else batch


class DamagedPhysics:
    """A physics batch whose members all switch to ``damaged`` (same layout) before network step ``at``."""

    def __init__(self, batch, damaged: mujoco.MjModel, at: int):
        self.batch, self.damaged, self.at, self.t = batch, damaged, int(at), 0

    def __getattr__(self, name):
        return getattr(self.batch, name)

    def step(self, members=None) -> None:
        if self.t == self.at:
            self.batch.set_model(self.damaged)
        self.batch.step(members)
        self.t += 1


def model_from_log(attrs: dict, terrain: np.ndarray | None = None, damaged: bool = False) -> mujoco.MjModel:
    """The model a robustness log ran on (``damaged``: the one after damage_step), its terrain restored."""
    xml = attrs.get("mjcf_damaged" if damaged else "mjcf")
    model = mujoco.MjModel.from_xml_string(xml)
    if terrain is not None and model.nhfielddata == np.size(terrain):
        model.hfield_data[:] = np.asarray(terrain, np.float32).ravel()
    return model
