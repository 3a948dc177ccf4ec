"""Fig. 8: synchronisation of the three architectures (Sec. V-C, protocol §7).

(a-c) Pose evolution in the phase-shift scenario of self-sense, circ-sense and the proposed
architecture: the commanded angle p of the forced front-left coxa(1) (black) and of the
controlled hind-left coxa(3) (green) around t_shift (red line) and at the end of the run. (d, e) The pose error e(t)
(``evaluation/error``: RMS over the joints of legs 3-6 of p - p^ref(t - Delta [t >= t_shift]),
degrees) of the phase-shift and the sensory-cut scenario, one line per architecture; the
legend gives the mean over the last 20 s (``metrics.mean_last``) and the recovery time on the cycle
(``metrics.cycle_recovery_time``: from when the error's RMS over one gait period stays below the threshold).
"""

from __future__ import annotations

import json

import numpy as np
from matplotlib.ticker import MaxNLocator

from cpgctl.analysis import metrics
from cpgctl.config import PAPER_SCENARIOS, architecture_order, joint_names
from cpgctl.figures.common import (
    ARCH_COLOURS, Run, as_runs, n_rows, new_figure, panel, read, rows_between, set_caption,
    status_note, styled,
)
from cpgctl.store.log import LogError
from cpgctl.neuro.routing import joint_index

SCENARIOS = PAPER_SCENARIOS
FORCED_JOINT = joint_index("coxa", 1)
"""Front-left coxa(1), forced by the replay of the shifted reference."""
CONTROLLED_JOINT = joint_index("coxa", 3)
"""Hind-left coxa(3), under the controller (same tripod group as leg 1)."""
BEFORE, AFTER = 4.5, 9.0
"""Seconds of pose evolution shown before and after t_shift (left window)."""
END = 9.0
"""Seconds of pose evolution shown at the end of the run (right window)."""
FINAL_WINDOW = metrics.FINAL_WINDOW
SMOOTH = 2.23
"""Seconds of the running RMS drawn over the raw error (one gait cycle)."""


def scenario_runs(runs: list[Run]) -> dict[str, dict[str, Run]]:
    """{scenario kind: {architecture: run}}: the first run folder of each architecture holding that log,
    the architecture read from the log; LogError for a log that is not a tripod run or not made from
    its folder's train.h5 (``Run.check_scenario``)."""
    out: dict[str, dict[str, Run]] = {k: {} for k in SCENARIOS}
    for kind in SCENARIOS:
        for r in runs:
            if r.has(kind):
                arch = str(r.check_scenario(kind, "8").get("architecture", r.folder.name))
                out[kind].setdefault(arch, r)
    return out


def running_rms(e: np.ndarray, n: int) -> np.ndarray:
    """RMS of e over the last n samples up to each sample (a causal window, shorter at the start),
    so that the smoothed error does not rise before the disturbance."""
    if n <= 1 or len(e) < 2:
        return np.asarray(e, float)
    c = np.concatenate([[0.0], np.cumsum(np.asarray(e, float) ** 2)])
    hi = np.arange(1, len(e) + 1)
    lo = np.maximum(hi - n, 0)
    return np.sqrt(np.maximum(c[hi] - c[lo], 0.0) / (hi - lo))


def plot_pose(ax, t: np.ndarray, p_forced: np.ndarray, p_controlled: np.ndarray, t_shift: float | None,
              p_target: np.ndarray | None = None, labels: tuple[str, str] = ("coxa(1), forced", "coxa(3), controlled"),
              legend: bool = True) -> None:
    """Pose evolution: forced joint (black), controlled joint (green), t_shift (red, if inside); degrees."""
    if p_target is not None:
        ax.plot(t, p_target, color="0.5", lw=0.8, ls=(0, (2, 2)), label="coxa(3) shifted reference $p^{ref}(t - \\Delta)$")
    ax.plot(t, p_forced, color="k", lw=1.0, label=labels[0])
    ax.plot(t, p_controlled, color="tab:green", lw=1.0, label=labels[1])
    if t_shift is not None and t[0] <= t_shift <= t[-1]:
        ax.axvline(t_shift, color="red", lw=1.2, label="$t_{shift}$")
    ax.set_xlim(t[0], t[-1])
    if legend:
        ax.legend(loc="lower left", fontsize=6.5, ncol=1, framealpha=0.85)


def _broken_pair(fig, spec) -> tuple:
    """Two Axes side by side sharing y, for the windows after the shift and at the end."""
    sub = spec.subgridspec(1, 2, width_ratios=[(BEFORE + AFTER), END], wspace=0.06)
    left = fig.add_subplot(sub[0])
    right = fig.add_subplot(sub[1], sharey=left)
    right.tick_params(labelleft=False)
    right.spines["left"].set_linestyle((0, (2, 2)))
    return left, right


def plot_error(ax, curves: list[tuple[str, np.ndarray, np.ndarray, str]], t_shift: float, dt: float) -> None:
    """Pose error per architecture: curves of (label, t (T,) s, e (T,) degrees, colour); raw thin,
    running RMS over one gait cycle thick."""
    for label, t, e, colour in curves:
        ax.plot(t, e, color=colour, lw=0.4, alpha=0.2)
        ax.plot(t, running_rms(e, int(round(SMOOTH / dt))), color=colour, lw=1.4, label=label)
    ax.axvline(t_shift, color="red", lw=1.2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("pose error e (deg)")
    ax.set_ylim(bottom=0)
    if curves:
        ax.set_xlim(0, max(float(t[-1]) for _, t, _, _ in curves))
        ax.legend(loc="upper left", fontsize=6.5, framealpha=0.85)


def _scenario_attrs(run: Run, kind: str) -> dict:
    a = run.attrs(kind)
    if "t_shift" not in a:
        raise LogError(f"{run.logs[kind]}: has no 't_shift' attribute")
    return a


def pose_data(run: Run, kind: str) -> dict:
    """The commanded angles of two windows: around t_shift and at the end of the run."""
    path = run.logs[kind]
    attrs = _scenario_attrs(run, kind)
    dt = float(attrs.get("dt", 0.01))
    t_shift = float(attrs["t_shift"])
    total = n_rows(path)
    out = {"attrs": attrs, "t_shift": t_shift}
    for key, rows in (("shift", rows_between(t_shift - BEFORE, t_shift + AFTER, dt, total)),
                      ("end", slice(max(0, total - int(round(END / dt))), total))):
        d = read(path, ["time", "control/p"], rows)
        out[key] = {"time": d["time"], "p": d["control/p"]}
    return out


def error_data(run: Run, kind: str) -> dict:
    path = run.logs[kind]
    attrs = _scenario_attrs(run, kind)
    d = read(path, ["time", "evaluation/error"])
    t, e = d["time"], d["evaluation/error"].astype(float)
    t_shift = float(attrs["t_shift"])
    threshold = float(attrs.get("recovery_threshold", 5.0))
    after = t >= t_shift
    final = metrics.mean_last(e[after], t[after], FINAL_WINDOW) if after.any() else float("nan")
    period = float(json.loads(attrs["config"])["gait"]["period"])
    recovery = metrics.cycle_recovery_time(e, t, t_shift, threshold, period) if after.any() else float("nan")
    return {"time": t, "error": e, "attrs": attrs, "t_shift": t_shift, "final": final, "recovery": recovery,
            "threshold": threshold}


def _recovery_text(v: float) -> str:
    return "never" if not np.isfinite(v) else f"{v:.1f} s"


@styled
def figure_8(dirs):
    per_kind = scenario_runs(as_runs(dirs))
    if not any(per_kind.values()):
        raise LogError("figure 8 needs scenario logs (phase-shift.h5 or sensory-cut.h5)")
    pose_kind = "phase-shift" if per_kind["phase-shift"] else "sensory-cut"
    pose_archs = architecture_order(per_kind[pose_kind])
    fig = new_figure(7.4, 5.4)
    ncol = max(3, len(pose_archs))
    gs = fig.add_gridspec(2, 2 * ncol, height_ratios=[1.0, 1.15])
    names = joint_names()
    letters = iter("abcdefghij")
    parts = []
    legend_items = None
    for c in range(ncol):
        letter = next(letters)
        if c >= len(pose_archs):
            continue
        arch = pose_archs[c]
        run = per_kind[pose_kind][arch]
        d = pose_data(run, pose_kind)
        axes = _broken_pair(fig, gs[0, 2 * c : 2 * c + 2])
        for ax, key in zip(axes, ("shift", "end")):
            w = d[key]
            plot_pose(ax, w["time"], w["p"][:, FORCED_JOINT], w["p"][:, CONTROLLED_JOINT], d["t_shift"], legend=False)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=3 if key == "shift" else 2, integer=True))
        axes[0].set_xlabel("t (s)", loc="right")
        panel(axes[0], letter, arch)
        if c == 0:
            axes[0].set_ylabel("commanded angle p (deg)")
            legend_items = axes[0].get_legend_handles_labels()
        parts.append(f"({letter}) {arch}: {run.logs[pose_kind]}{status_note(d['attrs'])}")
    err_text = []
    for k, kind in enumerate(SCENARIOS):
        ax = fig.add_subplot(gs[1, k * ncol : (k + 1) * ncol])
        letter = next(letters)
        curves, t_shift, dt = [], None, 0.01
        for arch in architecture_order(per_kind[kind]):
            run = per_kind[kind][arch]
            d = error_data(run, kind)
            t_shift, dt = d["t_shift"], float(d["attrs"].get("dt", 0.01))
            label = f"{arch}: last {FINAL_WINDOW:g} s {d['final']:.1f}°, recovery {_recovery_text(d['recovery'])}"
            curves.append((label, d["time"], d["error"], ARCH_COLOURS.get(arch, "0.3")))
            err_text.append(f"{kind} {arch} {d['final']:.2f} deg (recovery below {d['threshold']:g} deg: "
                            f"{_recovery_text(d['recovery'])}){status_note(d['attrs'])}")
        if curves:
            plot_error(ax, curves, t_shift, dt)
        else:
            ax.text(0.5, 0.5, f"no {kind}.h5 logs", ha="center", va="center", transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
        panel(ax, letter, f"pose error, {kind} scenario")
    if legend_items:
        fig.legend(*legend_items, loc="outside upper center", ncol=4, frameon=False, fontsize=7)
    first = next(iter(per_kind[pose_kind].values()))
    a = first.attrs(pose_kind)
    delta = float(a.get("delta", float("nan")))
    cut_runs = list(per_kind["sensory-cut"].values())
    cut_legs = np.atleast_1d(cut_runs[0].attrs("sensory-cut").get("cut_legs", [6])) if cut_runs else [6]
    cut = ", ".join(f"{int(v)}" for v in cut_legs)
    return set_caption(fig, (
        f"Fig. 8. Synchronisation with frozen weights. On top, the pose evolution in the {pose_kind} scenario of "
        + "; ".join(parts) + f": the commanded angle of the forced front-left {names[FORCED_JOINT]} (black; legs 1 "
        f"and 2 replay the architecture's own undisturbed reference p^ref, shifted by Delta = {delta:g} s from "
        f"t_shift = {float(a['t_shift']):g} s, red) and of the controlled hind-left {names[CONTROLLED_JOINT]} "
        f"(green), which a re-synchronised controller brings back onto the black line (legs 1 and 3 are in the "
        f"same tripod group). Each panel shows {BEFORE:g} s before to {AFTER:g} s after t_shift and, right of the "
        f"dashed axis, the last {END:g} s of the run. (d) and (e): the pose error e(t) for the phase-shift and sensory-cut (the sensors of "
        f"leg {cut} read 0 from t_shift) scenarios, the RMS over the coxa and femur joints of legs 3-6 of "
        f"p - p^ref(t - Delta [t >= t_shift]) in degrees: thin, per step; thick, its RMS over the preceding "
        f"{SMOOTH:g} s (one cycle). Mean over the last {FINAL_WINDOW:g} s and recovery time (the first time after "
        f"t_shift from which the error's RMS over one gait period stays below the threshold to the end of the run, "
        f"with a period of record left): " + "; ".join(err_text) + "."
    ))
