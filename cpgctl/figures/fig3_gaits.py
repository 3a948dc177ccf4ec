"""Fig. 3: the target gait patterns (tripod, caterpillar, ripple) of protocol §2, one cycle each.

Blue rectangles: extensor events d^e = 1; green: flexor events d^f = 1. Rows are the joint order
of the code, coxa(1..6) then femur(1..6); the events come from ``targets.gait_events`` (the
gait's swing windows and any overrides in its config file).

Given training logs (beyond the paper, issue 15), a second row shows the gait the robot walked: for
one training per (gait, robot), each foot's contact over the last 50 s folded onto the gait cycle (the
targets' own clock, t mod T), as the fraction of cycles the foot is down at each phase, with the leg's
target swing window outlined and each leg's touch-downs per cycle and phase concentration R
(``metrics.steps_per_cycle``, ``metrics.phase_concentration``: the training summary's clean-leg test).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle

from cpgctl.analysis import metrics
from cpgctl.config import LEGS, GaitConfig, design_name, joint_names, load
from cpgctl.figures.common import (
    EXT, FLEX, GAITS, Run, as_runs, n_rows, new_figure, panel, read, run_config, set_caption, status_note, styled,
    with_log,
)
from cpgctl.neuro.targets import Events, cycle_phase, gait_events

LAST = 50.0
"""Seconds at the end of a training whose foot contacts the walked-gait panels fold (the summary's)."""
PHASE_BINS = 72
MAX_WALKED = 6
"""At most this many walked-gait panels (one per gait and robot, the paper's gait order), three to a row."""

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


def stance_map(contact: np.ndarray, time: np.ndarray, period: float, bins: int = PHASE_BINS) -> np.ndarray:
    """(legs, bins): the fraction of samples in each phase bin of t mod period at which each foot is down
    (contact > 0.5); NaN for a bin without samples."""
    idx = np.minimum((cycle_phase(time, period) * bins).astype(int), bins - 1)
    count = np.bincount(idx, minlength=bins).astype(float)
    down = np.stack([np.bincount(idx, weights=(contact[:, k] > 0.5).astype(float), minlength=bins)
                     for k in range(contact.shape[1])])
    with np.errstate(invalid="ignore", divide="ignore"):
        return down / np.where(count > 0, count, np.nan)


def walked_data(run: Run) -> dict:
    """The last LAST seconds of a training's foot contacts, its gait and robot, and its stepping measures."""
    path = run.logs["train"]
    attrs = run.attrs("train")
    cfg = run_config(attrs)
    dt = float(attrs.get("dt", 0.01))
    total = n_rows(path)
    data = read(path, ["time", "robot/contact"], slice(max(0, total - int(round(LAST / dt))), total))
    gait = GaitConfig.model_validate(cfg["gait"])
    time, contact = data["time"], data["robot/contact"]
    steps = metrics.steps_per_cycle(contact, time, gait.period, LAST)
    conc = metrics.phase_concentration(contact, time, 0, LAST)
    return {"gait": gait, "robot": design_name(cfg["robot"]["name"], cfg["modulation"]["name"]), "folder": run.folder.name,
            "map": stance_map(contact, time, gait.period), "steps": steps, "R": conc,
            "clean": metrics.clean_legs(steps, conc), "note": status_note(attrs)}


def plot_walked(ax, d: dict, letter: str, ylabels: bool = True) -> None:
    """Foot contact per leg (rows leg 1..6 top to bottom) folded on the cycle, the target swing outlined;
    the right axis gives each leg's touch-downs per cycle / R (red where the leg is not clean)."""
    g: GaitConfig = d["gait"]
    T, n = g.period, len(LEGS)
    ax.imshow(d["map"], aspect="auto", cmap="Greys", vmin=0, vmax=1, interpolation="nearest", extent=(0, T, n, 0))
    for row, k in enumerate(LEGS):
        for a, b in event_spans(g.swing_start[k], g.swing_start[k] + g.swing_duration):
            ax.add_patch(Rectangle((a * T, row + 0.08), (b - a) * T, 0.84, fill=False, edgecolor="tab:red", lw=1.0))
    ax.set_xlim(0, T)
    ax.set_ylim(n, 0)
    ax.set_yticks(np.arange(n) + 0.5, [f"leg {k}" for k in LEGS])
    ax.tick_params(axis="y", length=0, labelleft=ylabels)
    right = ax.twinx()
    right.set_ylim(n, 0)
    right.set_yticks(np.arange(n) + 0.5, [f"{s:.2f}/{r:.2f}" for s, r in zip(d["steps"], d["R"])])
    right.tick_params(axis="y", length=0, labelsize=6)
    for label, clean in zip(right.get_yticklabels(), d["clean"]):
        label.set_color("0.25" if clean else "tab:red")
    right.spines[:].set_visible(False)
    ax.set_xlabel("t mod T (s)")
    robot = d["robot"]
    if len(robot) > 26 and "-" in robot[:26]:  # a long design name on two lines, broken at a '-'
        cut = robot[:26].rindex("-") + 1
        robot = robot[:cut] + "\n" + robot[cut:]
    panel(ax, letter, f"{g.name}\n{robot}, {int(d['clean'].sum())}/6 clean{d['note']}", fontsize=7)


def _walked_runs(runs: list[Run]) -> list[dict]:
    """One training per (gait, robot), proposed first, in the paper's gait order, at most MAX_WALKED."""
    configs = [(run, run_config(run.attrs("train"))) for run in with_log(runs, "train")]
    chosen: dict[tuple[str, str], Run] = {}
    for run, cfg in sorted(configs, key=lambda rc: rc[1]["architecture"]["name"] != "proposed"):
        chosen.setdefault((cfg["gait"]["name"], design_name(cfg["robot"]["name"], cfg["modulation"]["name"])), run)

    def rank(key: tuple[str, str]) -> tuple:  # a design's gait ('ripple-short-retraction') beside its paper gait
        base = key[0].split("-")[0]
        return (GAITS.index(base) if base in GAITS else len(GAITS), key[0] != base, key)

    return [walked_data(chosen[key]) for key in sorted(chosen, key=rank)[:MAX_WALKED]]


@styled
def figure_3(dirs=None, gaits: tuple[str, ...] = GAITS):
    """Fig. 3 (needs no log): the shipped gait configs; with training logs among ``dirs`` also the gaits walked."""
    walked = _walked_runs(as_runs(dirs)) if dirs else []
    rows = -(-len(walked) // 3)
    fig = new_figure(7.2, 3.6 + 2.4 * rows)
    top, bottom = (fig.subfigures(2, 1, height_ratios=[3.6, 2.4 * rows]) if walked else (fig, None))
    axes = top.subplots(1, len(gaits), sharey=True)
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
    top.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, frameon=False)
    caption = (
        "Fig. 3. The target gait patterns over one cycle (T = 2.23 s). The blue and green rectangles mark "
        "extensor d^e = 1 and flexor d^f = 1 events, respectively (protocol §2: in the swing window of leg k, "
        "femur(k) lifts, coxa(k) protracts, femur(k) descends, each for a third of the swing; coxa(k) "
        "retracts in the middle third of the stance). " + "; ".join(texts) + "."
    )
    if walked:
        letters = "defghi"
        waxes = np.atleast_1d(bottom.subplots(rows, 3)).ravel()
        for k, (ax, d) in enumerate(zip(waxes, walked)):
            plot_walked(ax, d, letters[k], ylabels=(k % 3 == 0))
        for ax in waxes[len(walked):]:
            ax.set_visible(False)
        runs_text = "; ".join(f"({letters[k]}) {d['folder']}" for k, d in enumerate(walked))
        caption += (
            " Beyond the paper: the gaits walked, over the last 50 s of training: each foot's contact folded on "
            "the gait cycle (t mod T, the targets' clock; black: down on every cycle at that phase, white: never), "
            "the leg's target swing window outlined in red; right of each row the leg's touch-downs per cycle "
            "(after >= 0.1 s in the air) / the phase concentration R of its touch-downs, in red where the "
            "leg does not step cleanly (0.9-1.1 per cycle, R >= 0.9). " + runs_text + "."
        )
    return set_caption(fig, caption)
