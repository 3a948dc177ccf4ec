"""Fig. 5: motor RBF neurons binding to their limit-cycle segments, and their activations
against the targets at the start and at the end of the training.

Left: the extensor (blue) and flexor (green) weights m^e_j, m^f_j of a few joints over the
training in the UV space of motor CPG j, on its limit cycle over the last cycles (grey) with the
segments where d^e_j = 1 and d^f_j = 1 (black); red crosses: the final weights. Middle / right:
a^e_j (blue), a^f_j (green) against d^e_j, d^f_j (black pulses) over the first and last cycles.
"""

from __future__ import annotations

import numpy as np

from cpgctl.config import joint_names
from cpgctl.figures.common import (
    EXT, FLEX, Run, as_runs, n_rows, new_figure, panel, read, run_config, set_caption, status_note, styled, with_log,
)
from cpgctl.figures.fig4_sensory_binding import plot_uv_binding
from cpgctl.store.log import LogError, open_log
from cpgctl.neuro.routing import joint_index

JOINTS = [joint_index("coxa", 1), joint_index("femur", 1)]
"""Joints shown: coxa(1) and femur(1), the front-left leg."""
CYCLES = 3
"""Gait cycles shown at the start and at the end of the training (and of the limit cycle)."""


def plot_activations(ax, t: np.ndarray, a_e: np.ndarray, a_f: np.ndarray, d_e: np.ndarray, d_f: np.ndarray,
                     legend: bool = False) -> None:
    """Activations a^e (blue), a^f (green) and targets d^e, d^f (black pulses) of one joint; t (T,) s."""
    ax.fill_between(t, 0, d_e, step="post", color=EXT, alpha=0.12, lw=0)
    ax.fill_between(t, 0, d_f, step="post", color=FLEX, alpha=0.12, lw=0)
    ax.step(t, d_e, where="post", color="k", lw=0.9, label="$d^e$")
    ax.step(t, d_f, where="post", color="k", lw=0.9, ls=(0, (3, 2)), label="$d^f$")
    ax.plot(t, a_e, color=EXT, lw=1.2, label="$a^e$")
    ax.plot(t, a_f, color=FLEX, lw=1.2, label="$a^f$")
    ax.set_ylim(0, 1.08)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("t (s)")
    if legend:
        ax.legend(loc="upper right", ncol=4, fontsize=6.5, frameon=True, framealpha=0.9, borderpad=0.3)


def motor_data(run: Run, joints: list[int] = JOINTS) -> dict:
    """Reads only the slices Fig. 5 needs from a training log."""
    path = run.logs["train"]
    total = n_rows(path)
    attrs = run.attrs("train")
    dt = float(attrs.get("dt", 0.01))
    n = min(total, int(round(CYCLES * run_config(attrs)["gait"]["period"] / dt)))
    names = ["time", "motor_rbf/a_e", "motor_rbf/a_f", "targets/d_e", "targets/d_f"]
    start = read(path, names, slice(0, n))
    end = read(path, names + ["motor_cpg/y"], slice(total - n, total))
    with open_log(path) as f:
        for name in ("weights/motor_m_e", "weights/motor_m_f", "weights/step"):
            if name not in f or f[name].shape[0] == 0:
                raise LogError(f"{path}: has no logged '{name}'")
        m_e, m_f = f["weights/motor_m_e"][:, joints, :], f["weights/motor_m_f"][:, joints, :]
        steps = f["weights/step"][()]
    return {"start": start, "end": end, "m_e": m_e, "m_f": m_f, "weights_time": steps * dt, "attrs": attrs}


@styled
def figure_5(dirs, joints: list[int] = JOINTS):
    """Fig. 5 of the first run folder among ``dirs`` with a training log."""
    run = next(iter(with_log(as_runs(dirs), "train")), None)
    if run is None:
        raise LogError("figure 5 needs a training log (train.h5)")
    data = motor_data(run, joints)
    names = joint_names()
    fig = new_figure(7.4, 2.5 * len(joints) + 0.2)
    axes = np.atleast_2d(fig.subplots(len(joints), 3, width_ratios=[1.0, 1.25, 1.25]))
    letters = iter("abcdefghijklmnop")
    end, start = data["end"], data["start"]
    for r, j in enumerate(joints):
        ax = axes[r, 0]
        masks = np.stack([end["targets/d_e"][:, j] > 0.5, end["targets/d_f"][:, j] > 0.5], axis=1)
        weights = np.stack([data["m_e"][:, r], data["m_f"][:, r]], axis=1)
        plot_uv_binding(ax, end["motor_cpg/y"][:, j], masks, weights, ["$m^e$ extensor", "$m^f$ flexor"],
                        colours=(EXT, FLEX), group_label=lambda g: "extension" if g[0] == 0 else "flexion",
                        segment_label="segment where $d = 1$")
        panel(ax, next(letters), f"{names[j]}: weights")
        if r == 0:
            handles, texts = ax.get_legend_handles_labels()
        for c, (part, when) in enumerate(((start, "start"), (end, "end"))):
            ax = axes[r, c + 1]
            plot_activations(ax, part["time"], part["motor_rbf/a_e"][:, j], part["motor_rbf/a_f"][:, j],
                             part["targets/d_e"][:, j], part["targets/d_f"][:, j], legend=False)
            panel(ax, next(letters), f"{names[j]}: {when} of training")
            if c == 0:
                ax.set_ylabel("activation / target")
                if r == 0:
                    more = ax.get_legend_handles_labels()
                    handles, texts = handles + more[0], texts + more[1]
    fig.legend(handles, texts, loc="outside lower center", ncol=5, frameon=False)
    attrs = data["attrs"]
    return set_caption(fig, (
        f"Fig. 5. Motor RBF neurons of {', '.join(names[j] for j in joints)} ({attrs.get('gait', '?')} gait, "
        f"{attrs.get('architecture', '?')} architecture, {run.logs['train']}{status_note(attrs)}). Left: the "
        f"extensor (blue) and flexor (green) weights over {data['weights_time'][-1]:.0f} s of training (a dot at "
        f"the random start) binding to their target segments (black: where d^e = 1 and d^f = 1 on the motor CPG "
        f"limit cycle of the last {CYCLES} cycles, grey), projected into UV space (U = u2 - u1, V = v2 - v1); red "
        f"crosses: the final weights. Middle and right: the activations a^e (blue) and a^f (green) over the first "
        f"and the last {CYCLES} cycles; at the start they are weak and not uniform, after training they peak "
        f"during the target pulses d(t) = 1 (black; d^e solid, d^f dashed)."
    ))
