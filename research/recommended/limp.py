"""Why recommended-tripod falls on a limp leg: the measures of README section 6 from the full logs of
``sweeps/limp.yaml`` (each of its departures from the paper's proposed controller undone in turn).

    python research/recommended/limp.py SWEEP_DIR [--csv OUT.csv]

Per point (variant x seed), from its leg-damage log (leg 3, hind left, limp from t_damage): whether and when it
fell (torso tilt > the robot's flip_tilt), the torso height before the damage and its minimum after, the largest
roll and pitch after the damage before any fall, the
torso's tilt (median over the gait cycles after the damage of each cycle's largest tilt), its turn (degrees per
10 s), the coxa command's stroke (its range, degrees) and the femur
command while the foot is down, and each tripod's support: the fraction of time after the damage that legs 1
and 6 (leg 3's tripod partners) are the only feet down, and the torso's roll while they are.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from cpgctl import roll_pitch_deg as roll_pitch  # the torso's roll and pitch, degrees, from robot/quat

VARIANTS = {  # (coxa gain, coxa sigma_e, femur kappa, network) -> name in README section 6
    (1.0, 2.0, 0.6, "recommended"): "A shipped",
    (0.8, 1.5, 0.6, "recommended"): "B paper stroke",
    (1.0, 2.0, 0.0, "recommended"): "C no femur peak threshold",
    (1.0, 2.0, 0.6, "paper"): "D paper network",
    (0.8, 1.5, 0.0, "paper"): "E paper's proposed",
}


def measures(path: Path) -> dict:
    with h5py.File(path) as f:
        attrs = dict(f.attrs)
        t = f["time"][()]
        quat, pos = f["robot/quat"][()], f["robot/base_pos"][()]
        contact, p = f["robot/contact"][()] > 0.5, f["control/p"][()]
    import json

    config = json.loads(attrs["scenario"]) if "scenario" in attrs else {}
    t_damage = float((config.get("damage") or {}).get("t_damage", 20.0))
    after = t >= t_damage
    before = (t >= t_damage - 10) & ~after
    roll, pitch = roll_pitch(quat)
    tilt = np.degrees(np.arccos(np.clip(1 - 2 * (quat[:, 1] ** 2 + quat[:, 2] ** 2), -1, 1)))
    fell = str(attrs.get("status")) == "diverged"
    upright = after & (tilt < 45)  # before any fall
    only16 = contact[:, 0] & contact[:, 5] & ~contact[:, 1] & ~contact[:, 3] & ~contact[:, 4]
    femur_down = np.where(contact[:, :6], p[:, 6:], np.nan)
    alive = after & (t < t[-1] - 1.0) if fell else after  # a fall's last second is the fall itself
    cycles = np.floor((t[alive] - t_damage) / 2.23)
    tilt_cycle = pd.Series(tilt[alive]).groupby(cycles).max()
    yaw = np.degrees(np.unwrap(2 * np.arctan2(quat[:, 3], quat[:, 0])))[alive]
    span = t[alive][-1] - t[alive][0] if alive.sum() > 1 else np.nan
    return dict(
        tilt_cycle_median=float(tilt_cycle.median()), tilt_max=float(tilt[after].max()),
        turn_per_10s=float((yaw[-1] - yaw[0]) / span * 10) if alive.sum() > 1 else np.nan,
        fell=fell, fall_time=float(t[-1] - t_damage) if fell else np.nan,
        height_before=100 * pos[before, 2].mean(), height_min_after=100 * pos[upright, 2].min(),
        roll_min_after=roll[upright].min(), pitch_max_after=np.abs(pitch[upright]).max(),
        coxa_stroke=float(np.ptp(p[before, :6], axis=0).mean()),
        femur_down_before=float(np.nanmean(femur_down[before])),
        only_1_6_down=float(only16[after].mean()),
        roll_only_1_6=float(roll[after & only16 & (tilt < 45)].mean()) if (after & only16).any() else np.nan,
        leg3_down_after=float(contact[after, 2].mean()),
    )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--csv")
    args = ap.parse_args()
    folder = Path(args.sweep)
    table = pd.read_csv(folder / "results.csv")
    rows = []
    for _, r in table.iterrows():
        log = folder / r["run"] / f"{r['scenario_log']}.h5"
        if not log.is_file():
            found = sorted((folder / r["run"]).glob(f"{r['scenario_log']}.*.h5"))
            if not found:
                continue
            log = found[0]
        key = (float(r["modulation.gain.coxa"]), float(r["modulation.sigma_e.coxa"]),
               float(r["modulation.kappa.femur"]), str(r["network"]))
        rows.append(dict(variant=VARIANTS.get(key, str(key)), seed=int(r["seed"]), net_speed=100 * r["net_speed"],
                         torso_height=100 * r["torso_height"], **measures(log)))
    out = pd.DataFrame(rows).sort_values(["variant", "seed"])
    pd.set_option("display.width", 200)
    print(out.round(3).to_string(index=False))
    if args.csv:
        out.round(4).to_csv(args.csv, index=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
