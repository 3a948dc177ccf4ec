"""The frequency anchor (issue 14 item 2; README.md of this folder, "Frequency anchor"): tripod gaits of
1.6-3.2 s trained with frequency adaptation (its defaults), seeds 0-2 and held-out 7, at 2.23 s also without;
one row per training: the learned period and its error, omega, the overlaps, speed, straightness, stepping.

    python research/frequency/frequency_anchor.py runs/frequency-anchor research/frequency/frequency-anchor.csv
    python research/frequency/frequency_anchor.py OUT [CSV] [--gaits tripod ...] [--seeds 0 1] [--duration 400]

OUT receives one run folder per training (log level summary; replaced); CSV defaults to OUT/anchor.csv.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

import cpgctl
from cpgctl import PAPER_OVERLAP, RunConfig

GAITS = ("tripod-1p6", "tripod-2p0", "tripod", "tripod-2p8", "tripod-3p2")
SEEDS = (0, 1, 2, 7)
WITHOUT = ("tripod",)
"""Gaits also trained without adaptation (the paper's period: adaptation on and off give the same training)."""


def runs(out: Path, gaits=GAITS, seeds=SEEDS, duration: float | None = None) -> list[tuple[RunConfig, Path]]:
    items = []
    for gait in gaits:
        for seed in seeds:
            for on in ((True, False) if gait in WITHOUT else (True,)):
                run = cpgctl.load_config(gait, "proposed", seed=seed, duration=duration)
                if on:  # frequency adaptation with its defaults
                    data = json.loads(run.to_json())
                    data["network"]["adaptation"] = {"enabled": True}
                    run = RunConfig.model_validate(data)
                items.append((run, out / f"{gait}-{'on' if on else 'off'}-seed{seed}"))
    return items


def row(run: RunConfig, result, last: int = 5000) -> dict:
    """One training's row: its period measured over the last ``last`` network steps of the motor CPGs."""
    s = result.summary
    with h5py.File(result.path) as f:
        ad = json.loads(f.attrs["adaptation"]) if "adaptation" in f.attrs else None
        y = f["motor_cpg/y"][-last:].astype(float)
    per = float(np.mean(cpgctl.cpg_periods(y, run.network.dt)))
    return {"gait": run.gait.name, "period": run.gait.period, "adaptation": run.network.adaptation.enabled,
            "seed": run.training.seed, "status": result.status,
            "learned_period": per, "period_error_pct": 100 * (per - run.gait.period) / run.gait.period,
            "omega_final": ad["omega_final"] if ad else 1.0,
            "omega_start": run.network.adaptation.start(run.gait.period) if ad else 1.0,
            **{f"overlap_{k}_min": s.overlap[k].min for k in PAPER_OVERLAP},
            "within_paper_bounds": all(s.overlap[k].min >= PAPER_OVERLAP[k][0] for k in PAPER_OVERLAP),
            "net_speed_cm_s": 100 * s.net_speed, "straightness": s.straightness,
            "heading_change_deg": s.heading_change, "steps_cleanly": s.steps_cleanly}


def main(argv: list[str] | None = None) -> pd.DataFrame:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="folder for the run folders")
    ap.add_argument("csv", type=Path, nargs="?", help="the table (default OUT/anchor.csv)")
    ap.add_argument("--gaits", nargs="+", default=list(GAITS))
    ap.add_argument("--seeds", nargs="+", type=int, default=list(SEEDS))
    ap.add_argument("--duration", type=float, help="training seconds (default the training config's, 400)")
    a = ap.parse_args(argv)
    items = runs(a.out, a.gaits, a.seeds, a.duration)
    results = cpgctl.train_many(items, log="summary", force=True, progress=False)
    table = pd.DataFrame([row(run, r) for (run, _), r in zip(items, results)])
    table.to_csv(a.csv or a.out / "anchor.csv", index=False)
    print(table.round(4).to_string(index=False))
    return table


if __name__ == "__main__":
    main(sys.argv[1:])
