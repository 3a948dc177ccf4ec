"""Why the lowered femur rest loses the re-synchronisation (issue 23, item 2): measures from full logs.

    python research/recommended/mechanism.py SWEEP_DIR [--figure PNG]

SWEEP_DIR is a folder made by ``cpgctl sweep run research/recommended/sweeps/mechanism.yaml --log full``. For each
training (one femur rest) it reads the phase-shift log and its reference and prints, over the last 20 s:

- the pose error split by joint kind (coxa, femur of legs 3-6);
- the lag of legs 3-6 behind their reference, per joint kind: the tau that makes p(t) closest to p_ref(t - tau)
  (modulo T = 2.23 s; Delta = T/4 = 0.5575 s means re-synchronised with the forced front legs, 0 means not moved), and the RMS left
  at that best tau (what no time shift explains: a changed shape of the command);
- the same lag for each group of sensors of legs 3-6 (touch, desc, back), read against the reference's sensors;
- the drive c of legs 3-6's coxa CPGs split by source (the front legs' six sensors, legs 3-6's own twelve): its lag
  behind the reference's and its peak, against the reference's;
- the raw touch-downs per cycle of legs 3-6 (contact chatter), their stance femur angle and servo deflection, and
  how often desc is on in stance, before the shift and at the end.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np
import yaml

LEGS = [3, 4, 5, 6]
DT = 0.01


def best_lag(x: np.ndarray, ref: np.ndarray, window: slice, taus: np.ndarray) -> tuple[float, float]:
    """(tau, rms): the shift of ``ref`` (steps) that best matches ``x`` over ``window``, and the RMS left."""
    rms = [np.sqrt(np.mean((x[window] - ref[window.start - t:window.stop - t]) ** 2)) for t in taus]
    k = int(np.argmin(rms))
    return taus[k] * DT, float(rms[k])


def measure(run: Path) -> dict:
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    sc = h5py.File(next(p for p in run.glob("phase-shift*.h5") if p.stem.count(".") == 0), "r")
    ref = h5py.File(run / "reference.h5", "r")
    delta, t_shift = float(sc.attrs["delta"]), float(sc.attrs["t_shift"])
    n = sc["time"].shape[0]
    last = slice(n - 2000, n)
    taus = np.arange(0, 223)  # 0 .. T: the lag modulo one gait period
    p, pr = sc["control/p"][:], ref["control/p"][:]
    err = sc["evaluation/error"][:]
    shifted = sc["evaluation/p_ref_shifted"][:]
    out = {"femur_rest": (cfg.get("modulation") or cfg["robot"])["p_rest"]["femur"], "final_error": float(err[last].mean()), "delta": delta}
    for kind, off in (("coxa", 0), ("femur", 6)):
        cols = [off + k - 1 for k in LEGS]
        out[f"{kind}_error"] = float(np.sqrt(np.mean((p[last][:, cols] - shifted[last][:, cols]) ** 2)))
        lags = [best_lag(p[:, c], pr[:, c], last, taus) for c in cols]
        out[f"{kind}_lag"] = float(np.mean([t for t, _ in lags]))
        out[f"{kind}_rms_at_lag"] = float(np.mean([r for _, r in lags]))
    x, xr = sc["sensors/x"][:].astype(float), ref["sensors/x"][:].astype(float)
    for g, name in enumerate(("touch", "desc", "back")):
        lags = [best_lag(x[:, 6 * g + k - 1], xr[:, 6 * g + k - 1], last, taus) for k in LEGS]
        out[f"{name}_lag"] = float(np.mean([t for t, _ in lags]))
    # the drive c of legs 3-6's motor CPGs split by source (eq. 2 with the per-activation threshold of the
    # recommended network): the front legs' six sensors, and legs 3-6's own twelve; lag and 99th percentile peak
    a, ar = sc["sensory_rbf/a"][:].astype(float), ref["sensory_rbf/a"][:].astype(float)
    theta = float(cfg["network"].get("activation_threshold") or 0.0)
    front = [g * 6 + k for g in range(3) for k in (0, 1)]
    for name, idx in (("front", front), ("own", [i for i in range(18) if i not in front])):
        js = [k - 1 for k in LEGS]  # the coxa CPGs of legs 3-6
        c = (np.maximum(a[:, idx][:, :, js] - theta, 0) / (1 - theta) / 18).sum(1)
        cr = (np.maximum(ar[:, idx][:, :, js] - theta, 0) / (1 - theta) / 18).sum(1)
        out[f"drive_{name}_lag"] = float(np.mean([best_lag(c[:, m], cr[:, m], last, taus)[0] for m in range(4)]))
        out[f"drive_{name}_peak"] = float(np.percentile(c[last], 99))
        out[f"drive_{name}_peak_ref"] = float(np.percentile(cr[last], 99))
    # stance femur command and torso, and the touch duty of legs 3-6 (before the shift and at the end)
    before = slice(int((t_shift - 20) / DT), int(t_shift / DT))
    for name, f, w in (("before", sc, before), ("end", sc, last)):
        touch = f["robot/contact"][w][:, [k - 1 for k in LEGS]] > 0
        q = np.degrees(f["robot/q"][w][:, [5 + k for k in LEGS]])
        pf = f["control/p"][w][:, [5 + k for k in LEGS]]
        # raw touch-downs per gait cycle of legs 3-6 (contact chatter; the report's clean-stepping measure
        # merges short contacts), and the femur servo's deflection q - p under load in stance
        out[f"raw_touchdowns_{name}"] = float((np.diff(touch.astype(int), axis=0) == 1).sum() / len(LEGS) / (20 / 2.23))
        out[f"stance_femur_q_{name}"] = float(q[touch].mean())
        out[f"stance_deflection_{name}"] = float((q - pf)[touch].mean())
        out[f"desc_in_stance_{name}"] = float((f["sensors/x"][w][:, [5 + k for k in LEGS]] > 0)[touch].mean())
    contact = sc["robot/contact"][:]
    out["duty_before"] = float(contact[before][:, [k - 1 for k in LEGS]].mean())
    out["duty_end"] = float(contact[last][:, [k - 1 for k in LEGS]].mean())
    out["torso_before"] = float(sc["robot/base_pos"][before][:, 2].mean())
    out["torso_end"] = float(sc["robot/base_pos"][last][:, 2].mean())
    # in what the motor CPGs of legs 3-6 are driven: c over the shifted window, its peak before and at the end
    c = sc["motor_cpg/c"][:]
    cols = [k - 1 for k in LEGS] + [6 + k - 1 for k in LEGS]
    out["c_peak_before"] = float(np.percentile(c[before][:, cols], 99))
    out["c_peak_end"] = float(np.percentile(c[last][:, cols], 99))
    # lag over time: coxa of legs 3-6 in 10 s windows after the shift
    series = []
    for start in np.arange(t_shift, sc["time"][-1] - 10, 5.0):
        w = slice(int(start / DT), int((start + 10) / DT))
        series.append((float(start + 5), float(np.mean([best_lag(p[:, k - 1], pr[:, k - 1], w, taus)[0] for k in LEGS])),
                       float(np.mean([best_lag(p[:, 6 + k - 1], pr[:, 6 + k - 1], w, taus)[0] for k in LEGS]))))
    out["lag_series"] = series
    contact = sc["robot/contact"][:][:, [k - 1 for k in LEGS]] > 0
    chatter = []
    for start in np.arange(0.0, sc["time"][-1] - 10, 5.0):
        w = slice(int(start / DT), int((start + 10) / DT))
        chatter.append((float(start + 5), float((np.diff(contact[w].astype(int), axis=0) == 1).sum() / len(LEGS) / (10 / 2.23))))
    out["chatter_series"] = chatter
    out["error_series"] = (sc["time"][::50].tolist(), err[::50].tolist())
    return out


def figure(results: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2), dpi=80)
    for r, color in zip(results, ("C0", "C1", "C3", "C2", "C4")):
        label = f"femur rest {r['femur_rest']:g}"
        t, e = r["error_series"]
        axes[0].plot(t, e, lw=0.6, color=color, label=label)
        s = np.array(r["lag_series"])
        axes[1].plot(s[:, 0], s[:, 1], lw=1, color=color, label=f"{label}: coxa")
        axes[1].plot(s[:, 0], s[:, 2], lw=1, ls="--", color=color, label=f"{label}: femur")
        s = np.array(r["chatter_series"])
        axes[2].plot(s[:, 0], s[:, 1], lw=1, color=color, label=label)
    axes[0].set(xlabel="time (s)", ylabel="pose error, legs 3-6 (deg)", title="phase shift (lag T/4) at 44.6 s")
    axes[1].axhline(results[0]["delta"], color="k", lw=0.5)
    axes[1].set(xlabel="time (s)", ylabel="lag behind reference (s)", title="legs 3-6 behind the reference (T/4 = 0.56 s)")
    axes[2].set(xlabel="time (s)", ylabel="raw touch-downs per cycle", title="contact chatter, legs 3-6")
    for ax in axes:
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--figure")
    args = ap.parse_args()
    runs = sorted(p for p in (Path(args.sweep) / "runs").iterdir() if any(q.stem.count(".") == 0 for q in p.glob("phase-shift*.h5")))
    results = sorted((measure(r) for r in runs), key=lambda r: -r["femur_rest"])
    for r in results:
        print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()
                          if not k.endswith("_series")}))
    if args.figure:
        figure(results, Path(args.figure))
    return 0


if __name__ == "__main__":
    sys.exit(main())
