"""Fig. 10 (beyond the paper): the synchronisation study of issue 12, drawn from its sweep table alone.

The table (``results.parquet`` of ``cpgctl sweep run research/synchronisation-study/sweep.yaml``, or its CSV,
``research/synchronisation-study/synchronisation-study.csv``) holds one row per (motor-layer lambda1, lambda2 of eq. 10,
shift Delta, architecture, seed, scenario). One row of panels per shift: (a-d) over the (lambda1,
lambda2) grid, the rate at which the study's claims (``cpgctl.analysis.claims.STUDY``) hold over the seeds, and
all three with the proposed training within the paper's overlap bounds and walking; (e, f) the final
error per architecture in the phase shift and the sensory cut, mean over the seeds with its 95 % CI.
The paper's point (lambda1 = 0.5, lambda2 = 0.05) is outlined in red.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.patches import Rectangle
from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

from cpgctl.analysis import claims
from cpgctl.analysis.statistics import N_BOOT, claim_groups, metric_stats
from cpgctl.config import architecture_order, load
from cpgctl.figures.common import ARCH_COLOURS, new_figure, panel, save, set_caption, styled, table_path
from cpgctl.store.log import LogError
from cpgctl.store.runfolder import FolderLock

L1, L2, DELTA = "network.motor_coupling.lambda1", "network.motor_coupling.lambda2", "scenario.delta"
NEEDED = (L1, L2, DELTA, "architecture", "seed", "scenario_kind", "status", "final_error", "recovery_threshold")
TRAIN_OK = "train_ok"
ALL = ("all", "all three, proposed training in bounds and walking")
TITLES = {"a": "(a) self-sense\nfails the shift", "b": "(b) circ-sense\nrecovers the shift",
          "c": "(c) proposed lowest\nin shift and cut", "all": "all three, and\nproposed training ok"}


def read_table(path: Path) -> pd.DataFrame:
    """The sweep table; LogError naming the file when it is unreadable or lacks a column Fig. 10 needs."""
    path = Path(path)
    try:
        table = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    except (OSError, ValueError) as err:
        raise LogError(f"{path}: not a readable sweep table ({err})") from None
    missing = [c for c in NEEDED if c not in table]
    if missing:
        raise LogError(f"{path}: has no column '{missing[0]}' (figure 10 needs a sweep over {L1}, {L2} and {DELTA}, "
                       f"e.g. research/synchronisation-study/sweep.yaml)")
    return table


def _training_ok(table: pd.DataFrame) -> pd.Series:
    """Per row: its training within the paper's overlap bounds and walking (``claims.training_ok``)."""
    cols = ["overlap_sensory_min", "overlap_extensor_min", "overlap_flexor_min", "net_speed", "straightness",
            "tripod_spread", "tripod_antiphase"]
    if any(c not in table for c in cols):
        return pd.Series(np.nan, index=table.index)
    ok = table.apply(lambda r: claims.training_ok(*(r[c] for c in cols)), axis=1)
    return ok.where(table.get("train_status", "complete") == "complete", False).astype(float)


def study_groups(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (lambda1, lambda2, Delta, seed): the study's claims (a), (b), (c) and ``all``
    (1.0 / 0.0, NaN where a run a claim needs is missing or did not complete)."""
    keys = [L1, L2, DELTA, "seed"]
    groups = claim_groups(table, [L1, L2, DELTA, "architecture"]).set_index(keys)
    out = pd.DataFrame(index=groups.index)
    for key, _, parts in claims.STUDY:
        cols = groups[list(parts)].astype(float)
        out[key] = cols.min(axis=1).where(cols.notna().all(axis=1))
    proposed = table[table["architecture"] == "proposed"].assign(**{TRAIN_OK: _training_ok(table)})
    train = proposed.groupby(keys, dropna=False)[TRAIN_OK].first().reindex(out.index)
    study = out[[k for k, _, _ in claims.STUDY]]
    out[ALL[0]] = study.min(axis=1).where(study.notna().all(axis=1)) * train
    return out.reset_index()


def _ordered(values) -> list:
    return sorted(pd.unique(values))


def shift_label(delta: float, period: float) -> str:
    """'lag T/4' for Delta = T/4 (the front legs' replay runs Delta behind), 'lead T/4' for Delta = 3T/4."""
    frac = delta / period
    if frac <= 0.5:
        return f"front legs lag T/{1 / frac:.3g}" if frac > 0 else "no shift"
    return f"front legs lead T/{1 / (1 - frac):.3g}"


def _heatmap(ax, rates: pd.DataFrame, col: str, l1s, l2s, paper: tuple[float, float]):
    grid = np.full((len(l1s), len(l2s)), np.nan)
    text = np.full(grid.shape, "n/a", dtype=object)
    for (i, a), (j, b) in ((x, y) for x in enumerate(l1s) for y in enumerate(l2s)):
        cell = rates[(rates[L1] == a) & (rates[L2] == b)][col].dropna()
        if len(cell):
            grid[i, j] = cell.mean()
            text[i, j] = f"{int(cell.sum())}/{len(cell)}"
    im = ax.imshow(grid, origin="lower", vmin=0, vmax=1, cmap="viridis", aspect="auto")
    for (i, j), v in np.ndenumerate(grid):
        ax.text(j, i, text[i, j], ha="center", va="center", fontsize=6.5,
                color="white" if np.isfinite(v) and v < 0.5 else "black")
    if paper[0] in l1s and paper[1] in l2s:
        i, j = l1s.index(paper[0]), l2s.index(paper[1])
        ax.add_patch(_box(j, i))
    ax.set_xticks(range(len(l2s)), [f"{v:g}" for v in l2s])
    ax.set_yticks(range(len(l1s)), [f"{v:g}" for v in l1s])
    return im


def _box(x: float, y: float):
    return Rectangle((x - 0.48, y - 0.48), 0.96, 0.96, fill=False, ec="red", lw=1.6)


def _errors(ax, stats: pd.DataFrame, kind: str, l1s, l2s, paper, threshold: float) -> None:
    cells = [(a, b) for a in l1s for b in l2s]
    part = stats[stats["scenario_kind"] == kind]
    archs = architecture_order(part["architecture"])
    for k, arch in enumerate(archs):
        rows = part[part["architecture"] == arch].set_index([L1, L2])
        x = np.arange(len(cells)) + (k - (len(archs) - 1) / 2) * 0.22
        m = np.array([rows["mean"].get(c, np.nan) for c in cells], float)
        lo = np.array([rows["ci_lo"].get(c, np.nan) for c in cells], float)
        hi = np.array([rows["ci_hi"].get(c, np.nan) for c in cells], float)
        yerr = np.vstack([np.where(np.isfinite(lo), m - lo, 0), np.where(np.isfinite(hi), hi - m, 0)])
        ax.errorbar(x, m, yerr=np.clip(yerr, 0, None), fmt="o", ms=2.5, lw=0.9, capsize=1.5,
                    color=ARCH_COLOURS.get(arch, "0.3"), label=arch)
    ax.axhline(threshold, color="0.4", lw=0.8, ls=":")
    if paper in cells:
        p = cells.index(paper)
        ax.axvspan(p - 0.45, p + 0.45, color="red", alpha=0.12, lw=0)
    for s in range(1, len(l1s)):
        ax.axvline(s * len(l2s) - 0.5, color="0.8", lw=0.6)
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(FixedLocator([0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100]))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.set_xlim(-0.6, len(cells) - 0.4)
    ax.set_xticks(range(len(cells)), [f"{b:g}" for _, b in cells], fontsize=6.5)
    for s, a in enumerate(l1s):
        ax.text((s + 0.5) * len(l2s) - 0.5, 1.0, f"λ1 = {a:g}", transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=6.5)


@styled
def figure_10(table: pd.DataFrame, source: str = "the sweep table"):
    """Fig. 10 from a sweep table (a DataFrame with the columns ``NEEDED``)."""
    missing = [c for c in NEEDED if c not in table]
    if missing:
        raise LogError(f"{source}: has no column '{missing[0]}'")
    gait = str(table["gait"].iloc[0]) if "gait" in table and len(table) else "tripod"
    period = float(load("gait", gait).period)
    matsuoka = load("network", "paper").matsuoka
    paper = (float(matsuoka.lambda1), float(matsuoka.lambda2))
    groups = study_groups(table)
    stats = metric_stats(table, [L1, L2, DELTA], keys=("architecture", "scenario_kind"))
    l1s, l2s = [float(v) for v in _ordered(table[L1])], [float(v) for v in _ordered(table[L2])]
    deltas = [float(v) for v in _ordered(table[DELTA])]
    deltas.sort(key=lambda d: (d / period > 0.5, -d))  # lags, largest first, then leads
    thresholds = table.groupby("scenario_kind")["recovery_threshold"].first().to_dict()
    cols = [(k, text) for k, text, _ in claims.STUDY] + [ALL]
    fig = new_figure(13.0, 2.25 * len(deltas) + 0.6)
    grid = fig.add_gridspec(len(deltas), 7, width_ratios=[1, 1, 1, 1, 0.08, 2.1, 2.1])
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    im, handles = None, None
    for r, delta in enumerate(deltas):
        rates = groups[groups[DELTA] == delta]
        for c, (col, text) in enumerate(cols):
            ax = fig.add_subplot(grid[r, c])
            im = _heatmap(ax, rates, col, l1s, l2s, paper)
            if r == 0:
                ax.set_title(TITLES[col], fontsize=7.5)
            if r == len(deltas) - 1:
                ax.set_xlabel("motor λ2")
            if c == 0:
                ax.set_ylabel(f"{shift_label(delta, period)}\n(Δ = {delta:g} s)\nmotor λ1", fontsize=8)
            else:
                ax.set_yticklabels([])
            panel(ax, next(letters))
        for c, kind in ((5, claims.PS), (6, claims.SC)):
            ax = fig.add_subplot(grid[r, c])
            _errors(ax, stats[stats[DELTA] == delta], kind, l1s, l2s, paper, float(thresholds.get(kind, 5.0)))
            if r == 0:
                ax.set_title(f"final error, {kind}", fontsize=8, pad=12)
            if r == len(deltas) - 1:
                ax.set_xlabel("motor λ2 (grouped by motor λ1)")
            ax.set_ylabel("final error, deg")
            panel(ax, next(letters))
            handles = ax.get_legend_handles_labels()
    if handles:
        fig.legend(*handles, loc="outside lower center", ncol=3, frameon=False, fontsize=7.5)
    if im is not None:
        fig.colorbar(im, cax=fig.add_subplot(grid[:, 4]), label="rate over seeds")
    seeds = sorted(pd.unique(table["seed"]))
    n_trainings = table["run"].nunique() if "run" in table else "n/a"
    complete = int((table["status"] == "complete").sum())
    durations = ", ".join(f"{v:g}" for v in _ordered(table["scenario_duration"])) if "scenario_duration" in table else "n/a"
    t_shifts = ", ".join(f"{v:g}" for v in _ordered(table["t_shift"])) if "t_shift" in table else "n/a"
    n_groups = int(groups[ALL[0]].notna().sum())
    return set_caption(fig, (
        f"Fig. 10. Beyond the paper: when does the robustness claim of Fig. 8 hold? The synchronisation study "
        f"({source}): {gait} trainings (the paper's 400 s protocol) of the three architectures with the motor CPG "
        f"layer's coupling of eq. 10 set to lambda1 in {{{', '.join(f'{v:g}' for v in l1s)}}} x lambda2 in "
        f"{{{', '.join(f'{v:g}' for v in l2s)}}} (the sensory layer keeps the paper's), seeds "
        f"{', '.join(str(s) for s in seeds)} ({n_trainings} trainings), each run through the phase-shift and "
        f"sensory-cut scenarios ({durations} s, t_shift {t_shifts} s, the sensors of leg 6 cut) at each shift: one "
        f"row of panels per shift Delta of the front legs' replay (T = {period:g} s); {complete} of {len(table)} "
        f"scenario rows complete, {n_groups} complete (seed, grid point, shift) groups. (a-d) per grid point, the "
        f"fraction of seeds (k/n in the cell) for which (a) self-sense's final error (mean over the last 20 s) "
        f"is >= the recovery threshold ({thresholds.get(claims.PS, 5.0):g} deg) in the phase shift, (b) "
        f"circ-sense's is below it, (c) proposed's is strictly the lowest of the three in both the phase "
        f"shift and the sensory cut, and all three with the proposed training within the paper's overlap "
        f"bounds (minima over the last 50 s) and walking the tripod gait (>= 5 cm/s, straightness >= 0.8, tripod "
        f"groups within 30 deg and >= 150 deg apart; cpgctl.analysis.claims.training_ok). (e, f) final error per architecture, mean over the "
        f"seeds with its 95 % percentile-bootstrap confidence interval ({N_BOOT} resamples; no bar for one seed), "
        f"log scale; dotted: the threshold. Red: the paper's point (lambda1 = {paper[0]:g}, lambda2 = {paper[1]:g})."
    ))


def draw_table(path, fmt: str = "png") -> Path:
    """Fig. 10 from the sweep table ``path`` (or a sweep folder) into ``figures/`` beside it."""
    table_file = table_path(path)
    if table_file is None:
        raise LogError(f"{path}: not a sweep folder (no results.parquet) nor a .csv / .parquet sweep table")
    out = table_file.parent / "figures"
    fig = figure_10(read_table(table_file), source=str(table_file))
    with FolderLock(out):
        return save(fig, out, "fig10", fmt)
