"""The paper's figures from logs: every plot function, draw() on synthetic logs of the
log schema, the errors a user sees, and one short real training + scenario run."""

import json

import h5py
import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from cpgctl.config import ARCHITECTURES, ConfigError, RobotConfig, joint_names, load, load_run
from cpgctl.figures import FIGURES, REGISTRY, SWEEP_FIGURES, _module, draw
from cpgctl.figures import common
from cpgctl.figures.fig1_architecture import plot_architecture, plot_target_pattern
from cpgctl.figures.fig2_robot import model_geometry, plot_frame, plot_leg, plot_top_view
from cpgctl.figures.fig3_gaits import event_spans, figure_3, plot_gait_pattern, stance_map
from cpgctl.figures.fig4_sensory_binding import plot_similarity, plot_uv_binding
from cpgctl.analysis.metrics import cosine_similarity
from cpgctl.figures.fig5_motor_binding import plot_activations
from cpgctl.figures.fig6_overlap import plot_overlap
from cpgctl.figures.fig7_connectivity import leg_edges, plot_connectivity
from cpgctl.figures.fig8_synchronisation import plot_error, plot_pose, running_rms
from cpgctl.robot.hexapod import Hexapod
from cpgctl.store.log import LogError
from cpgctl.store.schema import STEP_SERIES, WEIGHT_SERIES
from cpgctl.neuro.routing import routing_matrix
from cpgctl.neuro.targets import gait_events, targets
from helpers import copy_run

DT = 0.01
ROWS = 450  # 4.5 s: two gait cycles
T_SHIFT = 2.0


@pytest.fixture(scope="module")
def mjcf():
    return Hexapod(RobotConfig()).mjcf_xml


def _cpg_states(rng, t, n):
    """Plausible Matsuoka-like states (T, n, 4): u1, u2 in antiphase, v1, v2 lagging, random phases."""
    w = 2 * np.pi / 2.23
    phase = rng.uniform(0, 2 * np.pi, n)
    s = np.sin(w * t[:, None] + phase)
    c = np.cos(w * t[:, None] + phase)
    return np.stack([0.4 * s, -0.4 * s, 0.2 + 0.15 * c, 0.2 - 0.15 * c], axis=-1)


def write_train_log(path, gait, arch, mjcf, seed=0, rows=ROWS):
    """A log of every series the writer writes (``STEP_SERIES``, ``WEIGHT_SERIES``), in its dtypes."""
    rng = np.random.default_rng(seed)
    t = np.arange(rows) * DT
    d_e, d_f = targets(gait_events(load("gait", gait)), t)
    k = rows // 10 + 1
    walk = lambda shape: np.cumsum(rng.normal(0, 0.01, (k, *shape)), axis=0) + rng.uniform(-0.3, 0.3, shape)  # noqa: E731
    p = 25 * np.sin(2 * np.pi * t[:, None] / 2.23 + np.r_[np.zeros(6), np.full(6, np.pi / 2)])
    p[:, 6:] += 40
    step = {
        "time": t,
        "sensors/x": rng.integers(0, 2, (rows, 18)),
        "sensory_cpg/y": _cpg_states(rng, t, 18),
        "sensory_rbf/a": rng.uniform(0, 1, (rows, 18, 12)),
        "motor_cpg/c": rng.uniform(0, 1, (rows, 12)),
        "motor_cpg/y": _cpg_states(rng, t, 12),
        "motor_rbf/a_e": rng.uniform(0, 1, (rows, 12)),
        "motor_rbf/a_f": rng.uniform(0, 1, (rows, 12)),
        "targets/d_e": d_e, "targets/d_f": d_f,
        "control/a": rng.normal(0, 1, (rows, 12)), "control/nu": rng.normal(0, 1, (rows, 12)),
        "control/p": p,
        "robot/q": np.radians(p),
        "robot/contact": rng.integers(0, 2, (rows, 6)),
        "robot/base_pos": np.c_[0.08 * t, 0.01 * np.sin(t), np.full(rows, 0.11)],
        "robot/quat": np.c_[np.cos(0.05 * t), np.zeros((rows, 2)), np.sin(0.05 * t)],  # turning 5.7 deg/s
        "weights/step": np.arange(k) * 10,
        "weights/sensory_m": walk((18, 12, 4)),
        "weights/motor_m_e": walk((12, 4)),
        "weights/motor_m_f": walk((12, 4)),
    }
    schema = {**STEP_SERIES, **WEIGHT_SERIES}
    assert set(step) == set(schema)
    with h5py.File(path, "w") as f:
        for name, (shape, dtype) in schema.items():
            f[name] = np.asarray(step[name], dtype)
            assert f[name].shape[1:] == shape, name
        f.attrs.update(kind="train", status="complete", seed=seed, dt=DT, log_every=10, gait=gait, architecture=arch,
                       config=load_run(gait, arch).to_json(), mjcf=mjcf)


def write_scenario_log(path, kind, arch, mjcf, rows=ROWS, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(rows) * DT
    p_ref = 25 * np.sin(2 * np.pi * t[:, None] / 2.23 + np.zeros(12))
    shifted = np.where((t >= T_SHIFT)[:, None], 25 * np.sin(2 * np.pi * (t[:, None] - 0.5575) / 2.23), p_ref)
    p = p_ref + rng.normal(0, 1, (rows, 12))
    p[:, :6] = shifted[:, :6]
    err = np.sqrt(np.mean((p - shifted)[:, [2, 3, 4, 5, 8, 9, 10, 11]] ** 2, axis=1))
    with h5py.File(path, "w") as f:
        f["time"] = t
        f["control/p"] = p
        f["evaluation/error"] = err
        f["evaluation/p_ref_shifted"] = shifted
        f.attrs.update(kind=kind, status="complete", dt=DT, t_shift=T_SHIFT, delta=0.5575, architecture=arch,
                       gait="tripod", forced_legs=[1, 2], cut_legs=[6] if kind == "sensory-cut" else [],
                       recovery_threshold=5.0, config=load_run("tripod", arch).to_json(), mjcf=mjcf)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory, mjcf):
    """results/{tripod-<arch>, ripple-proposed}: train logs; the tripod folders also scenario logs."""
    root = tmp_path_factory.mktemp("results")
    dirs = []
    for arch in ARCHITECTURES:
        d = root / f"tripod-{arch}"
        d.mkdir()
        write_train_log(d / "train.h5", "tripod", arch, mjcf, seed=len(dirs))
        for kind in ("phase-shift", "sensory-cut"):
            write_scenario_log(d / f"{kind}.h5", kind, arch, mjcf, seed=len(dirs))
            for variant in ("long", "lead"):  # the 400 s scenarios of Fig. 9
                write_scenario_log(d / f"{kind}-{variant}.h5", kind, arch, mjcf, seed=len(dirs))
        dirs.append(d)
    d = root / "ripple-proposed"
    d.mkdir()
    write_train_log(d / "train.h5", "ripple", "proposed", mjcf)
    dirs.append(d)
    return root, dirs


# --------------------------------------------------------------------------- plot functions
def _ax():
    return Figure().add_subplot()


def artists(ax):
    """Everything a plot function put on the axes (a fresh one has none of these)."""
    return [*ax.lines, *ax.collections, *ax.patches, *ax.images, *ax.texts]


def test_every_plot_function_draws(mjcf):
    import mujoco

    rng = np.random.default_rng(0)
    t = np.arange(300) * DT
    d_e, d_f = targets(gait_events(load("gait", "tripod")), t)
    geo = model_geometry(mujoco.MjModel.from_xml_string(mjcf), (0.0, 40.0), 0.0)
    y = _cpg_states(rng, t, 1)[:, 0]
    calls = {
        "architecture": lambda ax: plot_architecture(ax, np.full((3, 2), 1 / 3), ["touch(1)", "desc(1)", "back(1)"],
                                                     ["coxa(1)", "femur(1)"]),
        "target_pattern": lambda ax: plot_target_pattern(ax, t, d_e[:, [0, 6]], d_f[:, [0, 6]], ["coxa(1)", "femur(1)"],
                                                         {(0, "e"): "retract"}),
        "top_view": lambda ax: plot_top_view(ax, geo["torso"], geo["legs"]),
        "leg": lambda ax: plot_leg(ax, geo["legs"][0], 1, 0.0),
        "frame": lambda ax: plot_frame(ax, np.zeros((30, 40, 3), np.uint8), "frame"),
        "gait_pattern": lambda ax: plot_gait_pattern(ax, gait_events(load("gait", "ripple")), joint_names()),
        "uv_binding": lambda ax: plot_uv_binding(ax, y, d_e[:, :6] > 0.5, rng.normal(0, 0.2, (40, 6, 4)),
                                                 joint_names()[:6]),
        "similarity": lambda ax: plot_similarity(ax, cosine_similarity(rng.normal(size=(12, 4))), joint_names()),
        "activations": lambda ax: plot_activations(ax, t, rng.uniform(size=300), rng.uniform(size=300), d_e[:, 0],
                                                   d_f[:, 0]),
        "overlap": lambda ax: plot_overlap(ax, rng.uniform(0, 400, 500), rng.uniform(0, 1, 500), (0.995, 0.999),
                                           "extensor", "b", (0.9, 1.0)),
        "connectivity": lambda ax: plot_connectivity(ax, routing_matrix(load("architecture", "circ-sense"))),
        "pose": lambda ax: plot_pose(ax, t, np.sin(t), np.cos(t), 1.0),
        "error": lambda ax: plot_error(ax, [("proposed", t, np.abs(np.sin(t)), "b")], 1.0, DT),
    }
    axes = {}
    for name, call in calls.items():
        axes[name] = _ax()
        call(axes[name])
        assert artists(axes[name]), f"plot_{name} drew nothing"
    assert axes["frame"].images[0].get_array().shape == (30, 40, 3)
    np.testing.assert_allclose(axes["pose"].lines[0].get_ydata(), np.sin(t))  # the pose as given
    raw, smooth = (line for line in axes["error"].lines if len(line.get_xdata()) == len(t))  # one run: two curves
    np.testing.assert_allclose(raw.get_ydata(), np.abs(np.sin(t)))
    assert smooth.get_label() == "proposed"


def test_model_geometry_follows_the_leg_numbering(mjcf):
    import mujoco

    feet = model_geometry(mujoco.MjModel.from_xml_string(mjcf), (0.0, 40.0), 0.0)["legs"][:, 3]
    x, y = feet[:, 0], feet[:, 1]
    # protocol §1: 1 FL, 2 FR, 3 HL, 4 HR, 5 ML, 6 MR (x forward, y left)
    assert x[0] > 0 and y[0] > 0 and x[1] > 0 and y[1] < 0
    assert x[2] < 0 and y[2] > 0 and x[3] < 0 and y[3] < 0
    assert abs(x[4]) < 0.05 < y[4] and abs(x[5]) < 0.05 < -y[5]


def test_helpers():
    assert event_spans(0.9, 0.1) == [(0.9, 1.0), (0.0, pytest.approx(0.1))]
    assert event_spans(0.2, 0.4) == [(0.2, 0.4)]
    e = np.r_[np.zeros(10), np.full(10, 3.0)]
    r = running_rms(e, 5)
    assert np.all(r[:10] == 0) and r[-1] == pytest.approx(3)  # causal: nothing before the step


def test_connectivity_edges_follow_the_routing():
    self_edges = leg_edges(routing_matrix(load("architecture", "self-sense")))
    assert {(a, b) for a, b, _ in self_edges} == {(k, k) for k in range(1, 7)}
    circ = load("architecture", "circ-sense")
    assert {(a, b) for a, b, _ in leg_edges(routing_matrix(circ))} == {(circ.source[k], k) for k in range(1, 7)}
    assert len(leg_edges(routing_matrix(load("architecture", "proposed")))) == 36


# --------------------------------------------------------------------------- draw()
def test_draw_writes_every_figure_with_its_caption(synthetic):
    root, dirs = synthetic
    written = draw(dirs)
    names = {(p.parent, p.name) for p in written}
    for n in ("1", "3", "4", "7", "8", "9"):
        assert (root / "figures", f"fig{n}.png") in names
    for d in dirs:
        for n in ("2", "5", "6"):
            assert (d / "figures", f"fig{n}.png") in names
    assert len(written) == 6 + 3 * len(dirs)
    for p in written:
        assert p.is_file() and p.stat().st_size > 1000, p
        if p.suffix == ".png":
            caption = p.with_suffix(".txt").read_text().strip()
            assert caption.startswith(f"Fig. {p.stem[3:]}.")
            assert Image.open(p).info.get("Description") == caption
    assert "logged orientation (robot/quat)" in (dirs[0] / "figures" / "fig2.txt").read_text()


def test_video(synthetic):
    import imageio.v2 as imageio

    _, dirs = synthetic
    (path,) = draw([dirs[-1]], figures=[], video=True)
    assert path == dirs[-1] / "figures" / "walk.mp4"
    reader = imageio.get_reader(path)
    assert reader.get_meta_data()["fps"] == 25
    assert sum(1 for _ in reader) == len(range(0, ROWS, 4))


def test_fig8_picks_each_architecture(synthetic):
    root, dirs = synthetic
    (path,) = draw(dirs, figures=["8"])
    caption = path.with_suffix(".txt").read_text()
    for arch in ARCHITECTURES:
        assert f"phase-shift {arch}" in caption and f"sensory-cut {arch}" in caption


def test_fig4_has_a_row_per_gait(synthetic):
    root, dirs = synthetic
    (path,) = draw(dirs, figures=["4"], fmt="svg")
    text = path.with_suffix(".txt").read_text()
    assert "(a, b) tripod" in text and "(c, d) ripple" in text
    assert path.suffix == ".svg" and path.read_text().lstrip().startswith("<?xml")


def test_stance_map_folds_contacts_on_the_cycle():
    g = load("gait", "tripod")
    t = np.arange(0, 50, DT)
    phase = (t / g.period) % 1
    swing = np.stack([((phase - g.swing_start[k]) % 1) < g.swing_duration for k in range(1, 7)], axis=1)
    m = stance_map((~swing).astype(np.float32), t, g.period, bins=20)
    assert m.shape == (6, 20)
    centres = (np.arange(20) + 0.5) / 20
    for k in range(1, 7):  # bins wholly inside the swing are 0, wholly inside the stance 1
        inside = ((centres - g.swing_start[k]) % 1 - 0.5 * g.swing_duration) % 1
        far = np.abs(inside - 0.0) < 0.5 * g.swing_duration - 0.05
        assert np.all(m[k - 1, far] == 0) and np.all(m[k - 1, np.abs(inside - 0.5) < 0.2] == 1)


def test_fig3_shows_the_gaits_walked_from_training_logs(synthetic):
    root, dirs = synthetic
    fig = figure_3(dirs)
    text = common.caption_of(fig)
    # one panel per (gait, robot): the proposed tripod of the three, then the ripple
    assert "(d) tripod-proposed; (e) ripple-proposed." in text and "gaits walked" in text
    assert sum(1 for ax in fig.get_axes() if ax.get_visible() and ax.images) == 2
    assert "gaits walked" not in common.caption_of(figure_3())


def test_one_folder_gets_its_own_figures(synthetic):
    _, dirs = synthetic
    paths = draw([dirs[0]], figures=["3", "6"], fmt="pdf")
    assert [p.parent for p in paths] == [dirs[0] / "figures"] * 2
    assert all(p.read_bytes().startswith(b"%PDF") for p in paths)


def test_folder_without_logs(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    paths = draw([empty])  # only what needs no log: 1, 2 (the shipped model), 3, 7
    assert sorted(p.name for p in paths) == ["fig1.png", "fig2.png", "fig3.png", "fig7.png"]
    assert "(c) is not drawn" in (empty / "figures" / "fig2.txt").read_text()
    for n, what in (("4", "train.h5"), ("5", "train.h5"), ("6", "train.h5"), ("8", "phase-shift.h5"),
                    ("9", "phase-shift-long.h5")):
        with pytest.raises(LogError, match=f"figure {n} needs .*{what}"):
            draw([empty], figures=[n])
    with pytest.raises(LogError, match="--video needs a training log"):
        draw([empty], figures=["1"], video=True)


def test_user_mistakes(tmp_path):
    with pytest.raises(LogError, match="no such run folder"):
        draw([tmp_path / "missing"])
    with pytest.raises(ConfigError, match="unknown figure '13'"):
        draw([tmp_path], figures=["13"])
    with pytest.raises(ConfigError, match="unknown figure '10'"):  # 10-12: from sweeps (figures.plot)
        draw([tmp_path], figures=["10"])
    with pytest.raises(ConfigError, match="--format"):
        draw([tmp_path], fmt="jpg")
    assert FIGURES == tuple(str(k) for k in range(1, 10))
    assert list(REGISTRY) == [str(k) for k in range(1, 13)] and SWEEP_FIGURES == ("10", "11", "12")
    for n in REGISTRY:  # every entry names a module with its builder
        assert callable(getattr(_module(n), f"figure_{n}"))


def test_output_folder(tmp_path):
    a, b = tmp_path / "r" / "a", tmp_path / "r" / "b"
    a.mkdir(parents=True)
    b.mkdir()
    assert common.output_folder(common.find_runs([a, b])) == (tmp_path / "r" / "figures").resolve()
    assert common.output_folder(common.find_runs([a])) == a / "figures"


def test_broken_log_is_one_line(tmp_path, mjcf):
    d = tmp_path / "run"
    d.mkdir()
    write_train_log(d / "train.h5", "tripod", "proposed", mjcf)
    with h5py.File(d / "train.h5", "a") as f:
        del f["weights/motor_m_e"]
    with pytest.raises(LogError, match="motor_m_e"):
        draw([d], figures=["5"])


def test_diverged_log_still_draws(tmp_path, mjcf):
    d = tmp_path / "diverged"
    d.mkdir()
    write_train_log(d / "train.h5", "tripod", "proposed", mjcf)
    with h5py.File(d / "train.h5", "a") as f:
        f.attrs["status"] = "diverged"
        for name in ("robot/base_pos", "robot/q", "sensory_rbf/a", "motor_rbf/a_e"):
            f[name][-20:] = np.nan
    paths = draw([d], figures=["2", "5", "6"])
    assert len(paths) == 3
    assert "(log status: diverged)" in (d / "figures" / "fig6.txt").read_text()


# --------------------------------------------------------------------------- a real run
@pytest.mark.slow
def test_real_short_run(evaluated_run, tmp_path):
    folder = copy_run(evaluated_run.folder, tmp_path / "tripod-proposed-seed0")  # the shared training and scenarios
    paths = draw([folder])
    assert sorted(p.name for p in paths) == [f"fig{n}.png" for n in FIGURES if n != "9"]  # 9: long scenarios
    assert all(p.parent == folder / "figures" and p.stat().st_size > 1000 for p in paths)
    summary = json.loads(h5py.File(folder / "phase-shift.h5").attrs["summary"])
    assert f"{summary['final_error']:.2f} deg" in (folder / "figures" / "fig8.txt").read_text()
