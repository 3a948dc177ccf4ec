"""Fig. 12 (beyond the paper, issue 14): frequency adaptation.

(a) omega over a training for each given training log (its dashed line: the gait's tuned_period / T);
(b) omega over a period-change scenario and over its undisturbed reference (dashed: the reference's
omega / period_factor, what following the forced legs needs);
(c..) per scenario of the sweep table, the final pose error (mean over seeds, 95 % bootstrap CI) of each
architecture with frequency adaptation off and on; the follow ratio above each bar.

Drawn from logs and a sweep table alone (nothing simulates):

    python -m cpgctl.figures.fig12_frequency_adaptation --sweep SWEEP_DIR --write-table results/frequency-adaptation.csv \\
        --train RUN_DIR [--train RUN_DIR ...] --scenario RUN_DIR/period-change.h5 --out DIR
    (or --table results/frequency-adaptation.csv in place of --sweep, to redraw (c..) from the committed table)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from cpgctl.config import architecture_order
from cpgctl.figures.common import ARCH_COLOURS, new_figure, panel, save, set_caption, styled
from cpgctl.log import open_log, read_dataset
from cpgctl.matsuoka import period
from cpgctl.sweep_report import bootstrap_ci

ENABLED = "network.adaptation.enabled"
FORCED, CONTROLLED = 0, 2
"""coxa(1) (forced) and coxa(3) (under the controller): the joints whose periods tell whether the legs follow."""
FOLLOW_WINDOW = 40.0
"""Seconds at the end of a scenario over which the joints' periods are measured."""


def follow_ratio(log: Path) -> float:
    """Period of a controlled joint over the forced one's in the last FOLLOW_WINDOW s of a scenario log
    (1: the other legs walk at the forced legs' new period; the scenario's factor: they keep their own)."""
    with open_log(log) as f:
        p = read_dataset(f, "control/p").astype(float)
        dt = float(f.attrs.get("dt", 0.01))
    tail = p[-int(round(FOLLOW_WINDOW / dt)):]
    return period(tail[:, CONTROLLED], dt) / period(tail[:, FORCED], dt)


def add_follow(table: pd.DataFrame, root: Path) -> pd.DataFrame:
    """The table with ``follow_ratio`` of each row's scenario log (``run``/``scenario_log``.h5 under root)."""
    ratios = [follow_ratio(root / r.run / f"{r.scenario_log}.h5") if r.status == "complete" else float("nan")
              for r in table.itertuples()]
    return table.assign(follow_ratio=ratios)


def read_omega(path: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """(time, omega, attributes) of a log with frequency adaptation."""
    with open_log(path) as f:
        omega = read_dataset(f, "adaptation/omega").astype(float)
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    dt = float(attrs.get("dt", 0.01))
    return np.arange(len(omega)) * dt, omega, attrs


def error_stats(table: pd.DataFrame) -> pd.DataFrame:
    """Mean final error, its 95 % CI, the recovered fraction and the seed count per scenario x architecture x
    adaptation."""
    rows = []
    for (scen, arch, on), g in table.groupby(["scenario", "architecture", ENABLED]):
        e = g["final_error"].to_numpy(float)
        lo, hi = bootstrap_ci(e)
        rec = g["recovery_time"].to_numpy(float)
        f = g["follow_ratio"].to_numpy(float) if "follow_ratio" in g else np.full(len(g), np.nan)
        rows.append({"scenario": scen, "architecture": arch, "adaptation": bool(on), "n": int(np.isfinite(e).sum()),
                     "final_error": float(np.nanmean(e)), "ci_lo": lo, "ci_hi": hi,
                     "follow_ratio": float(np.nanmean(f)) if np.isfinite(f).any() else float("nan"),
                     "recovered": float(np.isfinite(rec).mean()),
                     "recovery_time": float(np.nanmean(rec)) if np.isfinite(rec).any() else float("nan")})
    return pd.DataFrame(rows)


def plot_omega_training(ax, logs: list[Path]) -> list[str]:
    notes = []
    for path in logs:
        t, omega, attrs = read_omega(path)
        run = json.loads(attrs["config"])
        period, ad = run["gait"]["period"], run["network"]["adaptation"]
        line, = ax.plot(t, omega, lw=1.0, label=f"T = {period:g} s")
        ax.axhline(ad["tuned_period"] / period, color=line.get_color(), ls="--", lw=0.7)
        info = json.loads(attrs["adaptation"])
        notes.append(f"T = {period:g} s: final omega {info['omega_final']:.4f}, motor CPG period "
                     f"{info['period_measured']:.4f} s")
    ax.set_xlabel("training time (s)")
    ax.set_ylabel("omega")
    ax.legend(fontsize=7, loc="best")
    return notes


def plot_omega_scenario(ax, log: Path) -> str:
    t, omega, attrs = read_omega(log)
    _, omega_ref, _ = read_omega(Path(log).parent / "reference.h5")
    sc = json.loads(attrs["scenario"])
    factor, t_shift = sc.get("period_factor", 1.0), sc["t_shift"]
    ax.plot(t, omega_ref[:len(t)], color="0.5", lw=1.0, label="undisturbed reference")
    ax.plot(t, omega, color="tab:red", lw=1.0, label=f"{sc['name']} (period x {factor:g})")
    k = int(round(t_shift / (t[1] - t[0])))
    ax.axhline(omega_ref[k] / factor, color="tab:red", ls="--", lw=0.7)
    ax.axvline(t_shift, color="tab:red", lw=0.5)
    ax.set_xlabel("scenario time (s)")
    ax.set_ylabel("omega")
    ax.legend(fontsize=7, loc="best")
    return (f"{sc['name']} of {attrs.get('architecture')} seed {attrs.get('seed')}: omega {omega_ref[k]:.4f} at "
            f"t_shift, {omega[-1]:.4f} at the end (following needs {omega_ref[k] / factor:.4f})")


def plot_errors(ax, stats: pd.DataFrame, scenario: str) -> None:
    s = stats[stats["scenario"] == scenario]
    archs = architecture_order(s["architecture"])
    for i, arch in enumerate(archs):
        for j, on in enumerate((False, True)):
            r = s[(s["architecture"] == arch) & (s["adaptation"] == on)]
            if r.empty:
                continue
            r = r.iloc[0]
            x = i + (j - 0.5) * 0.35
            err = [[max(r.final_error - r.ci_lo, 0)], [max(r.ci_hi - r.final_error, 0)]] if np.isfinite(r.ci_lo) else None
            ax.bar(x, r.final_error, 0.33, yerr=err, capsize=2, color=ARCH_COLOURS.get(arch, "0.5"),
                   alpha=1.0 if on else 0.35, edgecolor="k", lw=0.5)
            top = r.ci_hi if np.isfinite(r.ci_hi) else r.final_error
            ax.text(x, top + 0.8, f"{r.follow_ratio:.3f}", ha="center", va="bottom", fontsize=5, rotation=90)
    ax.set_xticks(range(len(archs)), archs, fontsize=7)
    ax.set_ylabel("final pose error (deg)")
    ax.set_title(f"{scenario}: off (pale) / on", fontsize=8)


@styled
def figure_12(data: pd.DataFrame, trains: list[Path], scenario: Path | None):
    stats = error_stats(data)
    scenarios = list(dict.fromkeys(data["scenario"]))
    ncol = max(2, len(scenarios))
    fig = new_figure(3.2 * ncol, 5.6)
    gs = fig.add_gridspec(2, ncol)
    letters = iter("abcdefgh")
    ax = fig.add_subplot(gs[0, : ncol // 2])
    notes = plot_omega_training(ax, [Path(t) / "train.h5" if Path(t).is_dir() else Path(t) for t in trains])
    panel(ax, next(letters), "omega while training")
    if scenario is not None:
        ax = fig.add_subplot(gs[0, ncol // 2:])
        notes.append(plot_omega_scenario(ax, Path(scenario)))
        panel(ax, next(letters), "omega in a period change")
    for k, scen in enumerate(scenarios):
        ax = fig.add_subplot(gs[1, k])
        plot_errors(ax, stats, scen)
        panel(ax, next(letters))
    seeds = sorted(set(data["seed"])) if "seed" in data else []
    text = "; ".join(f"{r.scenario} {r.architecture} {'on' if r.adaptation else 'off'} {r.final_error:.1f} deg "
                     f"[{r.ci_lo:.1f}, {r.ci_hi:.1f}], follow ratio {r.follow_ratio:.3f}, recovered {r.recovered:.0%}"
                     for r in stats.itertuples())
    return set_caption(fig, (
        "Fig. 12 (beyond the paper): frequency adaptation. Top: omega (dy/dt = omega f) over trainings of tripod "
        "gaits of several periods (dashed: tuned_period / T) and over a period-change scenario (dashed: what "
        "following the forced legs needs). Bottom: final pose error (mean over the last 20 s, bars: mean over "
        f"seeds {seeds}, whiskers: 95 % bootstrap CI; above each bar the follow ratio, the period of coxa(3) "
        f"over that of the forced coxa(1) in the last {FOLLOW_WINDOW:g} s: 1 when the other legs walk at the forced "
        f"legs' new period) without (pale) and with adaptation. {' '.join(n + '.' for n in notes)} {text}."
    )), stats


TABLE_COLUMNS = ["scenario", "architecture", ENABLED, "seed", "status", "final_error", "recovery_time", "peak_error",
                 "follow_ratio", "train_net_speed"]


def sweep_table(sweep: Path) -> pd.DataFrame:
    """The figure's table from a sweep folder: its results.csv rows with the follow ratio of each scenario log."""
    table = add_follow(pd.read_csv(Path(sweep) / "results.csv"), Path(sweep))
    return table[[c for c in TABLE_COLUMNS if c in table]]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description="Draw Fig. 12 (frequency adaptation) from logs and a sweep table.")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--sweep", type=Path, help="the frequency sweep's folder (cpgctl sweep run frequency)")
    src.add_argument("--table", type=Path, help="a table written by --write-table (results/frequency-adaptation.csv)")
    ap.add_argument("--write-table", type=Path, help="with --sweep: where to write the figure's table (CSV)")
    ap.add_argument("--train", type=Path, action="append", default=[], help="a training run folder (repeat)")
    ap.add_argument("--scenario", type=Path, help="a period-change log with adaptation")
    ap.add_argument("--out", type=Path, required=True, help="folder for fig12.<fmt> and its caption")
    ap.add_argument("--format", default="png", choices=("png", "pdf", "svg"))
    args = ap.parse_args(argv)
    table = sweep_table(args.sweep) if args.sweep else pd.read_csv(args.table)
    if args.write_table:
        table.to_csv(args.write_table, index=False)
        print(f"wrote {args.write_table}")
    fig, stats = figure_12(table, args.train, args.scenario)
    print(f"wrote {save(fig, args.out, 'fig12', args.format)}")
    print(stats.round(3).to_string(index=False))


if __name__ == "__main__":
    main()
