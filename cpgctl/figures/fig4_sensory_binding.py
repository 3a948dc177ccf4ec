"""Fig. 4: sensory RBF neurons binding to the sensory CPG of x_back(1), for each trained gait.

Left: the weights m^sens_{back(1), coxa(k)}, k = 1..6, over the training, projected into UV
space (U = u2 - u1, V = v2 - v1, ``matsuoka.uv``), on the limit cycle of the back(1) sensory CPG
over the last cycles of the log (grey line) and the limit-cycle segments selected by each
neuron's target d^e_coxa(k) (black points); red crosses: the final weights. Right: cosine
similarity of the final weights m^sens_{back(1), j} between all 12 joints (``metrics.cosine_similarity``;
SIMILARITY_SENSOR below). The panel title gives the number of limit-cycle segments the final coxa
weights bind to (``metrics.binding_phases``, ``count_segments``) against the number of distinct
coxa power strokes of the gait (the paper's 2, 3, 6 for tripod, caterpillar, ripple).
"""

from __future__ import annotations

import numpy as np

from cpgctl.analysis import metrics
from cpgctl.config import GaitConfig, joint_names, sensor_names
from cpgctl.figures.common import (
    GAITS, LEG_COLOURS, Run, as_runs, n_rows, new_figure, panel, read, run_config, set_caption, status_note, styled, with_log,
)
from cpgctl.store.log import LogError, open_log
from cpgctl.neuro.matsuoka import uv
from cpgctl.neuro.routing import BACK1
from cpgctl.neuro.targets import gait_events

BINDING_SENSOR = BACK1
"""Sensory CPG of the UV panels: back(1) (the paper's Fig. 4 caption)."""
SIMILARITY_SENSOR = BACK1
"""Sensor i of the similarity matrices: back(1), as the UV panels and the report's Fig. 4 claims (the
paper's Fig. 4 caption says back(1), its Sec. VI text back(2))."""
BOUND_JOINTS = list(range(6))
"""Joints of the UV panels: coxa(1..6)."""
LAST_CYCLES = 3


def _segment_groups(masks: np.ndarray) -> list[list[int]]:
    """Neurons whose target selects the same limit-cycle samples, grouped (masks (n, k) bool)."""
    groups: list[list[int]] = []
    for k in range(masks.shape[1]):
        for g in groups:
            if np.array_equal(masks[:, g[0]], masks[:, k]):
                g.append(k)
                break
        else:
            groups.append([k])
    return groups


def plot_uv_binding(ax, cycle: np.ndarray, masks: np.ndarray, weights: np.ndarray, labels: list[str],
                    colours=LEG_COLOURS, group_label=None, segment_label: str = "segment where $d^e = 1$") -> None:
    """RBF weight trajectories binding to limit-cycle segments, in UV space.

    cycle: (n, 4) CPG states over the last cycles; masks: (n, k) where neuron k's target is 1;
    weights: (K, k, 4) weight trajectories over training; labels: (k,) neuron names.
    ``group_label(members)`` names a segment shared by the neurons ``members`` (default: their labels).
    """
    cu, cv = uv(cycle)
    ax.plot(cu, cv, "-", color="0.6", lw=0.8, zorder=1, label="limit cycle (last cycles)")
    for g in _segment_groups(masks):
        sel = masks[:, g[0]]
        if not sel.any():
            continue
        ax.plot(cu[sel], cv[sel], ".", color="k", ms=3, zorder=2)
        text = group_label(g) if group_label else ", ".join(labels[k] for k in g)
        centre = np.array([cu.mean(), cv.mean()])
        scale = np.maximum([np.ptp(cu), np.ptp(cv)], 1e-9)
        at = np.array([cu[sel].mean(), cv[sel].mean()])
        out = (at - centre) / scale
        away = at + 0.2 * out / max(np.linalg.norm(out), 1e-9) * scale
        ax.annotate(text, at, xytext=away, fontsize=6.5, ha="center", va="center",
                    arrowprops=dict(arrowstyle="-", color="0.3", lw=0.5))
    ax.plot([], [], ".", color="k", ms=4, label=segment_label)
    wu, wv = uv(weights)
    for k in range(weights.shape[1]):
        c = colours[k % len(colours)]
        ax.plot(wu[:, k], wv[:, k], "-", color=c, lw=0.8, alpha=0.85, zorder=3, label=labels[k])
        ax.plot(wu[0, k], wv[0, k], "o", color=c, ms=3, zorder=3)
        ax.plot(wu[-1, k], wv[-1, k], "x", color="red", ms=7, mew=1.8, zorder=5)
    ax.plot([], [], "x", color="red", ms=6, mew=1.8, label="final weight")
    ax.set_xlabel("$U = u_2 - u_1$")
    ax.set_ylabel("$V = v_2 - v_1$")
    ax.margins(0.18)


def plot_similarity(ax, s: np.ndarray, labels: list[str], annotate: bool = True):
    """A cosine-similarity matrix (n, n) with joint labels; returns the image (for a colour bar)."""
    im = ax.imshow(s, cmap="RdBu_r", vmin=-1, vmax=1)
    n = len(labels)
    ax.set_xticks(range(n), labels, rotation=90, fontsize=6.5)
    ax.set_yticks(range(n), labels, fontsize=6.5)
    ax.tick_params(length=0)
    for spine in ax.spines.values():
        spine.set_visible(False)
    if annotate:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{s[i, j]:.1f}", ha="center", va="center", fontsize=4.5,
                        color="white" if abs(s[i, j]) > 0.6 else "black")
    return im


def binding_data(run: Run) -> dict:
    """Reads only the slices Fig. 4 needs from a training log."""
    path = run.logs["train"]
    total = n_rows(path)
    attrs = run.attrs("train")
    cfg_period = float(run_config(attrs)["gait"]["period"])
    dt = float(attrs.get("dt", 0.01))
    n_last = min(total, int(round(LAST_CYCLES * cfg_period / dt)))
    rows = slice(total - n_last, total)
    with_rows = read(path, ["sensory_cpg/y", "targets/d_e"], rows)
    with open_log(path) as f:
        for name in ("weights/sensory_m", "weights/step"):
            if name not in f:
                raise LogError(f"{path}: has no dataset '{name}'")
        if f["weights/sensory_m"].shape[0] == 0:
            raise LogError(f"{path}: has no logged weights")
        traj = f["weights/sensory_m"][:, BINDING_SENSOR, BOUND_JOINTS, :]
        final = f["weights/sensory_m"][-1, SIMILARITY_SENSOR, :, :]
        steps = f["weights/step"][()]
    cycle = with_rows["sensory_cpg/y"][:, BINDING_SENSOR, :]
    one_cycle = metrics.cycle_of(cycle, max(1, int(round(cfg_period / dt))))
    segments = metrics.count_segments(metrics.binding_phases(traj[-1].astype(float), one_cycle))
    gait = GaitConfig.model_validate(run_config(attrs)["gait"])
    strokes = len(np.unique(np.round(gait_events(gait).start_e[BOUND_JOINTS], 6)))
    return {
        "cycle": cycle, "masks": with_rows["targets/d_e"][:, BOUND_JOINTS] > 0.5,
        "weights": traj, "final": final, "time": steps * dt, "attrs": attrs,
        "segments": segments, "strokes": strokes,
    }


def runs_per_gait(runs: list[Run]) -> dict[str, Run]:
    """One training log per gait found, the paper's gaits first; 'proposed' preferred, then the order given."""
    found: dict[str, list[tuple[int, Run]]] = {}
    for r in with_log(runs, "train"):
        a = r.attrs("train")
        found.setdefault(str(a.get("gait", "?")), []).append((0 if a.get("architecture") == "proposed" else 1, r))
    order = [g for g in GAITS if g in found] + [g for g in found if g not in GAITS]
    return {g: min(found[g], key=lambda x: x[0])[1] for g in order}


def _coxa_group(labels):
    def name(members):
        return "coxa(" + ",".join(labels[k][5:-1] for k in members) + ")"
    return name


@styled
def figure_4(dirs):
    per_gait = runs_per_gait(as_runs(dirs))
    if not per_gait:
        raise LogError("figure 4 needs a training log (train.h5)")
    n = len(per_gait)
    fig = new_figure(7.2, 2.9 * n + 0.5)
    axes = np.atleast_2d(fig.subplots(n, 2, width_ratios=[1.25, 1.0]))
    names = joint_names()
    labels = [names[j] for j in BOUND_JOINTS]
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    parts = []
    for row, (gait, run) in enumerate(per_gait.items()):
        data = binding_data(run)
        a, b = next(letters), next(letters)
        ax = axes[row, 0]
        plot_uv_binding(ax, data["cycle"], data["masks"], data["weights"], labels, group_label=_coxa_group(labels))
        panel(ax, a, f"{gait}: $m^{{sens}}_{{back(1),\\,coxa(k)}}$, {data['time'][-1]:.0f} s of training")
        ax.text(0.02, 0.97, f"final weights on {data['segments']} segment(s)\n{data['strokes']} coxa power strokes "
                f"per cycle", transform=ax.transAxes, va="top", fontsize=6.5, color="0.25")
        if row == 0:
            handles, texts = ax.get_legend_handles_labels()
        im = plot_similarity(axes[row, 1], metrics.cosine_similarity(data["final"]), names)
        panel(axes[row, 1], b, f"{gait}: similarity of $m^{{sens}}_{{back(1),\\,j}}$")
        fig.colorbar(im, ax=axes[row, 1], shrink=0.85, label="cosine similarity")
        parts.append(f"({a}, {b}) {gait} ({run.logs['train']}, architecture {data['attrs'].get('architecture', '?')}"
                     f"{status_note(data['attrs'])}; the final coxa weights lie on {data['segments']} limit-cycle "
                     f"segment(s), the gait has {data['strokes']} distinct coxa power strokes)")
    fig.legend(handles, texts, loc="outside lower center", ncol=5, frameon=False)
    return set_caption(fig, (
        "Fig. 4. Sensory RBF neurons binding to the sensory CPG that models the phase of x_back(1), for each "
        "trained gait: " + "; ".join(parts) + ". Left: the weights m^sens_{back(1), coxa(k)}, k = 1..6 "
        f"(coloured, a dot at the random start), logged every few steps during training and projected into UV "
        f"space, U = u2 - u1, V = v2 - v1; grey: the back(1) sensory CPG limit cycle over the last "
        f"{LAST_CYCLES} cycles of the log; black points: its segments where the neurons' targets d^e_coxa(k) "
        f"are 1 (labelled by the joints that share them); red crosses: the final weights; segments counted by "
        f"clustering the cycle phases of the final weights' nearest limit-cycle points (gaps > 1/18 cycle). "
        f"Right: the cosine similarity of the final raw weight vectors m^sens_{{{sensor_names()[SIMILARITY_SENSOR]}, "
        f"j}} between the 12 joints (the same sensory CPG as on the left, as the paper's Fig. 4 caption; its Sec. VI "
        f"text names back(2)): joints whose extension events are concurrent have similar weights."
    ))
