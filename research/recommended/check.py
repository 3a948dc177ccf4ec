"""The promises of issue 23, item 2, read from a check sweep's table (and, for the sensory cut over legs 3-5, its logs).

    python research/recommended/check.py SWEEP_DIR [--legs345 CSV] [--gaits GAITS_CSV]

A period-change sweep's folder (sweeps/check-period.yaml) prints the period ratios; a robustness sweep's
(sweeps/check-robustness.yaml) the speed retained against the paper's proposed controller, with 95 % CIs.

SWEEP_DIR: a folder made by ``cpgctl sweep run research/recommended/sweeps/check-sync.yaml``. Prints, per promise,
on how many seeds (or seed x shift pairs) it holds. With ``--legs345`` it also writes the sensory cut's final error
over legs 3-5 of every architecture and seed (read from the logs: the RMS over their coxa and femur of
p(t) - p_ref(t - Delta), mean over the last 20 s, as the pose error of protocol §7 over fewer legs).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from cpgctl import PAPER_OVERLAP

SHIFTS = {"phase-shift": "lag T/4", "phase-shift-lag8": "lag T/8", "phase-shift-lead4": "lead T/4"}
THRESHOLD = 5.0


def training(table: pd.DataFrame) -> list[str]:
    """The trainings' promises, one row per training of the proposed architecture."""
    runs = table[table["architecture"] == "proposed"].drop_duplicates("run")
    inside = np.ones(len(runs), bool)
    for kind, (lo, _) in PAPER_OVERLAP.items():
        inside &= runs[f"overlap_{kind}_min"].to_numpy() >= lo
    n = len(runs)
    return [f"trainings (proposed, seeds {sorted(runs.seed)}): overlap minima within the paper's bounds {inside.sum()}/{n} "
            f"(sensory {runs.overlap_sensory_min.min():.3f}-{runs.overlap_sensory_min.max():.3f}, extensor "
            f"{runs.overlap_extensor_min.min():.4f}-, flexor {runs.overlap_flexor_min.min():.4f}-); steps cleanly "
            f"{int(runs.steps_cleanly.sum())}/{n}; net speed {100 * runs.net_speed.min():.2f}-"
            f"{100 * runs.net_speed.max():.2f} cm/s (>= 8: {(runs.net_speed >= 0.08).sum()}/{n}); straightness "
            f">= {runs.straightness.min():.3f}; tripod groups within {runs.tripod_spread.max():.1f} deg and "
            f">= {runs.tripod_antiphase.min():.1f} deg apart"]


def synchronisation(table: pd.DataFrame) -> list[str]:
    archs = ["proposed", "self-sense", "circ-sense"]  # a partial table (a sweep still running) reads NaN, not held
    final = table.pivot_table(index=["seed", "scenario_log"], columns="architecture", values="final_error",
                              dropna=False).reindex(columns=archs)
    recovered = table.pivot_table(index=["seed", "scenario_log"], columns="architecture", values="recovery_time",
                                  dropna=False).reindex(columns=archs)
    lines = []
    ps = [s for s in final.index.get_level_values(1).unique() if s.split("-duration")[0] in SHIFTS]
    pairs = final.loc[(slice(None), ps), :]
    rec = recovered.loc[pairs.index, "proposed"]
    has = pairs.notna()
    prop_ok = (pairs["proposed"] < THRESHOLD) & rec.notna()
    all3 = has.all(axis=1)
    lowest = (pairs["proposed"] < pairs["self-sense"]) & (pairs["proposed"] < pairs["circ-sense"])
    self_fails = pairs["self-sense"] >= THRESHOLD
    circ_ok = pairs["circ-sense"] < THRESHOLD
    lines.append(f"phase shift, seed x shift pairs: proposed re-synchronises (cycle-RMS error < 5 deg to the end) "
                 f"{prop_ok.sum()}/{has.proposed.sum()} ({100 * prop_ok.sum() / max(has.proposed.sum(), 1):.0f} %), "
                 f"ends lowest {(lowest & all3).sum()}/{all3.sum()}, self-sense fails "
                 f"{self_fails.sum()}/{has['self-sense'].sum()}, circ-sense recovers (final < 5 deg) "
                 f"{circ_ok.sum()}/{has['circ-sense'].sum()}")
    for name in ps:
        sub = final.xs(name, level=1)
        r = recovered.xs(name, level=1)["proposed"]
        lines.append(f"  {SHIFTS[name.split('-duration')[0]]}: final error proposed {sub.proposed.min():.2f}-"
                     f"{sub.proposed.max():.2f} (recovered at {r.min():.0f}-{r.max():.0f} s), self-sense "
                     f"{sub['self-sense'].min():.1f}-{sub['self-sense'].max():.1f}, circ-sense "
                     f"{sub['circ-sense'].min():.1f}-{sub['circ-sense'].max():.1f} deg")
    sc = [s for s in final.index.get_level_values(1).unique() if s.startswith("sensory-cut")]
    for name in sc:
        sub = final.xs(name, level=1)
        low = (sub.proposed < sub["self-sense"]) & (sub.proposed < sub["circ-sense"])
        lines.append(f"sensory cut: proposed ends lowest {low.sum()}/{sub.notna().all(axis=1).sum()} (legs 3-6: proposed "
                     f"{sub.proposed.min():.1f}-{sub.proposed.max():.1f}, self-sense {sub['self-sense'].min():.1f}-"
                     f"{sub['self-sense'].max():.1f}, circ-sense {sub['circ-sense'].min():.1f}-"
                     f"{sub['circ-sense'].max():.1f} deg)")
    return lines


def gaits(table: pd.DataFrame, tripod: pd.DataFrame | None) -> list[str]:
    """Item 3: each gait's trainings (clean stepping, order, overlap, speed against recommended-tripod's on the
    same seeds) and its phase shift (lag T/4)."""
    lines = []
    speed = None
    if tripod is not None:
        t = tripod[(tripod["architecture"] == "proposed")].drop_duplicates("run").set_index("seed")["net_speed"]
        speed = t
    for gait, sub in table.groupby("gait"):
        runs = sub.drop_duplicates("run").set_index("seed")
        n = len(runs)
        inside = np.ones(n, bool)
        for kind, (lo, _) in PAPER_OVERLAP.items():
            inside &= runs[f"overlap_{kind}_min"].to_numpy() >= lo
        ratio = "" if speed is None else (
            f", {100 * (runs.net_speed / speed.reindex(runs.index)).min():.0f}-"
            f"{100 * (runs.net_speed / speed.reindex(runs.index)).max():.0f} % of recommended-tripod's on the same seeds")
        ps = sub[sub["scenario_kind"] == "phase-shift"]
        ok = (ps.final_error < THRESHOLD) & ps.recovery_time.notna()
        lines.append(f"{gait} (seeds {sorted(runs.index)}): steps cleanly {int(runs.steps_cleanly.sum())}/{n}, phase "
                     f"error to the pattern {runs.gait_phase_error.min():.1f}-{runs.gait_phase_error.max():.1f} deg, "
                     f"overlap within the paper's bounds {inside.sum()}/{n} (sensory min {runs.overlap_sensory_min.min():.3f}); "
                     f"net speed {100 * runs.net_speed.min():.2f}-{100 * runs.net_speed.max():.2f} cm/s{ratio}, straightness "
                     f">= {runs.straightness.min():.2f}; phase shift (lag T/4): re-synchronises {ok.sum()}/{len(ps)} "
                     f"(final {ps.final_error.min():.2f}-{ps.final_error.max():.2f} deg)")
    return lines


def legs345(folder: Path, table: pd.DataFrame) -> pd.DataFrame:
    """The sensory cut's final error over legs 3-5, from each run's scenario log and reference."""
    rows = []
    for _, row in table[table["scenario_kind"] == "sensory-cut"].iterrows():
        run = folder / row["run"]
        with h5py.File(run / f"{row['scenario_log']}.h5", "r") as sc, h5py.File(run / "reference.h5", "r") as ref:
            p, pr, t = sc["control/p"][:], ref["control/p"][:], sc["time"][:]
            steps = int(round(row["delta"] / 0.01))
            shift = int(round(row["t_shift"] / 0.01))
            target = pr.copy()
            target[shift:] = pr[shift - steps:len(pr) - steps]
            cols = [2, 3, 4, 8, 9, 10]  # coxa and femur of legs 3, 4, 5
            e = np.sqrt(np.mean((p[:, cols] - target[:, cols]) ** 2, axis=1))
            last = t >= t[-1] - 20.0
            rows.append({"seed": row["seed"], "architecture": row["architecture"],
                         "final_error_legs345": float(e[last].mean()), "final_error_legs3456": row["final_error"]})
    return pd.DataFrame(rows)


def period_ratios(folder: Path, table: pd.DataFrame) -> list[str]:
    """The period-change scenarios: the period of legs 3-6's coxa commands over the last 50 s (median of their
    upward mean crossings) against the forced front leg 1's, per seed and scenario."""
    lines = []
    for _, row in table[table["scenario_kind"] == "period-change"].iterrows():
        with h5py.File(folder / row["run"] / f"{row['scenario_log']}.h5", "r") as sc:
            p = sc["control/p"][-5000:].astype(float)

        def period(x: np.ndarray) -> float:
            x = x - x.mean()
            return float(np.median(np.diff(np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))))) * 0.01

        forced, own = period(p[:, 0]), [period(p[:, k - 1]) for k in (3, 4, 5, 6)]
        lines.append(f"{row['scenario']} seed {row['seed']}: front legs {forced:.2f} s, legs 3-6 "
                     f"{min(own):.2f}-{max(own):.2f} s (ratio {min(own) / forced:.3f}-{max(own) / forced:.3f}); final "
                     f"error {row['final_error']:.1f} deg")
    return lines


def robustness(table: pd.DataFrame) -> list[str]:
    """The robustness promise (sweeps/check-robustness.yaml): per scenario, the speed retained (a fallen run counts
    0) of recommended-tripod against the paper's proposed controller on the same seeds, mean and 95 % bootstrap CI,
    and the falls (``cpgctl.robustness_stats``, as Fig. 11)."""
    import cpgctl

    stats = cpgctl.robustness_stats(table)
    kinds = dict(zip(table["scenario"], table["scenario_kind"]))
    who = {"proposed + issue-12 network": "recommended-tripod", "proposed": "paper's proposed"}
    lines = []
    for scenario, g in stats.groupby("scenario", sort=False):
        rows = {who[c]: r for c, r in zip(g["controller"], g.itertuples())}
        cells = [f"{name} {r.speed:.2f} [{r.speed_lo:.2f}, {r.speed_hi:.2f}] ({round(r.fell * r.n)}/{r.n} fell)"
                 for name, r in rows.items()]
        rec, pap = rows["recommended-tripod"], rows["paper's proposed"]
        verdict = "no worse" if rec.speed_hi >= pap.speed_lo else "worse"  # the CIs overlap, or recommended's lies above
        lines.append(f"robustness {kinds[scenario]}: speed retained " + ", ".join(cells) + f": {verdict}")
    return lines


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--legs345")
    ap.add_argument("--gaits", help="the results.csv of sweeps/check-gaits.yaml (item 3)")
    args = ap.parse_args()
    folder = Path(args.sweep)
    table = pd.read_csv(folder / "results.csv")
    table = table[table["status"] == "complete"]
    if table["scenario_kind"].isin(["rough-terrain", "slope", "leg-damage", "sensor-noise", "payload"]).all():
        for line in robustness(pd.read_csv(folder / "results.csv")):  # a fallen run (diverged) counts
            print(line)
        return 0
    if (table["scenario_kind"] == "period-change").all():
        for line in period_ratios(folder, table):
            print(line)
        return 0
    for line in training(table) + synchronisation(table):
        print(line)
    if args.gaits:
        other = pd.read_csv(args.gaits)
        for line in gaits(other[other["status"] == "complete"], table):
            print(line)
    if args.legs345:
        cut = legs345(folder, table)
        cut.to_csv(args.legs345, index=False)
        prop = cut[cut.architecture == "proposed"]
        print(f"sensory cut over legs 3-5: proposed {prop.final_error_legs345.min():.2f}-"
              f"{prop.final_error_legs345.max():.2f} deg (< 5: {(prop.final_error_legs345 < 5).sum()}/{len(prop)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
