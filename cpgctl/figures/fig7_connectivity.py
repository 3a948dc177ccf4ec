"""Fig. 7: which leg's sensors entrain which joint, for the three architectures (Sec. V-C).

Drawn from each architecture's routing matrix W (18 x 12, ``routing.routing_matrix``): a node
per leg at its place on the body (front up); an arrow from leg a to leg b where a sensor of leg a
reaches the coxa-femur joint femur(b) (W[i, femur(b)] > 0; the paper omits the body-coxa joints,
which here have the same source legs). The red cross marks leg 6, whose sensors read 0 in the
sensory-cut scenario; joints left without any entrainment then (``routing.unbound_joints``)
are ringed in orange.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch

from cpgctl.config import LEGS, joint_names, load
from cpgctl.config import ARCHITECTURES
from cpgctl.figures.common import new_figure, panel, set_caption, styled
from cpgctl.neuro.routing import joint_index, leg_sensors, routing_matrix, unbound_joints

#: Node positions, page coordinates, front up (protocol §1: 1 FL, 2 FR, 3 HL, 4 HR, 5 ML, 6 MR).
NODE_XY = {1: (-1.0, 1.1), 2: (1.0, 1.1), 5: (-1.3, 0.0), 6: (1.3, 0.0), 3: (-1.0, -1.1), 4: (1.0, -1.1)}
CUT_LEG = 6
_R = 0.3


def leg_edges(w: np.ndarray, joint_kind: str = "femur") -> list[tuple[int, int, list[str]]]:
    """(source leg, target leg, sensor kinds) for every pair where a sensor of the source leg reaches
    joint ``joint_kind``(target) through W (18, 12)."""
    kinds = ("touch", "desc", "back")
    edges = []
    for b in LEGS:
        col = joint_index(joint_kind, b)
        for a in LEGS:
            used = [kinds[i // 6] for i in leg_sensors(a) if w[i, col] > 0]
            if used:
                edges.append((a, b, used))
    return edges


def plot_connectivity(ax, w: np.ndarray, title: str = "", cut_leg: int | None = CUT_LEG, label_sensors: bool = True) -> None:
    """Leg-to-joint connectivity of one routing matrix w (18, 12) as a graph on the body layout."""
    edges = leg_edges(w)
    dense = len(edges) > 12
    unbound = set()
    if cut_leg is not None:
        unbound = {j % 6 + 1 for j in unbound_joints(w, leg_sensors(cut_leg))}
    body = np.array([[-0.55, 1.25], [0.55, 1.25], [0.55, -1.25], [-0.55, -1.25]])
    ax.fill(body[:, 0], body[:, 1], color="0.93", zorder=0)
    ax.annotate("", (0, 0.9), (0, 0.3), arrowprops=dict(arrowstyle="-|>", color="0.6", lw=1.0))
    ax.text(0.0, 0.2, "front", ha="center", va="top", fontsize=6.5, color="0.5")
    for a, b, used in edges:
        pa, pb = np.array(NODE_XY[a]), np.array(NODE_XY[b])
        style = dict(arrowstyle="-|>", mutation_scale=7, lw=0.5 if dense else 1.0, color="0.25" if dense else "k",
                     alpha=0.7 if dense else 1.0, zorder=2)
        if a == b:
            out = pa / np.linalg.norm(pa)
            perp = np.array([-out[1], out[0]])
            start, end = pa + _R * (out + 0.6 * perp) / 1.17, pa + _R * (out - 0.6 * perp) / 1.17
            ax.add_patch(FancyArrowPatch(start, end, connectionstyle="arc3,rad=-2.2", **style))
            where = pa + out * (_R + 0.32)
        else:
            u = (pb - pa) / np.linalg.norm(pb - pa)
            ax.add_patch(FancyArrowPatch(pa + _R * u, pb - _R * u, connectionstyle="arc3,rad=0.12", **style))
            where = (pa + pb) / 2 + 0.12 * np.array([pb[1] - pa[1], pa[0] - pb[0]])
        if label_sensors and not dense:
            ax.text(*where, "+".join(used), fontsize=6, ha="center", va="center", color="0.3",
                    bbox=dict(facecolor="white", edgecolor="none", pad=0.5, alpha=0.8))
    for k, xy in NODE_XY.items():
        ring = "tab:orange" if k in unbound else "k"
        ax.add_patch(Circle(xy, _R, facecolor="white", edgecolor=ring, lw=2.2 if k in unbound else 1.0, zorder=3))
        ax.text(*xy, f"femur\n({k})", ha="center", va="center", fontsize=6, zorder=4, linespacing=0.9)
        if k == cut_leg:
            ax.plot(xy[0] + 0.3, xy[1] + 0.32, marker="x", ms=11, mew=2.5, color="red", zorder=5)
    ax.set_xlim(-2.0, 2.0)
    ax.set_ylim(-1.75, 1.6)
    ax.set_aspect("equal")
    ax.axis("off")
    if title:
        ax.set_title(title)


@styled
def figure_7(dirs=None, architectures: tuple[str, ...] = ARCHITECTURES):
    """Fig. 7 (needs no log): the shipped architecture configs."""
    fig = new_figure(7.2, 2.9)
    axes = np.atleast_1d(fig.subplots(1, len(architectures)))
    names = joint_names()
    notes = []
    for k, (ax, name) in enumerate(zip(axes, architectures)):
        arch = load("architecture", name)
        w = routing_matrix(arch)
        plot_connectivity(ax, w)
        panel(ax, "abcdef"[k], arch.name)
        lost = [names[j] for j in unbound_joints(w, leg_sensors(CUT_LEG))]
        text = ", ".join(lost) if lost else "none"
        ax.text(0.5, 0.0, f"unbound when leg {CUT_LEG} is cut:\n{text}", transform=ax.transAxes, ha="center",
                va="top", fontsize=7, color="tab:orange" if lost else "0.3")
        notes.append(f"{arch.name} ({'W = 1/M everywhere' if arch.routing == 'all' else 'one sensor per joint'}; "
                     f"unbound under the cut: {text})")
    return set_caption(fig, (
        "Fig. 7. The connectivity of the sensory RBF layer that binds the motor and sensory phases, from each "
        "architecture's routing matrix W (eq. 2). Each node is the coxa-femur joint femur(k) of leg k, placed as "
        "on the robot (front up); an arrow from leg a to leg b means a sensor of leg a (labelled touch, desc, "
        "back) entrains femur(b); the body-coxa joints, omitted as in the paper, take back(.) of the same legs. "
        "Self-sense connects each joint to its strongly coupled sensor, circ-sense to the neighbouring leg's, the "
        "proposed architecture each joint to all 18 sensors. The red cross marks leg 6, which provides no sensory "
        "output in the sensory-cut scenario; joints then left without entrainment are ringed in orange. "
        + "; ".join(notes) + "."
    ))
