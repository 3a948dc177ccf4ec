"""Fig. 6: target-activation overlap over the training (protocol §6, ``metrics.overlap``).

For every RBF neuron and every window in which its target is 1, the peak activation inside the
window, plotted at the window's start time: sensory (18 x 12 neurons, target d^e_j), extensor
and flexor (12 each). The paper's final bounds (``summary.PAPER_OVERLAP``) are drawn in red; the
y axis is a logit scale so that both the weak start and the approach to 1 are visible.
"""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator

from cpgctl.analysis import metrics
from cpgctl.figures.common import EXT, FLEX, Run, as_runs, new_figure, panel, read, set_caption, status_note, styled, with_log
from cpgctl.store.log import LogError
from cpgctl.analysis.summary import PAPER_OVERLAP, sensory_targets

LAST = 50.0
"""Seconds at the end of the training over which the final range is given (as in the summary)."""
_COLOURS = {"sensory": "0.35", "extensor": EXT, "flexor": FLEX}
_CLIP = 1e-4


def plot_overlap(ax, t: np.ndarray, peak: np.ndarray, bounds: tuple[float, float] | None, label: str,
                 colour="0.3", final: tuple[float, float] | None = None) -> None:
    """Peak activation per target window (t: (W,) window starts, s; peak: (W,)) on a logit axis.

    ``bounds``: the paper's final bounds (red); ``final``: the measured (min, max) over the last windows.
    """
    ax.scatter(t, np.clip(peak, _CLIP, 1 - _CLIP), s=1.5, color=colour, alpha=0.5, lw=0, rasterized=True,
               label=f"{label} RBF neurons")
    ax.set_yscale("logit")
    if bounds is not None:
        for b in bounds:
            ax.axhline(b, color="red", lw=0.9, ls="--")
        ax.axhspan(*bounds, color="red", alpha=0.07, lw=0)
        ax.plot([], [], color="red", ls="--", lw=0.9, label=f"paper's final bounds [{bounds[0]}, {bounds[1]}]")
    if final is not None and np.isfinite(final).all():
        ax.text(0.99, 0.04, f"last {LAST:g} s: [{final[0]:.3f}, {final[1]:.3f}]", transform=ax.transAxes,
                ha="right", va="bottom", fontsize=7, bbox=dict(facecolor="white", edgecolor="none", alpha=0.8))
    ax.set_ylim(0.01, 0.9999)
    ticks = [0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 0.9999]
    ax.yaxis.set_major_locator(FixedLocator(ticks))
    ax.yaxis.set_major_formatter(FixedFormatter([f"{v:g}" for v in ticks]))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.grid(axis="y", color="0.9", lw=0.5)
    ax.set_ylabel("peak activation\nin target window")
    ax.legend(loc="lower left", fontsize=7, markerscale=4, frameon=True, framealpha=0.85)


def overlaps(run: Run) -> dict:
    """metrics.overlap of the sensory, extensor and flexor neurons of a training log, and their final ranges."""
    path = run.logs["train"]
    data = read(path, ["time", "sensory_rbf/a", "motor_rbf/a_e", "motor_rbf/a_f", "targets/d_e", "targets/d_f"], slice(None))
    time, d_e = data["time"], data["targets/d_e"]
    out = {"attrs": data["attrs"], "time": time}
    for kind, a, d in (
        ("sensory", data.pop("sensory_rbf/a"), sensory_targets(d_e)),
        ("extensor", data["motor_rbf/a_e"], d_e),
        ("flexor", data["motor_rbf/a_f"], data["targets/d_f"]),
    ):
        out[kind] = metrics.overlap(a, d, time)
        out[f"{kind}_final"] = metrics.overlap_range(a, d, time, LAST)
    return out


@styled
def figure_6(dirs):
    """Fig. 6 of the first run folder among ``dirs`` with a training log."""
    run = next(iter(with_log(as_runs(dirs), "train")), None)
    if run is None:
        raise LogError("figure 6 needs a training log (train.h5)")
    data = overlaps(run)
    fig = new_figure(7.2, 5.6)
    axes = fig.subplots(3, 1, sharex=True)
    for ax, (kind, letter) in zip(axes, (("sensory", "a"), ("extensor", "b"), ("flexor", "c"))):
        t, _, peak = data[kind]
        plot_overlap(ax, t, peak, PAPER_OVERLAP[kind], kind, _COLOURS[kind], data[f"{kind}_final"])
        panel(ax, letter, f"{kind} RBF neurons")
    axes[-1].set_xlabel("training time t (s), start of the target window")
    axes[-1].set_xlim(0, float(data["time"][-1]) + 1)
    attrs = data["attrs"]
    finals = ", ".join(
        f"{k} [{data[f'{k}_final'][0]:.3f}, {data[f'{k}_final'][1]:.3f}] (paper [{PAPER_OVERLAP[k][0]}, {PAPER_OVERLAP[k][1]}])"
        for k in PAPER_OVERLAP
    )
    return set_caption(fig, (
        f"Fig. 6. Target-activation overlap during the training ({attrs.get('gait', '?')} gait, "
        f"{attrs.get('architecture', '?')} architecture, {run.logs['train']}{status_note(attrs)}). Each point is "
        f"one RBF neuron in one window where its target is 1 (d^e_j for the sensory neurons (i, j) and the "
        f"extensors, d^f_j for the flexors): the peak activation inside that window, at the window's start time "
        f"(metrics.overlap; logit axis). High values mean the target is concurrent with the activation peak. "
        f"Red: the paper's final bounds. Over the last {LAST:g} s: {finals}."
    ))
