"""Fig. 3: the target gait patterns (tripod, caterpillar, ripple) of protocol §2, one cycle each.

Blue rectangles: extensor events d^e = 1; green: flexor events d^f = 1. Rows are the joint order
of the code, coxa(1..6) then femur(1..6); the events come from ``targets.gait_events`` (the
gait's swing windows and any overrides in its config file).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle

from cpgctl.config import joint_names, load
from cpgctl.figures.common import EXT, FLEX, GAITS, new_figure, panel, set_caption, styled
from cpgctl.targets import Events, gait_events

_DESCRIPTION = {
    "tripod": "legs {1, 6, 3} and {2, 5, 4} alternate between stance and swing",
    "caterpillar": "one contralateral pair swings at a time, in the order {3, 4}, {1, 2}, {5, 6}",
    "ripple": "one leg swings at a time, in the order 3, 2, 6, 4, 1, 5",
}


def event_spans(start: float, end: float) -> list[tuple[float, float]]:
    """An event [start, end) of cycle fractions (mod 1) as one or two spans inside [0, 1)."""
    length = (end - start) % 1.0
    if start + length <= 1.0:
        return [(start, start + length)]
    return [(start, 1.0), (0.0, start + length - 1.0)]


def plot_gait_pattern(ax, events: Events, names: list[str], title: str = "", ylabels: bool = True) -> None:
    """One cycle of the event table: a row per joint (``names`` in the events' order), time in s."""
    n = len(names)
    T = events.period
    for j in range(n):
        row = n - 1 - j
        for start, end, colour in ((events.start_e, events.end_e, EXT), (events.start_f, events.end_f, FLEX)):
            for a, b in event_spans(start[j], end[j]):
                ax.add_patch(Rectangle((a * T, row + 0.12), (b - a) * T, 0.76, facecolor=colour, edgecolor="none"))
    ax.axhline(n / 2 - 0.0, color="0.6", lw=0.6)
    for x in np.arange(1, 6) * T / 6:
        ax.axvline(x, color="0.88", lw=0.5, zorder=0)
    ax.set_xlim(0, T)
    ax.set_ylim(0, n)
    if ylabels:
        ax.set_yticks(np.arange(n) + 0.5, names[::-1])
    ax.tick_params(axis="y", length=0, labelleft=ylabels)
    ax.set_xlabel("t (s)")
    if title:
        ax.set_title(title)


@styled
def figure_3(dirs=None, gaits: tuple[str, ...] = GAITS):
    """Fig. 3 (needs no log): the shipped gait configs."""
    fig = new_figure(7.2, 3.6)
    axes = fig.subplots(1, len(gaits), sharey=True)
    names = joint_names()
    texts = []
    for k, (ax, name) in enumerate(zip(np.atleast_1d(axes), gaits)):
        g = load("gait", name)
        plot_gait_pattern(ax, gait_events(g), names, title=f"{g.name}", ylabels=(k == 0))
        panel(ax, "abc"[k])
        texts.append(f"({'abc'[k]}) {g.name}: {_DESCRIPTION.get(g.name, 'as in its config file')}")
    ax = np.atleast_1d(axes)[-1]
    ax.add_patch(Rectangle((0, 0), 0, 0, color=EXT, label="extensor $d^e = 1$"))
    ax.add_patch(Rectangle((0, 0), 0, 0, color=FLEX, label="flexor $d^f = 1$"))
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, frameon=False)
    return set_caption(fig, (
        "Fig. 3. The target gait patterns over one cycle (T = 2.23 s). The blue and green rectangles mark "
        "extensor d^e = 1 and flexor d^f = 1 events, respectively (protocol §2: in the swing window of leg k, "
        "femur(k) lifts, coxa(k) protracts, femur(k) descends, each for a third of the swing; coxa(k) "
        "retracts in the middle third of the stance). " + "; ".join(texts) + "."
    ))
