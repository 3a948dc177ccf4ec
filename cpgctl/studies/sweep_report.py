"""``cpgctl sweep report DIR``: statistics over seeds and the paper's claims per cell of a sweep.

Reads ``DIR/results.parquet`` (and the axis names from ``DIR/sweep.yaml``) only; never simulates.
A cell is one combination of the chosen axes (``by``; default every axis that varies, except the
architecture and the seed). Per cell it gives the mean and the 95 % percentile-bootstrap confidence
interval over the cell's complete rows (its seeds, and the values of the axes not chosen) of the
final error per architecture and scenario, and the rate at which each claim of Fig. 8 holds.

The claims are ``cpgctl.analysis.claims``' (Sec. V-C, Fig. 8; the same as ``cpgctl reproduce``'s), judged on the
final error (mean over the last 20 s) of the three architectures within one group of points that differ
only in their architecture (same seed, same other axis values), with the scenarios' recovery threshold:

* self-sense fails the phase shift (final error >= threshold),
* circ-sense recovers it (< threshold),
* circ-sense fails the sensory cut (>= threshold),
* proposed ends with the strictly lowest final error, in the phase shift and in the sensory cut.

The claims are judged per pair of scenarios that belong together (a phase shift and the sensory cut of the
same shift and duration; column "scenarios"), so a sweep with several phase shifts gets a row per shift. A
group lacking a complete row for one of the architectures or scenarios counts for no claim; the report
lists, per pair, how many groups could not be judged and which rows they lack or find ambiguous.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from cpgctl.analysis.statistics import ALL, CLAIMS, N_BOOT, claim_groups, claim_rates, metric_stats
from cpgctl.config import architecture_order
from cpgctl.figures.common import ARCH_COLOURS, new_figure, save, set_caption, styled
from cpgctl.store.runfolder import write_text
from cpgctl.store.table import RESULTS
from cpgctl.studies.sweep import SweepError


def read_results(out: Path) -> tuple[pd.DataFrame, list[str], str]:
    """The results table of a sweep folder, its axis names (without 'seed') and the sweep's name."""
    out = Path(out)
    path = out / f"{RESULTS}.parquet"
    if not path.is_file():
        raise SweepError(f"{path}: no such table (run cpgctl sweep run SWEEP.yaml --out {out} first)")
    table = pd.read_parquet(path)
    try:
        spec = yaml.safe_load((out / "sweep.yaml").read_text()) or {}
    except (OSError, yaml.YAMLError):
        raise SweepError(f"{out / 'sweep.yaml'}: missing or unreadable (it names the sweep's axes)") from None
    return table, [a for a in spec.get("axes") or {} if a in table], str(spec.get("name") or out.name)


def _ci_text(r) -> str:
    return f"{_num(r['mean'])} [{_num(r['ci_lo'])}, {_num(r['ci_hi'])}] ({r['n']})"


#: Training summaries in the report (one value per training, not per scenario row).
TRAINING_METRICS = (("overlap_sensory_min", "sensory overlap min"), ("overlap_extensor_min", "extensor overlap min"),
                    ("overlap_flexor_min", "flexor overlap min"), ("net_speed", "net speed (m/s)"))


def _num(v) -> str:
    return "n/a" if v is None or (isinstance(v, float) and not np.isfinite(v)) else (
        f"{v:.4g}" if isinstance(v, float) else str(v))


def _md_table(header: list[str], rows: list[list]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(_num(v) for v in r) + " |" for r in rows)]


# --------------------------------------------------------------------------- figures
def _positions(values) -> tuple[np.ndarray, list[str]]:
    labels = sorted(set(values), key=lambda v: (isinstance(v, str), v))
    numeric = all(isinstance(v, (int, float, np.integer, np.floating)) for v in labels)
    return (np.asarray(labels, float) if numeric else np.arange(len(labels))), [_num(v) for v in labels]


@styled
def heatmap_figure(groups: pd.DataFrame, x: str, y: str, name: str):
    """One panel per claim: its rate over the (x, y) grid of axis values (other axes pooled)."""
    rates = claim_rates(groups, [x, y])
    cols = [(c, text) for c, text, _ in CLAIMS] + [ALL]
    xs = sorted(rates[x].unique(), key=lambda v: (isinstance(v, str), v))
    ys = sorted(rates[y].unique(), key=lambda v: (isinstance(v, str), v))
    fig = new_figure(2.6 * 3, 2.3 * 2)
    axs = fig.subplots(2, 3)
    for ax, (col, text) in zip(axs.flat, cols):
        grid = rates.groupby([y, x])[col].mean().unstack(x).reindex(index=ys, columns=xs)
        im = ax.imshow(grid.to_numpy(float), origin="lower", vmin=0, vmax=1, cmap="viridis", aspect="auto")
        for (i, j), v in np.ndenumerate(grid.to_numpy(float)):
            ax.text(j, i, "n/a" if not np.isfinite(v) else f"{v:.2f}", ha="center", va="center", fontsize=7,
                    color="white" if np.isfinite(v) and v < 0.5 else "black")
        ax.set_xticks(range(len(xs)), [_num(v) for v in xs])
        ax.set_yticks(range(len(ys)), [_num(v) for v in ys])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(text, fontsize=8)
    fig.colorbar(im, ax=axs, shrink=0.8, label="rate at which the claim holds")
    return set_caption(fig, (
        f"Sweep {name}: rate at which each claim of Fig. 8 holds over {y} x {x}. A rate is the fraction "
        f"of the groups of points (same seed and axis values, one point per architecture) in the cell "
        f"whose final pose errors (mean over the last 20 s) satisfy the claim with the scenarios' "
        f"recovery threshold; other axes are pooled; n/a: no group with all three architectures complete."))


@styled
def lines_figure(table: pd.DataFrame, x: str, name: str, metric: str):
    """Per scenario: ``metric`` over the values of ``x``, one line per architecture with its 95 % CI band
    (other axes pooled)."""
    stats = metric_stats(table, [x], metric)
    scenarios = list(dict.fromkeys(stats["scenario"]))
    fig = new_figure(3.2 * len(scenarios), 2.6)
    axs = np.atleast_1d(fig.subplots(1, len(scenarios), squeeze=False)[0])
    pos, labels = _positions(stats[x])
    lookup = dict(zip(sorted(set(stats[x]), key=lambda v: (isinstance(v, str), v)), pos))
    for ax, sc in zip(axs, scenarios):
        part = stats[stats["scenario"] == sc]
        for arch in architecture_order(part["architecture"]):
            line = part[part["architecture"] == arch].set_index(x)
            px = np.array([lookup[v] for v in line.index])
            order = np.argsort(px)
            colour = ARCH_COLOURS.get(arch)
            ax.plot(px[order], line["mean"].to_numpy()[order], "o-", color=colour, label=arch, ms=3)
            ax.fill_between(px[order], line["ci_lo"].to_numpy()[order], line["ci_hi"].to_numpy()[order],
                            color=colour, alpha=0.2, lw=0)
        ax.set_xticks(pos, labels)
        ax.set_xlabel(x)
        ax.set_ylabel(f"{metric.replace('_', ' ')} (deg)")
        ax.set_title(sc)
    axs[0].legend(frameon=False)
    return set_caption(fig, (
        f"Sweep {name}: {metric.replace('_', ' ')} (pose error, degrees, mean over the last 20 s) over {x}, "
        f"per scenario and architecture: mean over the complete points (seeds, and the other axes pooled) "
        f"with its 95 % percentile-bootstrap confidence interval ({N_BOOT} resamples; no band for one point)."))


# --------------------------------------------------------------------------- the report
def _claim_lines(groups: pd.DataFrame, rates: pd.DataFrame, by: list[str]) -> list[str]:
    """The claims table, and why the groups that could not be judged were not (never a silent n/a)."""
    if not len(groups):
        return ["No phase-shift or sensory-cut scenario in this sweep: no claim of Fig. 8 to judge."]
    head = by + ["scenarios"] + [text for _, text, _ in CLAIMS] + [ALL[1], "n"]
    lines = _md_table(head, [[r[a] for a in by] + [r["scenarios"]] + [r[c] for c, _, _ in CLAIMS]
                             + [r[ALL[0]], r[f"{ALL[0]}_n"]] for _, r in rates.iterrows()])
    unjudged = groups[groups["why"].notna()]
    if len(unjudged):
        lines += ["", "Groups with a claim that could not be judged (n/a above), and why:", ""]
        counts = unjudged.groupby(["scenarios", "why"], sort=True).size()
        lines += _md_table(["scenarios", "why", "groups"],
                           [[scen, why, int(n)] for (scen, why), n in counts.items()])
    return lines


def write_report(out: Path, by: list[str] | None = None, fmt: str = "png") -> Path:
    """Write ``DIR/report.md`` and its figures (``DIR/figures/sweep-*.{fmt}``); returns the report's path."""
    out = Path(out)
    table, axes, name = read_results(out)
    if by is None:
        by = [a for a in axes if a != "architecture" and table[a].nunique(dropna=False) > 1]
    for a in by:
        if a not in axes or a == "architecture":
            allowed = ", ".join(x for x in axes if x != "architecture") or "none"
            raise SweepError(f"--by {a}: not an axis of this sweep other than architecture (axes: {allowed})")
    groups = claim_groups(table, axes)
    rates = claim_rates(groups, [*by, "scenarios"]) if len(groups) else pd.DataFrame()
    stats = metric_stats(table, by)
    status = table.drop_duplicates("point")["status"].value_counts()
    lines = [f"# Sweep report: {name}", "",
             f"{table['point'].nunique()} points ({', '.join(f'{n} {s}' for s, n in status.items())}), "
             f"{len(table)} rows in `{RESULTS}.parquet`. Cells by: {', '.join(by) or '(one cell)'}; other axes "
             f"and seeds pooled.", "",
             "## The claims of Fig. 8, rate over the groups of a cell", "",
             "A group: the points of one seed and axis values, one per architecture, in one pair of scenarios "
             "(a phase shift and the sensory cut of the same shift and duration); n: groups with every row a "
             "claim needs complete.", ""]
    lines += _claim_lines(groups, rates, by)
    lines += ["", "## Final pose error (degrees, last 20 s): mean [95 % bootstrap CI] (n)", ""]
    if len(stats):
        archs = architecture_order(stats["architecture"])
        body = []
        for key, cell in stats.groupby(by + ["scenario"], sort=True, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            by_arch = {r["architecture"]: r for _, r in cell.iterrows()}
            body.append([*key, *(_ci_text(by_arch[a]) if a in by_arch else "n/a" for a in archs)])
        lines += _md_table(by + ["scenario", *archs], body)
        lines += ["", "## Recovered: complete points with a recovery time / complete points (mean recovery time, s)", ""]
        body = []
        ok = table[table["status"] == "complete"]
        for key, cell in ok.groupby(by + ["scenario"], sort=True, dropna=False):
            row = list(key if isinstance(key, tuple) else (key,))
            for a in archs:
                rec = cell.loc[cell["architecture"] == a, "recovery_time"].to_numpy(float)
                done = rec[np.isfinite(rec)]
                row.append(f"{len(done)}/{len(rec)}" + (f" ({done.mean():.4g})" if len(done) else "") if len(rec)
                           else "n/a")
            body.append(row)
        lines += _md_table(by + ["scenario", *archs], body)
    trainings = table.drop_duplicates("run")
    present = [(m, text) for m, text in TRAINING_METRICS if m in trainings]
    if present:
        tby = [a for a in by if not a.startswith("scenario.")]  # a training does not depend on its scenarios
        lines += ["", "## Trainings: mean [95 % bootstrap CI] (n) over the trainings of a cell", ""]
        stats_by = {m: metric_stats(trainings, tby, m, keys=("architecture",), status="train_status")
                    for m, _ in present}
        first = stats_by[present[0][0]]
        body = [[first.iloc[i][a] for a in tby + ["architecture"]] + [_ci_text(stats_by[m].iloc[i]) for m, _ in present]
                for i in range(len(first))]
        lines += _md_table(tby + ["architecture", *(text for _, text in present)], body)
    bad = table[table["status"] != "complete"].drop_duplicates(["point", "status", "reason"])
    if len(bad):
        lines += ["", "## Points that did not complete", ""]
        lines += _md_table(["point", "run", "status", "reason"],
                           [[r["point"], r["run"], r["status"], r["reason"]] for _, r in bad.iterrows()])
    figures = []
    if len(by) >= 2 and len(rates):
        figures.append(save(heatmap_figure(groups, by[0], by[1], name), out / "figures", "sweep-heatmap", fmt))
    if len(by) >= 1 and len(stats):
        figures.append(save(lines_figure(table, by[0], name, "final_error"), out / "figures", "sweep-lines", fmt))
    from cpgctl.figures import fig10_synchronisation_study as fig10

    if all(c in table for c in fig10.NEEDED):  # a synchronisation study (research/synchronisation-study/sweep.yaml)
        figures.append(save(fig10.figure_10(table, f"sweep {name}"), out / "figures", "fig10", fmt))
    if figures:
        lines += ["", "## Figures", ""]
        for path in figures:
            lines += [f"![{path.stem}]({path.relative_to(out)})", "",
                      f"*{path.with_suffix('.txt').read_text().strip()}*", ""]
    write_text(out / "report.md", "\n".join(lines) + "\n")
    return out / "report.md"
