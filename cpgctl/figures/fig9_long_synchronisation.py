"""Fig. 9 (beyond the paper): the synchronisation scenarios over 600 s.

The paper's protocol (Fig. 8, 150 s) is too short for the re-synchronisation seen on the MuJoCo
hexapod. This figure draws the pose error of the shipped long scenarios of the three tripod
architectures: (a, b) phase shift and sensory cut with the front legs lagging by T/4
(``phase-shift-long.h5``, ``sensory-cut-long.h5``), (c, d) with the front legs leading by T/4
(``phase-shift-lead.h5``, ``sensory-cut-lead.h5``). Same curves as Fig. 8d-e (``plot_error``).
"""

from __future__ import annotations

from pathlib import Path

from cpgctl.analysis import metrics
from cpgctl.config import architecture_order
from cpgctl.figures.common import ARCH_COLOURS, as_runs, check_panel_log, new_figure, panel, read, set_caption, styled
from cpgctl.figures.fig8_synchronisation import FINAL_WINDOW, plot_error
from cpgctl.store.log import LogError

LONG_LOGS = ("phase-shift-long", "sensory-cut-long", "phase-shift-lead", "sensory-cut-lead")


def long_logs(dirs) -> dict[str, dict[str, Path]]:
    """scenario name -> architecture -> log path, for the long scenario logs among the run folders;
    LogError for a log that is not a tripod run or not made from its folder's train.h5."""
    found: dict[str, dict[str, Path]] = {name: {} for name in LONG_LOGS}
    for run in as_runs(dirs):
        for name in LONG_LOGS:
            path = run.folder / f"{name}.h5"
            if path.is_file():
                arch = check_panel_log(run.folder, path, "9").get("architecture")
                found[name].setdefault(arch, path)
    return found


def available(dirs) -> bool:
    return any(long_logs(dirs).values())


@styled
def figure_9(dirs):
    found = long_logs(dirs)
    if not any(found.values()):
        raise LogError("figure 9 needs long scenario logs (phase-shift-long.h5, ..., run cpgctl reproduce)")
    fig = new_figure(7.4, 5.2)
    axes = fig.subplots(2, 2)
    parts = []
    for ax, letter, name in zip(axes.flat, "abcd", LONG_LOGS):
        curves, t_shift, delta = [], None, None
        for arch in architecture_order(found[name]):
            d = read(found[name][arch], ["time", "evaluation/error"])
            t, e, attrs = d["time"], d["evaluation/error"].astype(float), d["attrs"]
            t_shift, delta = float(attrs["t_shift"]), float(attrs["delta"])
            after = t >= t_shift
            final = metrics.mean_last(e[after], t[after], FINAL_WINDOW)
            curves.append((f"{arch}: last {FINAL_WINDOW:g} s {final:.1f}°", t, e, ARCH_COLOURS.get(arch, "0.3")))
            parts.append(f"{name} {arch}: {final:.2f} deg")
        if curves:
            plot_error(ax, curves, t_shift, 0.01)
            lead = "front legs lead by T/4" if "lead" in name else "front legs lag by T/4"
            panel(ax, letter, f"{name.split('-long')[0].split('-lead')[0]}, {lead} (Δ = {delta:.4g} s)")
        else:
            ax.set_axis_off()
            panel(ax, letter, f"no {name}.h5")
    return set_caption(fig, (
        "Fig. 9. Beyond the paper: pose error e(t) (RMS over legs 3-6 of p - p^ref(t - Delta), degrees) of "
        "the three tripod architectures over 600 s: (a) phase shift and (b) sensory cut with the front legs "
        "lagging by T/4 (the paper's protocol, continued), (c) phase shift and (d) sensory cut with the front "
        "legs leading by T/4 (Delta = 3T/4); red line: t_shift. Thin: raw error; thick: RMS over one gait cycle. "
        "Final errors (mean over the last 20 s): " + "; ".join(parts) + "."
    ))
