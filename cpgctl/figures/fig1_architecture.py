"""Fig. 1: the four-layer controller (Sec. IV-A) and the target pattern of one joint pair (protocol §2).

(a) is drawn from the code itself: the layer sizes of the controller state (M sensory CPGs,
M x N sensory RBF neurons, N motor CPGs, 2N motor RBF neurons, D = 4 Matsuoka states) and the
connections of the routing matrix W (eq. 2), cut down to the paper's example of M = 3 sensors
and N = 2 motors. (b) is d^e, d^f of those two joints over one cycle, from ``targets``.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch

from cpgctl.config import load, sensor_names
from cpgctl.figures.common import EXT, FLEX, new_figure, panel, set_caption, styled
from cpgctl.neuro.matsuoka import U1, U2, V1, V2
from cpgctl.neuro.routing import joint_index, routing_matrix, sensor_index
from cpgctl.neuro.targets import gait_events, targets

D = len((U1, U2, V1, V2))  # Matsuoka state (u1, u2, v1, v2)
EXAMPLE_SENSORS = [("touch", 1), ("desc", 1), ("back", 1)]
EXAMPLE_JOINTS = [("coxa", 1), ("femur", 1)]

_LAYER_X = {"x": 0.0, "sCPG": 1.2, "sRBF": 2.6, "sum": 3.75, "mCPG": 4.6, "mRBF": 5.9, "out": 7.0}
_NODE_R = 0.26


def _node(ax, xy, text, face, edge="black", r=_NODE_R, fontsize=7):
    ax.add_patch(Circle(xy, r, facecolor=face, edgecolor=edge, lw=1.0, zorder=3))
    ax.text(*xy, text, ha="center", va="center", fontsize=fontsize, zorder=4)


def _link(ax, a, b, vector: bool, colour="black", ra=_NODE_R, rb=_NODE_R):
    """Full line: D-dimensional vector connection; dashed: scalar (the paper's Fig. 1a)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    u = (b - a) / np.linalg.norm(b - a)
    arrow = FancyArrowPatch(
        a + u * ra, b - u * rb, arrowstyle="-|>", mutation_scale=8, lw=1.4 if vector else 0.9,
        linestyle="-" if vector else (0, (3, 2)), color=colour, zorder=2,
    )
    ax.add_patch(arrow)


def plot_architecture(ax, w: np.ndarray, sensors: list[str], joints: list[str], d: int = D, highlight: int = 0) -> None:
    """The four layers for M = len(sensors) sensory inputs and N = len(joints) motors.

    w: (M, N) routing from sensory RBF neuron (i, j) to motor CPG j (eq. 2; a line where w > 0).
    ``highlight``: the motor j whose motor CPG / RBF part is boxed in blue (shown in (b)).
    """
    m, n = w.shape
    X = _LAYER_X
    rbf_y = np.arange(m * n)[::-1] * 0.75
    rbf_y = rbf_y - rbf_y.mean()
    s_y = np.array([rbf_y[i * n : (i + 1) * n].mean() for i in range(m)])
    mot_y = np.linspace(1.1, -1.1, n) if n > 1 else np.zeros(1)
    # highlight box behind motor j's part (motor CPG, its two RBF neurons, outputs)
    j0 = highlight
    ax.add_patch(FancyBboxPatch(
        (X["mCPG"] - 0.45, mot_y[j0] - 0.72), X["out"] - X["mCPG"] + 0.95, 1.44,
        boxstyle="round,pad=0.05", facecolor="#d6e6f8", edgecolor=EXT, lw=1.0, zorder=0,
    ))
    for i in range(m):
        ax.text(X["x"], s_y[i], f"$x_{{{i + 1}}}$\n{sensors[i]}", ha="center", va="center", fontsize=7)
        _node(ax, (X["sCPG"], s_y[i]), "CPG", "#f3e3c3")
        _link(ax, (X["x"] + 0.3, s_y[i]), (X["sCPG"], s_y[i]), vector=False, ra=0)
        for j in range(n):
            y = rbf_y[i * n + j]
            _node(ax, (X["sRBF"], y), f"RBF\n{i + 1},{j + 1}", "#eeeeee", fontsize=6)
            _link(ax, (X["sCPG"], s_y[i]), (X["sRBF"], y), vector=True)
            if w[i, j] > 0:
                _link(ax, (X["sRBF"], y), (X["sum"], mot_y[j]), vector=False, rb=0.17)
    for j in range(n):
        y = mot_y[j]
        _node(ax, (X["sum"], y), r"$\Sigma$", "white", r=0.17, fontsize=8)
        _link(ax, (X["sum"], y), (X["mCPG"], y), vector=False, ra=0.17)
        ax.text(X["sum"] + 0.05, y + 0.24, f"$c_{{{j + 1}}}$", fontsize=7, ha="left")
        _node(ax, (X["mCPG"], y), "CPG", "#f3e3c3")
        for k, (sup, colour, dy) in enumerate((("e", EXT, 0.38), ("f", FLEX, -0.38))):
            yy = y + dy
            _node(ax, (X["mRBF"], yy), f"RBF$^{sup}$", "white", edge=colour, fontsize=6)
            _link(ax, (X["mCPG"], y), (X["mRBF"], yy), vector=True)
            _link(ax, (X["mRBF"], yy), (X["out"] - 0.1, yy), vector=False, rb=0)
            ax.text(X["out"], yy, f"$a^{sup}_{{{j + 1}}}$", ha="left", va="center", fontsize=8, color=colour)
        ax.text(X["out"] + 0.45, y, joints[j], ha="left", va="center", fontsize=7)
    ax.text(X["sum"] + 0.3, mot_y.min() - 0.7, r"$c_j = \sum_i W_{ij}\, a^{sens}_{ij}$" + "\n(eq. 2)", ha="center",
            va="top", fontsize=7)
    top = max(rbf_y.max(), mot_y.max()) + 0.75
    for key, label in (("sCPG", "sensory\nCPG"), ("sRBF", "sensory\nRBF"), ("mCPG", "motor\nCPG"), ("mRBF", "motor\nRBF")):
        ax.text(X[key], top, label, ha="center", va="bottom", fontsize=8, fontweight="bold")
    ax.plot([], [], "k-", lw=1.4, label=f"vector connection ($D$ = {d})")
    ax.plot([], [], "k--", lw=0.9, label="scalar connection")
    ax.legend(loc="lower left", frameon=False, fontsize=7, bbox_to_anchor=(0.0, -0.12))
    ax.set_xlim(-0.5, X["out"] + 1.4)
    ax.set_ylim(rbf_y.min() - 0.8, top + 0.7)
    ax.set_aspect("equal")
    ax.axis("off")


def plot_target_pattern(ax, t: np.ndarray, d_e: np.ndarray, d_f: np.ndarray, joints: list[str],
                        notes: dict[tuple[int, str], str] | None = None, swing: tuple[float, float] | None = None) -> None:
    """d^e (blue) and d^f (green) pulses of a few joints over time t (s), one row per joint.

    t: (T,); d_e, d_f: (T, n) in {0, 1}; ``notes`` labels a pulse by (joint column, 'e'/'f');
    ``swing``: (start, end) seconds of the leg's swing window, shaded.
    """
    n = len(joints)
    if swing is not None:
        ax.axvspan(*swing, color="0.92", zorder=0)
        ax.text(np.mean(swing), n + 0.12, "swing", ha="center", va="bottom", fontsize=7, color="0.35")
        ax.text((swing[1] + t[-1]) / 2, n + 0.12, "stance", ha="center", va="bottom", fontsize=7, color="0.35")
    for r in range(n):
        base = n - 1 - r
        for d, colour, key in ((d_e[:, r], EXT, "e"), (d_f[:, r], FLEX, "f")):
            ax.fill_between(t, base, base + 0.8 * d, step="post", color=colour, alpha=0.85, lw=0)
            if notes and (r, key) in notes and d.any():
                idx = np.flatnonzero(d > 0.5)
                ax.text(t[idx].mean(), base + 0.85, notes[(r, key)], ha="center", va="bottom", fontsize=6.5, color=colour)
    ax.set_yticks(np.arange(n) + 0.4, joints[::-1])
    ax.set_ylim(-0.1, n + 0.4)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time in the gait cycle t (s)")
    ax.fill_between([], [], color=EXT, label="extensor target $d^e = 1$")
    ax.fill_between([], [], color=FLEX, label="flexor target $d^f = 1$")
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, -0.25), ncol=2, frameon=False)


@styled
def figure_1(dirs=None, architecture: str = "proposed", gait: str = "tripod"):
    """Fig. 1 (needs no log): the shipped ``architecture`` and ``gait`` configs."""
    arch = load("architecture", architecture)
    w_full = routing_matrix(arch)
    rows = [sensor_index(k, leg) for k, leg in EXAMPLE_SENSORS]
    cols = [joint_index(k, leg) for k, leg in EXAMPLE_JOINTS]
    w = w_full[np.ix_(rows, cols)]
    sensors = [sensor_names()[i] for i in rows]
    joints = [f"{k}({leg})" for k, leg in EXAMPLE_JOINTS]

    fig = new_figure(7.2, 5.6)
    ax_a, ax_b = fig.subplots(2, 1, height_ratios=[3.2, 1.3])
    plot_architecture(ax_a, w, sensors, joints)
    panel(ax_a, "a", x=0.02)

    g = load("gait", gait)
    ev = gait_events(g)
    t = np.linspace(0.0, g.period, 2001)
    d_e, d_f = targets(ev, t)
    s = g.swing_start[1] * g.period
    notes = {(0, "e"): "retract (power stroke)", (0, "f"): "protract", (1, "e"): "descend", (1, "f"): "lift"}
    plot_target_pattern(ax_b, t, d_e[:, cols], d_f[:, cols], joints, notes, swing=(s, s + g.swing_duration * g.period))
    panel(ax_b, "b")
    m_full, n_full = w_full.shape
    return set_caption(fig, (
        f"Fig. 1. The four-layer controller: sensory CPG, sensory RBF, motor CPG and motor RBF layers. "
        f"(a) The connectivity of the code's layers for the paper's example of M = {w.shape[0]} sensory inputs "
        f"({', '.join(sensors)}) and N = {w.shape[1]} motor outputs ({', '.join(joints)}), cut out of the "
        f"full M = {m_full}, N = {n_full} network; the sensory-RBF-to-motor-CPG lines are the non-zero entries "
        f"of the '{arch.name}' routing matrix W (eq. 2). Dashed lines: scalar connections; full lines: "
        f"D = {D} dimensional vector connections (the Matsuoka state u1, u2, v1, v2). Sensory RBF neuron (i, j) "
        f"is trained by d^e_j, motor RBF neurons by d^e_j and d^f_j (eq. 1). The highlighted part (blue), the "
        f"motor CPG and motor RBF neurons of {joints[0]}, is trained by the targets in the top row of (b). (b) The target pattern of {joints[0]} and {joints[1]} over "
        f"one {g.period} s cycle of the {g.name} gait (protocol §2 events): extensor d^e (blue) and flexor d^f "
        f"(green) pulses; grey: the swing window of leg 1."
    ))
