"""Fig. 12 (beyond the paper, issue 14): frequency adaptation.

(a) omega over a training for each given training log (its dashed line: the gait's tuned_period / T);
(b) omega over a period-change scenario and over its undisturbed reference (dashed: the reference's
omega / period_factor, what following the forced legs needs);
(c..) per scenario of the table, the final pose error (mean over seeds, 95 % bootstrap CI) of each
architecture with frequency adaptation off (omega frozen) and on (free); the follow ratio above each bar,
the error at 150 s as a tick.

Drawn from logs and a sweep table alone (nothing simulates), by ``cpgctl plot`` (cpgctl.cli.app):

    cpgctl plot SWEEP_DIR [--train RUN_DIR ...] [--scenario-log LOG]    # SWEEP_DIR/figures/fig12.png, fig12.csv
    cpgctl plot research/frequency/frequency-adaptation.csv [--train ...] [--scenario-log ...]   # the committed table

From a sweep folder (of research/frequency/sweep.yaml) the table is reduced from its results and logs
(:func:`sweep_table`, written as figures/fig12.csv); (a) and (b) default to the proposed seed-0 training
and its free period-change-faster20 log there.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from cpgctl.analysis.statistics import bootstrap_ci
from cpgctl.config import architecture_order
from cpgctl.figures.common import ARCH_COLOURS, new_figure, panel, save, set_caption, styled, table_path
from cpgctl.neuro.matsuoka import period
from cpgctl.store.log import LogError, decode_attrs, open_log, read_dataset
from cpgctl.store.runfolder import FolderLock, write_text
from cpgctl.store.table import RESULTS

ENABLED = "network.adaptation.enabled"
OMEGA = "scenario.omega"
"""The sweep's columns that say whether omega was free: the network's adaptation (on unless a column says
off) and the scenario's ``omega`` (free unless frozen: then the run is the one without adaptation)."""
ADAPTATION = "adaptation"
"""The figure table's column: omega free in the scenario (True) or fixed (False: frozen or no adaptation)."""
FORCED, CONTROLLED = 0, 2
"""coxa(1) (forced) and coxa(3) (under the controller): the joints whose periods tell whether the legs follow."""
FOLLOW_WINDOW = 40.0
"""Seconds at the end of a scenario over which the joints' periods are measured."""
MID = 150.0
"""The pose error is also read over the FINAL_WINDOW s before this time (the earlier scenarios' length)."""
FINAL_WINDOW = 20.0


def follow_ratio(log: Path) -> float:
    """Period of a controlled joint over the forced one's in the last FOLLOW_WINDOW s of a scenario log
    (1: the other legs walk at the forced legs' new period; the scenario's factor: they keep their own)."""
    with open_log(log) as f:
        p = read_dataset(f, "control/p").astype(float)
        dt = float(f.attrs.get("dt", 0.01))
    tail = p[-int(round(FOLLOW_WINDOW / dt)):]
    return period(tail[:, CONTROLLED], dt) / period(tail[:, FORCED], dt)


def error_at(log: Path, t: float = MID) -> float:
    """Mean pose error (deg) of a scenario log over the FINAL_WINDOW s before ``t`` (NaN if shorter)."""
    with open_log(log) as f:
        err = read_dataset(f, "evaluation/error").astype(float)
        dt = float(f.attrs.get("dt", 0.01))
    k = int(round(t / dt))
    return float(np.mean(err[k - int(round(FINAL_WINDOW / dt)):k])) if len(err) >= k else float("nan")


def error_after(log: Path, t: float = MID) -> float:
    """Mean pose error (deg) of a scenario log from ``t`` to its end (NaN if shorter): low only when the
    other legs hold the reference's phase to the forced ones, about 20 deg when their phase drifts round."""
    with open_log(log) as f:
        err = read_dataset(f, "evaluation/error").astype(float)
        dt = float(f.attrs.get("dt", 0.01))
    k = int(round(t / dt))
    return float(np.mean(err[k:])) if len(err) > k else float("nan")


def omega_final(log: Path) -> float:
    """The final omega of a scenario log (1 without adaptation)."""
    with open_log(log) as f:
        text = f.attrs.get("adaptation")
    return 1.0 if text is None else float(json.loads(text)["omega_final"])


def add_follow(table: pd.DataFrame, root: Path) -> pd.DataFrame:
    """The table with ``follow_ratio``, ``error_150``, ``error_after_150`` and ``omega_final`` of each row's
    scenario log (``run``/``scenario_log``.h5 under root; NaN where the run did not complete)."""
    logs = [root / r.run / f"{r.scenario_log}.h5" if r.status == "complete" else None for r in table.itertuples()]
    nan = float("nan")
    return table.assign(follow_ratio=[follow_ratio(p) if p else nan for p in logs],
                        error_150=[error_at(p) if p else nan for p in logs],
                        error_after_150=[error_after(p) if p else nan for p in logs],
                        omega_final=[omega_final(p) if p else nan for p in logs])


def adaptation_on(table: pd.DataFrame) -> pd.Series:
    """Whether omega was free in each row (ADAPTATION, or from the sweep's ENABLED and OMEGA columns)."""
    if ADAPTATION in table:
        return table[ADAPTATION].astype(str).str.lower().isin(["true", "1"])
    on = (table[ENABLED].astype(str).str.lower().isin(["true", "1"]) if ENABLED in table
          else pd.Series(True, index=table.index))
    return on & (table[OMEGA] != "frozen") if OMEGA in table else on


def read_omega(path: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """(time, omega, attributes) of a log with frequency adaptation."""
    with open_log(path) as f:
        omega = read_dataset(f, "adaptation/omega").astype(float)
        attrs = decode_attrs(f.attrs)
    dt = float(attrs.get("dt", 0.01))
    return np.arange(len(omega)) * dt, omega, attrs


def _mean(values: np.ndarray) -> float:
    return float(np.nanmean(values)) if np.isfinite(values).any() else float("nan")


def error_stats(table: pd.DataFrame) -> pd.DataFrame:
    """Mean final error, its 95 % CI, the error at 150 s, the follow ratio, the recovered fraction and the
    seed count per scenario x architecture x adaptation."""
    rows = []
    table = table.assign(**{ADAPTATION: adaptation_on(table)})
    for (scen, arch, on), g in table.groupby(["scenario", "architecture", ADAPTATION]):
        e = g["final_error"].to_numpy(float)
        lo, hi = bootstrap_ci(e)
        rec = g["recovery_time"].to_numpy(float)
        col = lambda c: g[c].to_numpy(float) if c in g else np.full(len(g), np.nan)  # noqa: E731
        rows.append({"scenario": scen, "architecture": arch, "adaptation": bool(on), "n": int(np.isfinite(e).sum()),
                     "final_error": _mean(e), "ci_lo": lo, "ci_hi": hi, "error_150": _mean(col("error_150")),
                     "error_after_150": _mean(col("error_after_150")),
                     "follow_ratio": _mean(col("follow_ratio")), "omega_final": _mean(col("omega_final")),
                     "recovered": float(np.isfinite(rec).mean()), "recovery_time": _mean(rec)})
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
    ax.legend(fontsize=7, loc="center right")
    return notes


def plot_omega_scenario(ax, log: Path) -> str:
    t, omega, attrs = read_omega(log)
    _, omega_ref, _ = read_omega(Path(log).parent / "reference.h5")
    sc = json.loads(attrs["scenario"])
    factor, t_shift = sc.get("period_factor", 1.0), sc["t_shift"]
    ax.plot(t, omega_ref[:len(t)], color="0.5", lw=1.0, label="reference")
    ax.plot(t, omega, color="tab:red", lw=1.0, label=f"period x {factor:g}")
    k = int(round(t_shift / (t[1] - t[0])))
    ax.axhline(omega_ref[k] / factor, color="tab:red", ls="--", lw=0.7)
    ax.axvline(t_shift, color="tab:red", lw=0.5)
    ax.set_xlabel("scenario time (s)")
    ax.set_ylabel("omega")
    ax.legend(fontsize=7, loc="center right")
    return (f"{sc['name']} of {attrs.get('architecture')} seed {attrs.get('seed')}: omega {omega_ref[k]:.4f} at "
            f"t_shift, {omega[-1]:.4f} at the end (following needs {omega_ref[k] / factor:.4f})")


def plot_error_scenario(ax, log: Path) -> str:
    """The pose error over the scenario (mean over a gait cycle) of ``log`` and of its run with omega frozen
    (the log of the same name with ``omegafree`` -> ``omegafrozen`` beside it, if there)."""
    log = Path(log)
    twin = log.with_name(log.name.replace("omegafree", "omegafrozen"))
    notes = []
    for path, colour, label in ((twin, "0.5", "omega frozen"), (log, "tab:red", "omega free")):
        if path == log or path.is_file():
            with open_log(path) as f:
                err = read_dataset(f, "evaluation/error").astype(float)
                dt, sc = float(f.attrs.get("dt", 0.01)), json.loads(f.attrs["scenario"])
            k = max(1, int(round(2.23 * sc.get("period_factor", 1.0) / dt)))
            smooth = np.convolve(err, np.ones(k) / k, "same")
            ax.plot(np.arange(len(err)) * dt, smooth, color=colour, lw=0.9, label=label)
            notes.append(f"{label} {np.min(smooth[int(round(sc['t_shift'] / dt)) + k:-k]):.1f}")
    ax.axhline(5.0, color="k", ls=":", lw=0.6)
    ax.set_xlabel("scenario time (s)")
    ax.set_ylabel("pose error (deg)")
    ax.legend(fontsize=7, loc="best")
    return "its pose error after the shift, lowest cycle mean: " + ", ".join(notes) + " deg"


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
            if np.isfinite(r.error_150):
                ax.plot([x - 0.15, x + 0.15], [r.error_150] * 2, color="k", lw=1.2, ls=":")
            if np.isfinite(r.error_after_150):
                ax.plot(x, r.error_after_150, marker="D", ms=3, color="k", ls="none")
            low = r.final_error < 6  # a short bar: the ratio above its whisker
            y = (r.ci_hi if np.isfinite(r.ci_hi) else r.final_error) + 0.5 if low else 0.6
            ax.text(x, y, f"{r.follow_ratio:.3f}", ha="center", va="bottom", fontsize=6, rotation=90)
    ax.set_xticks(range(len(archs)), archs, fontsize=7)
    ax.set_ylabel("final pose error (deg)")
    ax.set_title(f"{scenario}: off (pale) / on", fontsize=8)


@styled
def figure_12(data: pd.DataFrame, trains: list[Path], scenario: Path | None):
    stats = error_stats(data)
    scenarios = sorted(dict.fromkeys(data["scenario"]), key=_factor_order)
    ncol = max(2, len(scenarios))
    omega_row = bool(trains) or scenario is not None
    fig = new_figure(3.2 * ncol, 5.6 if omega_row else 3.0)
    outer = fig.add_gridspec(2 if omega_row else 1, 1)
    top, bottom = outer[0].subgridspec(1, 4), outer[-1].subgridspec(1, ncol)
    letters = iter("abcdefgh")
    notes = []
    if trains:
        ax = fig.add_subplot(top[0, :2] if scenario is not None else top[0, :])
        notes += plot_omega_training(ax, [Path(t) / "train.h5" if Path(t).is_dir() else Path(t) for t in trains])
        panel(ax, next(letters), "omega while training")
    if scenario is not None:
        ax = fig.add_subplot(top[0, 2] if trains else top[0, :2])
        notes.append(plot_omega_scenario(ax, Path(scenario)))
        panel(ax, next(letters), "omega, period change")
        ax = fig.add_subplot(top[0, 3] if trains else top[0, 2:])
        notes.append(plot_error_scenario(ax, Path(scenario)))
        panel(ax, next(letters), "pose error")
    for k, scen in enumerate(scenarios):
        ax = fig.add_subplot(bottom[0, k])
        plot_errors(ax, stats, scen)
        panel(ax, next(letters))
    seeds = sorted(set(data["seed"])) if "seed" in data else []
    text = "; ".join(f"{r.scenario} {r.architecture} {'on' if r.adaptation else 'off'} {r.final_error:.1f} deg "
                     f"[{r.ci_lo:.1f}, {r.ci_hi:.1f}] (at 150 s {r.error_150:.1f}, after it {r.error_after_150:.1f}), "
                     f"follow ratio {r.follow_ratio:.3f}, "
                     f"recovered {r.recovered:.0%}" for r in stats.itertuples())
    return set_caption(fig, (
        "Fig. 12 (beyond the paper): frequency adaptation. "
        + ("Top: omega (dy/dt = omega f) over trainings of tripod gaits of several periods (dashed: "
           "tuned_period / T) and over a period-change scenario (dashed: what following the forced legs "
           "needs), with that scenario's pose error (cycle mean) beside the same run with omega frozen. "
           "Bottom: " if omega_row else "")
        + f"final pose error (mean over the last {FINAL_WINDOW:g} s, bars: mean over seeds {seeds}, whiskers: 95 % "
        f"bootstrap CI; dotted tick: the same over the {FINAL_WINDOW:g} s before {MID:g} s; diamond: the mean error "
        f"from {MID:g} s to the end; in each bar the "
        f"follow ratio, the period of coxa(3) over that of the forced coxa(1) in the last {FOLLOW_WINDOW:g} s: 1 when "
        f"the other legs walk at the forced legs' new period) with omega fixed (pale: frozen at its trained value, "
        f"= no adaptation) and free. {' '.join(n + '.' for n in notes)} {text}."
    )), stats


def _factor_order(name: str) -> tuple[int, str]:
    """Scenarios in the order slower 20 %, slower 10 %, faster 10 %, faster 20 % (then any other)."""
    order = ["period-change-slower20", "period-change", "period-change-faster10", "period-change-faster20"]
    return (order.index(name) if name in order else len(order), name)


TABLE_COLUMNS = ["scenario", "architecture", ADAPTATION, "seed", "status", "final_error", "error_150", "error_after_150",
                 "recovery_time", "peak_error", "pre_shift_error", "follow_ratio", "omega_final", "net_speed"]
NEEDS = ("scenario", "architecture", "seed", "status", "final_error", "recovery_time")


def is_frequency_table(path) -> bool:
    """Whether the table file ``path`` (.csv / .parquet) is a frequency study (Fig. 12): the figure's own
    table (a follow_ratio column) or a sweep table of period-change scenarios only."""
    table = _read(Path(path))
    kinds = set(table["scenario_kind"]) if "scenario_kind" in table else set()
    return "follow_ratio" in table or kinds == {"period-change"}


def _read(path: Path) -> pd.DataFrame:
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def sweep_table(sweep: Path) -> pd.DataFrame:
    """The figure's table from a sweep folder: its results rows with the follow ratio, the error at 150 s
    and the final omega of each scenario log, and the ADAPTATION column."""
    raw = _read(Path(sweep) / f"{RESULTS}.parquet")
    table = add_follow(raw, Path(sweep)).assign(**{ADAPTATION: adaptation_on(raw)})
    return table[[c for c in TABLE_COLUMNS if c in table]]


def _found(sweep: Path, table: pd.DataFrame) -> tuple[list[Path], Path | None]:
    """The default logs of (a) and (b) in a sweep folder: the proposed seed-0 training and its period-change
    log with omega free of the largest speed-up (none where absent)."""
    rows = table[(table["architecture"] == "proposed") & (table["seed"] == table["seed"].min())
                 & adaptation_on(table) & (table["status"] == "complete")]
    if rows.empty:
        return [], None
    row = sorted(rows.itertuples(), key=lambda r: _factor_order(r.scenario))[-1]
    log = sweep / row.run / f"{row.scenario_log}.h5"
    train = sweep / row.run / "train.h5"
    return ([train] if train.is_file() else []), (log if log.is_file() else None)


def draw_table(path, fmt: str = "png", trains: list[Path] = (), scenario: Path | None = None) -> Path:
    """Fig. 12 from a frequency sweep folder (or its results.parquet), or from the figure's table
    (research/frequency/frequency-adaptation.csv), into ``figures/`` beside the table; from a sweep, the figure's
    table goes there too (fig12.csv). LogError naming the file for a table the figure cannot use."""
    table_file = table_path(path)
    if table_file is None:
        raise LogError(f"{path}: not a sweep folder (no results.parquet) nor a .csv / .parquet table")
    raw = _read(table_file)
    missing = [c for c in NEEDS if c not in raw]
    if missing:
        raise LogError(f"{table_file}: has no column '{missing[0]}' (figure 12 needs a frequency study table, "
                       "e.g. of research/frequency/sweep.yaml)")
    out = table_file.parent / "figures"
    reduced = None
    if "follow_ratio" not in raw:  # a sweep's own table: the follow ratios etc. come from its logs
        table = reduced = sweep_table(table_file.parent)
        found_trains, found_log = _found(table_file.parent, raw)
        trains, scenario = list(trains) or found_trains, scenario or found_log
    else:
        table = raw
    fig, _ = figure_12(table, list(trains), scenario)
    with FolderLock(out):
        if reduced is not None:
            write_text(out / "fig12.csv", reduced.to_csv(index=False))
        return save(fig, out, "fig12", fmt)
