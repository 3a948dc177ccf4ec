"""Fig. 11 (beyond the paper, issue 13): the controllers on every robustness scenario, mean and 95 % CI over seeds.

Drawn from a robustness table: the sweep table of ``research/robustness-study/sweep.yaml`` (``results.csv``) or its
reduction committed as ``research/robustness-study/robustness-study.csv`` (:func:`reduce_table`). A controller is the
architecture with its network (``proposed + issue-12 network`` for the recommended one). Panels: (a) speed
retained (net speed / the undisturbed run's; a fallen run counts 0), (b) falls (fraction of seeds whose robot
flipped, with a 95 % Wilson interval), (c) gait phase error over all legs, (d) the motor CPGs' phase coherence
over the last 30 s. Bars: the mean over seeds; whiskers: the 95 % percentile-bootstrap CI of the mean
(``analysis.statistics.bootstrap_ci``).

    python -m cpgctl.figures.fig11_robustness research/robustness-study/robustness-study.csv research/robustness-study/figures   # fig11.png + fig11.txt
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from cpgctl.analysis.statistics import bootstrap_ci
from cpgctl.config import architecture_order
from cpgctl.figures.common import new_figure, panel, save, set_caption, styled
from cpgctl.store.log import LogError
from cpgctl.store.runfolder import FolderLock

KEEP = ["point", "seed", "architecture", "network", "scenario", "scenario_kind", "status",
        "robustness_net_speed", "robustness_reference_net_speed", "robustness_progress_speed", "robustness_speed_retained",
        "robustness_straightness", "robustness_heading_drift", "robustness_torso_height",
        "robustness_reference_torso_height", "robustness_min_torso_height", "robustness_collapsed",
        "robustness_fell", "robustness_fall_time", "robustness_gait_phase_error",
        "robustness_gait_phase_error_all_legs", "robustness_steps_cleanly", "robustness_coherence",
        "robustness_coherence_min", "robustness_reference_coherence"]
PANELS = [("speed", "speed retained (fraction of undisturbed)"), ("fell", "fell (fraction of seeds)"),
          ("robustness_gait_phase_error_all_legs", "gait phase error, all legs (deg)"),
          ("robustness_coherence", "motor CPG phase coherence")]


def controller(row) -> str:
    network = str(row.get("network", "paper"))
    return row["architecture"] if network in ("paper", "nan") else f"{row['architecture']} + issue-12 network"


def reduce_table(table: pd.DataFrame) -> pd.DataFrame:
    """The columns of a robustness sweep table that Fig. 11 and the robustness study use, with a ``controller`` column."""
    out = table[[c for c in KEEP if c in table]].copy()
    out.insert(4, "controller", [controller(r) for _, r in out.iterrows()])
    return out


def _bool(series: pd.Series) -> pd.Series:
    return series.map(lambda v: str(v).strip().lower() in ("true", "1", "1.0"))


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n."""
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, float(centre - half)), min(1.0, float(centre + half))


def stats(table: pd.DataFrame) -> pd.DataFrame:
    """Per scenario x controller: n, mean and 95 % CI of each panel's measure."""
    t = table.copy()
    if "controller" not in t:
        t.insert(0, "controller", [controller(r) for _, r in t.iterrows()])
    t["fell"] = _bool(t["robustness_fell"]) | (t["status"] == "diverged")
    t["speed"] = np.where(t["fell"], 0.0, t["robustness_speed_retained"].astype(float))
    rows = []
    for (scenario, ctrl), g in t.groupby(["scenario", "controller"], sort=False):
        row = {"scenario": scenario, "controller": ctrl, "n": len(g)}
        for key, _ in PANELS:
            if key == "fell":
                k = int(g["fell"].sum())
                row["fell"], (row["fell_lo"], row["fell_hi"]) = k / len(g), wilson(k, len(g))
                continue
            v = g[key].astype(float).to_numpy()
            row[key] = float(np.nanmean(v)) if np.isfinite(v).any() else float("nan")
            row[f"{key}_lo"], row[f"{key}_hi"] = bootstrap_ci(v)
        rows.append(row)
    return pd.DataFrame(rows)


def controllers_of(names) -> list[str]:
    plain = architecture_order([n for n in names if "+" not in n])
    return plain + sorted(n for n in names if "+" in n)


@styled
def figure_11(table: pd.DataFrame):
    s = stats(table)
    scenarios = list(dict.fromkeys(table["scenario"]))
    ctrls = controllers_of(set(s["controller"]))
    fig = new_figure(11.0, 9.0)
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    width = 0.8 / len(ctrls)
    x = np.arange(len(scenarios))
    colors = ["#b2182b", "#ef8a62", "#2166ac", "#1b7837"]
    for ax, (key, label), letter in zip(axes, PANELS, "abcd"):
        for i, ctrl in enumerate(ctrls):
            sub = s[s["controller"] == ctrl].set_index("scenario").reindex(scenarios)
            mean = sub[key].to_numpy(float)
            lo, hi = sub[f"{key}_lo"].to_numpy(float), sub[f"{key}_hi"].to_numpy(float)
            err = np.vstack([np.where(np.isfinite(lo), mean - lo, 0), np.where(np.isfinite(hi), hi - mean, 0)])
            ax.bar(x + (i - (len(ctrls) - 1) / 2) * width, mean, width, yerr=np.clip(err, 0, None), capsize=1.5,
                   color=colors[i % len(colors)], label=ctrl, error_kw={"lw": 0.7})
        if key == "speed":
            ax.axhline(1.0, color="0.4", lw=0.7, ls="--")
        if key == "robustness_coherence":  # it stays near the undisturbed ~0.995: zoom in
            low = np.nanmin(s[[key, f"{key}_lo"]].to_numpy(float)) if len(s) else 0.9
            ax.set_ylim(max(0.0, min(low, 0.99) - 0.005), 1.0)
        panel(ax, letter, label)
        ax.grid(axis="y", lw=0.3, alpha=0.5)
    axes[0].legend(ncol=len(ctrls), fontsize=7, loc="upper right")
    axes[-1].set_xticks(x, scenarios, rotation=35, ha="right")
    n = int(s["n"].max()) if len(s) else 0
    return set_caption(fig, (
        f"Fig. 11 (beyond the paper). Each controller (the paper's three architectures, and the proposed one "
        f"with the recommended network of issue 12) on each robustness scenario (60 s from the trained "
        f"state, frozen weights; docs: guide/robustness.md), over {n} seeds (the seed of the training and of the "
        "scenario's random parts). (a) Net speed over the last 30 s relative to the same controller's undisturbed "
        "run (a fallen run counts 0); (b) fraction of seeds whose robot flipped (95 % Wilson interval); (c) mean "
        "circular error of the legs' touch-down phases against the tripod pattern; (d) the motor CPGs' phase "
        "coherence (1 = every CPG keeps its trained phase relative to coxa(1)). Bars: means; whiskers: 95 % "
        "percentile-bootstrap CIs of the mean over seeds."))


def is_robustness_table(path) -> bool:
    """Whether the table file ``path`` (.csv / .parquet) holds robustness measures (Fig. 11), not a synchronisation study."""
    path = Path(path)
    cols = pd.read_parquet(path).columns if path.suffix == ".parquet" else pd.read_csv(path, nrows=0).columns
    return "robustness_speed_retained" in cols


def draw_table(table_file, fmt: str = "png") -> Path:
    """Fig. 11 from a robustness sweep table (or its reduced form, research/robustness-study/robustness-study.csv) into
    ``figures/`` beside it."""
    table_file = Path(table_file)
    table = pd.read_parquet(table_file) if table_file.suffix == ".parquet" else pd.read_csv(table_file)
    missing = [c for c in ("architecture", "scenario", "seed", "robustness_speed_retained") if c not in table]
    if missing:
        raise LogError(f"{table_file}: has no column '{missing[0]}' (figure 11 needs a robustness sweep table, "
                       "e.g. of research/robustness-study/sweep.yaml)")
    if "controller" not in table:
        table = reduce_table(table)
    out = table_file.parent / "figures"
    with FolderLock(out):
        return save(figure_11(table), out, "fig11", fmt)


def main(argv: list[str]) -> None:
    table = pd.read_csv(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else Path(argv[0]).parent / "figures"
    print(f"wrote {save(figure_11(table), out, 'fig11', 'png')}")


if __name__ == "__main__":
    main(sys.argv[1:])
