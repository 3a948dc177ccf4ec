"""Issue 14 item 2 (README "Frequency adaptation"): tripod gaits of 1.6-3.2 s trained with adaptation (defaults),
seeds 0-2 and held-out 7, at 2.23 s also without; one row per training.

    python scripts/frequency_anchor.py RUNS_DIR results/frequency-anchor.csv
"""
import json, sys
import numpy as np, h5py, pandas as pd
from cpgctl.config import AdaptationConfig, RunConfig, load_run
from cpgctl.engine.train import train_many
from cpgctl.analysis.summary import PAPER_OVERLAP
out = sys.argv[1] if len(sys.argv) > 1 else "results/frequency-anchor"
items = []
for gait in ("tripod-1p6", "tripod-2p0", "tripod", "tripod-2p8", "tripod-3p2"):
    for seed in (0, 1, 2, 7):
        for on in ((True, False) if gait == "tripod" else (True,)):
            run = load_run(gait, "proposed", seed=seed)
            if on:
                net = run.network.model_copy(update={"adaptation": AdaptationConfig(enabled=True)})
                run = RunConfig.model_validate(json.loads(run.model_copy(update={"network": net}).to_json()))
            items.append((run, f"{out}/{gait}-{'on' if on else 'off'}-seed{seed}"))
res = train_many(items, log="summary", force=True)
rows = []
for (run, folder), r in zip(items, res):
    s = r.summary
    with h5py.File(r.path) as f:
        ad = json.loads(f.attrs["adaptation"]) if "adaptation" in f.attrs else None
        y = f["motor_cpg/y"][-5000:].astype(float)
    from cpgctl.neuro.matsuoka import cpg_periods
    per = float(np.mean(cpg_periods(y, 0.01)))
    rows.append({"gait": run.gait.name, "period": run.gait.period, "adaptation": run.network.adaptation.enabled,
                 "seed": run.training.seed, "status": r.status,
                 "learned_period": per, "period_error_pct": 100 * (per - run.gait.period) / run.gait.period,
                 "omega_final": ad["omega_final"] if ad else 1.0, "omega_start": run.network.adaptation.start(run.gait.period) if ad else 1.0,
                 **{f"overlap_{k}_min": s.overlap[k].min for k in PAPER_OVERLAP},
                 "within_paper_bounds": all(s.overlap[k].min >= PAPER_OVERLAP[k][0] for k in PAPER_OVERLAP),
                 "net_speed_cm_s": 100 * s.net_speed, "straightness": s.straightness,
                 "heading_change_deg": s.heading_change, "steps_cleanly": s.steps_cleanly})
t = pd.DataFrame(rows)
t.to_csv(sys.argv[2] if len(sys.argv) > 2 else f"{out}/anchor.csv", index=False)
print(t.round(4).to_string(index=False))
