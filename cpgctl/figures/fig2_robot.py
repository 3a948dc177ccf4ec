"""Fig. 2: the robot and its leg numbering, one leg's joints, and a rendered frame of the walk.

(a) and (b) are line drawings of the MuJoCo model itself: body and joint positions after
mj_forward in the standing pose (coxa and femur at the modulation's p_rest, tibia at the robot's stance).
(c) is an offscreen MuJoCo rendering of the last logged row of a training log (see ``render``
for how the pose is rebuilt from the log).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
from matplotlib.patches import FancyArrowPatch, Polygon

from cpgctl.config import LEGS, load
from cpgctl.figures import render
from cpgctl.store.log import LogError
from cpgctl.figures.common import (
    Run, as_runs, new_figure, panel, read, run_config, set_caption, status_note, styled, with_log,
)

_POSITION = {1: "front left", 2: "front right", 3: "hind left", 4: "hind right", 5: "middle left", 6: "middle right"}
_JOINT_COLOURS = {"coxa": "tab:red", "femur": "tab:blue", "tibia": "0.45"}


def model_geometry(model: mujoco.MjModel, p_rest_deg: tuple[float, float], tibia_deg: float) -> dict:
    """World positions (m) in the standing pose, torso at the origin facing +x.

    Returns ``torso`` (4, 2) xy corners of the torso box and ``legs`` (6, 4, 3): for legs 1..6 the
    coxa, femur and tibia joint anchors and the foot centre.
    """
    poser = render.Poser(model)
    q = np.radians(np.repeat(p_rest_deg, 6))
    data = mujoco.MjData(model)
    data.qpos[:] = poser.qpos(np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), q, np.radians(tibia_deg))
    mujoco.mj_forward(model, data)
    jid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)  # noqa: E731
    gid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
    legs = np.array([
        [data.xanchor[jid(f"{kind}{k}")] for kind in ("coxa", "femur", "tibia")] + [data.geom_xpos[gid(f"foot{k}")]]
        for k in LEGS
    ])
    t = gid("torso")
    half = model.geom_size[t]
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half[:2]
    rot = data.geom_xmat[t].reshape(3, 3)[:2, :2]
    torso = corners @ rot.T + data.geom_xpos[t][:2]
    return {"torso": torso, "legs": legs}


def _page(xy: np.ndarray) -> np.ndarray:
    """World xy (x forward, y left) to page coordinates with the front pointing up."""
    xy = np.asarray(xy)
    return np.stack([-xy[..., 1], xy[..., 0]], axis=-1)


def plot_top_view(ax, torso: np.ndarray, legs: np.ndarray) -> None:
    """The model seen from above, front up, with its leg numbers. torso: (4, 2); legs: (6, 4, 3) m."""
    ax.add_patch(Polygon(_page(torso), closed=True, facecolor="0.85", edgecolor="0.3", lw=1.0))
    for k, pts in zip(LEGS, legs):
        p = _page(pts[:, :2])
        ax.plot(p[:, 0], p[:, 1], "-", color="0.2", lw=2.2, solid_capstyle="round")
        for q, kind in zip(p[:3], ("coxa", "femur", "tibia")):
            ax.plot(*q, "o", ms=3.5, color=_JOINT_COLOURS[kind], zorder=3)
        out = p[3] + 0.035 * (p[3] - p[0]) / np.linalg.norm(p[3] - p[0])
        ax.text(*out, str(k), ha="center", va="center", fontsize=9, fontweight="bold",
                bbox=dict(boxstyle="circle,pad=0.2", facecolor="white", edgecolor="0.3", lw=0.8))
    ax.add_patch(FancyArrowPatch((-0.012, -0.06), (-0.012, 0.07), arrowstyle="-|>", mutation_scale=10, color="k", lw=1.2))
    ax.text(0.008, 0.0, "front", ha="center", va="center", fontsize=7, rotation=90)
    ax.set_aspect("equal")
    ax.margins(0.1)
    ax.set_xlabel("−y, to the right (m)")
    ax.set_ylabel("x, forward (m)")


def plot_leg(ax, pts: np.ndarray, leg: int, tibia_deg: float) -> None:
    """One leg in its own vertical plane: distance from the coxa axis along the leg vs height.

    pts: (4, 3) m, the coxa, femur, tibia anchors and the foot centre of leg ``leg``.
    """
    o = pts[0]
    radial = pts[3, :2] - o[:2]
    radial /= np.linalg.norm(radial)
    r = (pts[:, :2] - o[:2]) @ radial
    z = pts[:, 2] - o[2]
    ax.plot([-0.05, 0.0], [0.0, 0.0], color="0.6", lw=7, solid_capstyle="butt")
    ax.text(-0.025, -0.012, "torso", ha="center", va="top", fontsize=7, color="0.4")
    ax.plot(r, z, "-", color="0.2", lw=3, solid_capstyle="round", zorder=2)
    ax.plot(r[3], z[3], "o", ms=7, color="tab:brown", zorder=3)
    ax.axvline(0, ymin=0.05, color=_JOINT_COLOURS["coxa"], ls="-.", lw=0.8)
    x_text = max(r) + 0.03
    notes = [
        ("coxa", f"coxa({leg}): body-coxa,\nvertical axis; + retract\n(foot backward), − protract", 0.085),
        ("femur", f"femur({leg}): coxa-femur;\n+ descend, − lift", 0.025),
        ("tibia", f"tibia({leg}): femur-tibia,\nservo-held at {tibia_deg:g}°", -0.045),
    ]
    for (kind, text, y_text), ri, zi in zip(notes, r[:3], z[:3]):
        ax.plot(ri, zi, "o", ms=8, color=_JOINT_COLOURS[kind], zorder=4)
        ax.annotate(text, (ri, zi), xytext=(x_text, y_text), fontsize=6.5, color=_JOINT_COLOURS[kind], va="center",
                    arrowprops=dict(arrowstyle="-", color=_JOINT_COLOURS[kind], lw=0.6, shrinkB=5))
    ax.add_patch(FancyArrowPatch((r[1] + 0.028, z[1] + 0.01), (r[1] + 0.02, z[1] - 0.024),
                                 connectionstyle="arc3,rad=-0.5", arrowstyle="-|>", mutation_scale=8,
                                 color=_JOINT_COLOURS["femur"], lw=0.9))
    ax.text(r[3], z[3] - 0.014, "foot", fontsize=7, ha="center", va="top")
    ax.set_aspect("equal")
    ax.set_xlim(-0.06, x_text + 0.13)
    ax.set_ylim(min(z) - 0.035, 0.12)
    ax.set_xlabel("along the leg (m)")
    ax.set_ylabel("height above the coxa joint (m)")


def plot_frame(ax, image: np.ndarray, title: str = "") -> None:
    """A rendered RGB frame (H, W, 3)."""
    ax.imshow(image)
    ax.set_xticks([])
    ax.set_yticks([])
    for s in ax.spines.values():
        s.set_visible(False)
    if title:
        ax.set_title(title, fontsize=8)


def _robot_of(attrs: dict | None):
    """The robot config of a log (the shipped phantomx without one), with its standing pose (the modulation's p_rest)."""
    if attrs and "config" in attrs:
        cfg = run_config(attrs)
        return {**cfg["robot"], "p_rest": cfg["modulation"]["p_rest"]}
    return {**load("robot", "phantomx").model_dump(), "p_rest": load("modulation", "phantomx").p_rest.model_dump()}


def trajectory(run: Run, kind: str = "train") -> dict:
    """What rendering needs of a log: time (T,) s, base_pos (T, 3) m, quat (T, 4) (w, x, y, z),
    q (T, 12) rad, the tibia's stance angle (rad), dt (s) and the attrs."""
    data = read(run.logs[kind], ["time", "robot/base_pos", "robot/quat", "robot/q"])
    attrs = data["attrs"]
    cfg = run_config(attrs)
    return {"time": data["time"], "base_pos": data["robot/base_pos"], "quat": data["robot/quat"].astype(float),
            "q": data["robot/q"], "tibia": np.radians(cfg["robot"]["tibia_stance"]), "dt": float(attrs.get("dt", 0.01)),
            "attrs": attrs}


def _finite_rows(tr: dict) -> np.ndarray:
    """(T,) rows whose torso pose and joint angles are finite (a diverged log ends in NaN)."""
    return np.all([np.isfinite(tr[k]).all(axis=1) for k in ("base_pos", "quat", "q")], axis=0)


def _frames(tr: dict, rows: np.ndarray, **options) -> list[np.ndarray]:
    model = render.model_from_attrs(tr["attrs"])
    return render.render_log_frames(model, tr["base_pos"], tr["quat"], tr["q"], rows=rows, tibia=tr["tibia"],
                                    dt=tr["dt"], **options)


def frame_image(run: Run, kind: str = "train", row: int = -1, width: int = 800,
                height: int = 600) -> tuple[np.ndarray, float]:
    """Rendered frame of one logged row (default the last, else the last finite one before it) and its time (s)."""
    tr = trajectory(run, kind)
    ok = np.flatnonzero(_finite_rows(tr))
    if not len(ok):
        raise LogError(f"{run.logs[kind]}: no finite robot pose to render")
    row = int(ok[ok <= row % len(tr["time"])][-1]) if (ok <= row % len(tr["time"])).any() else int(ok[0])
    return _frames(tr, np.array([row]), width=width, height=height)[0], float(tr["time"][row])


def write_walk_video(run: Run, path: Path, seconds: float = 8.0, width: int = 640, height: int = 480) -> Path:
    """``walk.mp4``: the last ``seconds`` of the training log at 25 fps in real time (every 4th row at dt 0.01),
    the camera following the torso (no shadows: software rendering)."""
    tr = trajectory(run)
    n = len(tr["time"])
    every = max(1, int(round(1.0 / (render.VIDEO_FPS * tr["dt"]))))
    first = max(0, n - int(round(seconds / tr["dt"])))
    rows = np.arange(first, n, every)
    rows = rows[_finite_rows(tr)[rows]]
    if not len(rows):
        raise LogError(f"{run.logs['train']}: no finite robot pose to render")
    frames = _frames(tr, rows, width=width, height=height, shadows=False)
    return render.write_video(path, frames, fps=int(round(1.0 / (every * tr["dt"]))))


@styled
def figure_2(dirs):
    """Fig. 2 from the first run folder with a training log (model and frame); from the shipped
    model without one (panels a, b only)."""
    runs = as_runs(dirs)
    source = next(iter(with_log(runs, "train")), None)
    attrs = source.attrs("train") if source else None
    robot = _robot_of(attrs)
    model = render.model_from_attrs(attrs or {})
    geo = model_geometry(model, (robot["p_rest"]["coxa"], robot["p_rest"]["femur"]), robot["tibia_stance"])
    leg = 1
    fig = new_figure(7.4, 3.0)
    axes = fig.subplots(1, 3 if source else 2, width_ratios=[0.8, 1.25, 1.5] if source else [0.8, 1.25])
    plot_top_view(axes[0], geo["torso"], geo["legs"])
    panel(axes[0], "a")
    plot_leg(axes[1], geo["legs"][leg - 1], leg, robot["tibia_stance"])
    panel(axes[1], "b")
    legs = "; ".join(f"{k} {_POSITION[k]}" for k in LEGS)
    caption = (
        f"Fig. 2. (a) The MuJoCo hexapod ('{robot['name']}', {robot['mjcf']}) seen from above in its standing "
        f"pose (coxa {robot['p_rest']['coxa']:g}°, femur {robot['p_rest']['femur']:g}°, tibia "
        f"{robot['tibia_stance']:g}°), drawn from the model's body and joint positions after mj_forward, with "
        f"its leg numbering ({legs}). (b) Leg {leg} in its vertical plane with the controlled joints coxa({leg}) "
        f"(body-coxa, red) and femur({leg}) (coxa-femur, blue) and the servo-held tibia (grey); signs as in "
        f"protocol §1. "
    )
    if source:
        img, t = frame_image(source)
        plot_frame(axes[2], img, f"{attrs.get('gait', '')} training, t = {t:.1f} s")
        panel(axes[2], "c")
        caption += (
            f"(c) The hexapod in MuJoCo, rendered offscreen from the training log {source.logs['train']} at "
            f"t = {t:.1f} s{status_note(attrs)} ({attrs.get('gait', '?')} gait, {attrs.get('architecture', '?')} "
            f"architecture), on a flat floor; red: the torso's path over the previous {render.TRAIL_SECONDS:g} s. "
            f"The pose is rebuilt from the log (torso position, measured coxa and femur angles, tibia at its "
            f"stance angle); the torso has its logged orientation (robot/quat)."
        )
    else:
        caption += "(c) is not drawn: no training log (train.h5) among the run folders."
    return set_caption(fig, caption)
