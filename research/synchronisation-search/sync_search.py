"""Search for a network config for which the synchronisation claims of Fig. 8 hold (issue 12, item 5).

For each network config, seed and architecture: a 400 s tripod training (``cpgctl.train``),
then the 150 s phase-shift and sensory-cut scenarios of protocol §7 (t_shift 44.6 s) for three shifts of
the front legs: lag T/4 (Delta 0.5575 s), lag T/8 (0.27875 s), lead T/4 (Delta = 3T/4 = 1.6725 s).
One JSON line per scenario run is appended to ``OUT/rows.jsonl`` as soon as it is done (partial
results survive); scenario logs are deleted after their numbers are read unless ``--keep-logs``.

    N=research/synchronisation-search/networks
    nice -n 19 python research/synchronisation-search/sync_search.py run runs/sync-search --network $N/paper.yaml [...] --seeds 0 1 --jobs 2
    python research/synchronisation-search/sync_search.py report runs/sync-search [OUT ...] [--markdown] \
        [--csv research/synchronisation-search/synchronisation-search.csv]

``--training-duration`` and ``--t-shift`` shorten the protocol (400 s trainings, shift at 44.6 s) for a smoke
test; the search itself used the defaults.

Claims per (network, seed, shift), final error = mean pose error (legs 3-6) over the last 20 s:
(a) self-sense fails the phase shift (>= 5 deg), (b) circ-sense recovers it (< 5 deg), (c) proposed
ends lowest in both the phase shift and the sensory cut; "all" also needs the proposed training
within the paper's overlap bounds and walking (``reproduce.training_claims``' walking test).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import h5py
import numpy as np

import cpgctl

SHIFTS = {"lag4": 0.5575, "lag8": 0.27875, "lead4": 1.6725}
KINDS = ("phase-shift", "sensory-cut")
ARCHS = ("self-sense", "circ-sense", "proposed")
THRESHOLD = 5.0
T_SHIFT = 44.6
"""Protocol §7's shift onset, s."""
TRAIN_KEYS = ("overlap_sensory_min", "overlap_extensor_min", "overlap_flexor_min", "net_speed", "straightness",
              "tripod_spread", "tripod_antiphase", "torso_height")


def train_numbers(s) -> dict:
    """The TRAIN_KEYS of a training summary (``cpgctl.open_run(dir).summary()``) as one flat mapping."""
    return {"overlap_sensory_min": s.overlap["sensory"].min, "overlap_extensor_min": s.overlap["extensor"].min,
            "overlap_flexor_min": s.overlap["flexor"].min, "net_speed": s.net_speed, "straightness": s.straightness,
            "tripod_spread": s.tripod_spread, "tripod_antiphase": s.tripod_antiphase, "torso_height": s.torso_height}


def training_ok(t: dict) -> bool:
    """``cpgctl.training_ok``: the paper's final overlap bounds (Sec. V-B) and the tripod walking test of
    ``reproduce`` as it was before issue 15 (speed, straightness, groups; not its stepping criterion, which the
    recorded results predate)."""
    return cpgctl.training_ok(t["overlap_sensory_min"], t["overlap_extensor_min"], t["overlap_flexor_min"],
                                 t["net_speed"], t["straightness"], t["tripod_spread"], t["tripod_antiphase"])


def scenario_file(out: Path, kind: str, shift: str, duration: float = 150.0, t_shift: float = T_SHIFT) -> Path:
    import yaml

    name = (f"{kind}-{shift}" + ("" if duration == 150.0 else f"-{duration:g}s")
            + ("" if t_shift == T_SHIFT else f"-at{t_shift:g}s"))
    path = out / "scenarios" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists():
        data = dict(name=name, kind=kind, duration=float(duration), t_shift=float(t_shift), delta=SHIFTS[shift],
                    forced_legs=[1, 2], cut_legs=[6] if kind == "sensory-cut" else [], error_legs=[3, 4, 5, 6],
                    recovery_threshold=THRESHOLD)
        path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def job(out: Path, network: Path, seed: int, arch: str, keep_logs: bool, duration: float = 150.0,
        training_duration: float | None = None, t_shift: float = T_SHIFT) -> list[dict]:
    """Train one controller and run its six scenarios; append one row per scenario to rows.jsonl."""
    label = network.stem
    folder = out / label / f"tripod-{arch}-seed{seed}"
    if (folder / "train.h5").exists() and cpgctl.open_run(folder).status() == "complete":
        tsum = train_numbers(cpgctl.open_run(folder).summary())
    else:
        result = cpgctl.train("tripod", arch, network=network, seed=seed, duration=training_duration, out=folder,
                              force=True, progress=False)
        if result.status != "complete":
            row = dict(network=label, seed=seed, arch=arch, status=f"training {result.status}")
            _append(out, row)
            return [row]
        tsum = train_numbers(result.summary)
    rows = []
    for shift in SHIFTS:
        for kind in KINDS:
            r = cpgctl.evaluate(folder, kind, scenario=scenario_file(out, kind, shift, duration, t_shift), force=True,
                                progress=False)
            s = r.summary
            with h5py.File(r.path) as f:
                p = f["control/p"][()].astype(np.float64)
                pref = f["evaluation/p_ref_shifted"][()]
                time = f["time"][()]
                err = f["evaluation/error"][()]
            after = time >= t_shift - 1e-9
            e345 = cpgctl.pose_error(p, pref, [3, 4, 5])
            e6 = cpgctl.pose_error(p, pref, [6])
            row = dict(network=label, seed=seed, arch=arch, shift=shift, delta=SHIFTS[shift], scenario=kind,
                       duration=duration,
                       status=s.status, final_error=s.final_error,
                       final_error_legs345=cpgctl.mean_last(e345[after], time[after], cpgctl.FINAL_WINDOW),
                       final_error_leg6=cpgctl.mean_last(e6[after], time[after], cpgctl.FINAL_WINDOW),
                       recovery_cycle=s.recovery_time,
                       recovery_cycle_legs345=cpgctl.recovery_time(e345, time, t_shift, THRESHOLD, period=2.23),
                       recovery_per_step=cpgctl.recovery_time(err, time, t_shift, THRESHOLD),
                       peak_error=s.peak_error, pre_shift_error=s.pre_shift_error,
                       **{f"train_{k}": tsum[k] for k in TRAIN_KEYS}, train_ok=training_ok(tsum))
            _append(out, row)
            rows.append(row)
            if not keep_logs:
                r.path.unlink()
    return rows


def _append(out: Path, row: dict) -> None:
    with open(out / "rows.jsonl", "a") as f:
        f.write(json.dumps(row, default=float) + "\n")


def done_jobs(out: Path) -> set[tuple[str, int, str]]:
    """(network, seed, arch) whose six scenario rows are all in rows.jsonl."""
    path = out / "rows.jsonl"
    if not path.exists():
        return set()
    count: dict = {}
    for line in path.read_text().splitlines():
        r = json.loads(line)
        key = (r["network"], r["seed"], r["arch"])
        count[key] = count.get(key, 0) + 1
    return {k for k, v in count.items() if v >= len(SHIFTS) * len(KINDS)}


def cmd_run(args) -> None:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for kind in KINDS:
        for shift in SHIFTS:
            scenario_file(out, kind, shift, args.duration, args.t_shift)
    done = done_jobs(out)
    todo = [(Path(n).resolve(), s, a) for s in args.seeds for n in args.network for a in ARCHS
            if (Path(n).stem, s, a) not in done]
    print(f"{len(todo)} jobs ({len(done)} already done)", flush=True)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futs = {pool.submit(job, out, n, s, a, args.keep_logs, args.duration, args.training_duration, args.t_shift):
                (n.stem, s, a) for n, s, a in todo}
        failed = 0
        for fut in as_completed(futs):
            try:
                rows = fut.result()
                print(futs[fut], " ".join(f"{r.get('shift')}/{r.get('scenario', '')[:2]} {r.get('final_error', float('nan')):.1f}"
                                          for r in rows), flush=True)
            except Exception as err:  # noqa: BLE001 - report and go on with the other jobs
                failed += 1
                print(futs[fut], "failed:", err, flush=True)
    if failed:
        raise SystemExit(f"{failed} of {len(todo)} jobs failed (their rows are missing; run again to retry them)")


def load_rows(outs: list[Path]):
    """The rows of one or more OUT folders; a row without a duration is a 150 s scenario."""
    import pandas as pd

    rows = [json.loads(line) for out in outs for line in (Path(out) / "rows.jsonl").read_text().splitlines()]
    df = pd.DataFrame(rows)
    df["duration"] = df.get("duration", pd.Series(150.0, index=df.index)).fillna(150.0)
    key = ["network", "duration", "seed", "arch", "shift", "scenario"]
    df = df.drop_duplicates(key, keep="last")
    cols = ["network", "duration"] + [c for c in df.columns if c not in ("network", "duration")]
    return df[cols].sort_values(["network", "duration", "seed", "shift", "scenario", "arch"]).reset_index(drop=True)


def _or_inf(v) -> float:
    return float("inf") if v is None or not np.isfinite(v) else float(v)


def claims(df):
    """One row per (network, seed, shift) with the claims and the numbers they rest on."""
    import pandas as pd

    out = []
    for (net, duration, seed, shift), g in df.groupby(["network", "duration", "seed", "shift"]):
        # a run that diverged (robot flipped: no final error) ranks as the highest error
        fe = {(r.arch, r.scenario): _or_inf(r.final_error) for r in g.itertuples()}
        f345 = {(r.arch, r.scenario): _or_inf(r.final_error_legs345) if r.status == "complete" else float("inf")
                for r in g.itertuples()}
        if len(fe) < 6:
            continue
        ok_train = bool(g[g.arch == "proposed"].train_ok.iloc[0])
        th = {k: THRESHOLD for k in KINDS}
        held = cpgctl.synchronisation_claims(fe, th)  # the one definition of the claims: a tie is not lowest
        row = dict(network=net, duration=duration, seed=seed, shift=shift,
                   self_ps=fe["self-sense", "phase-shift"], circ_ps=fe["circ-sense", "phase-shift"],
                   prop_ps=fe["proposed", "phase-shift"], self_sc=fe["self-sense", "sensory-cut"],
                   circ_sc=fe["circ-sense", "sensory-cut"], prop_sc=fe["proposed", "sensory-cut"],
                   prop_sc_345=f345["proposed", "sensory-cut"],
                   a=held["self_fails_ps"], b=held["circ_recovers_ps"],
                   c=held["proposed_lowest_ps"] and held["proposed_lowest_sc"],
                   c_345=all(cpgctl.lowest_error(f345, k) == "proposed" for k in KINDS),
                   circ_fails_sc=held["circ_fails_sc"], train_ok=ok_train)
        row["all"] = bool(row["a"] and row["b"] and row["c"] and ok_train)
        out.append(row)
    return pd.DataFrame(out)


def markdown(cl) -> str:
    """Claim rates per network over (seed, shift) pairs, with the numbers they rest on, as Markdown."""
    lines = ["| network | scenario length, s | seeds | pairs | (a) self fails PS | (b) circ recovers PS | (c) proposed lowest PS+SC | "
             "proposed training ok | all three + training | circ PS, deg (median, max) | proposed PS max | "
             "proposed SC legs 3-6 / 3-5 (mean) |", "|---" * 12 + "|"]
    for (net, duration), g in cl.groupby(["network", "duration"]):
        n = len(g)
        def rate(col):
            return f"{int(g[col].sum())}/{n}"
        seeds = ",".join(str(s) for s in sorted(g.seed.unique()))
        lines.append(f"| {net} | {duration:g} | {seeds} | {n} | {rate('a')} | {rate('b')} | {rate('c')} | {rate('train_ok')} | "
                     f"**{rate('all')}** | {g.circ_ps.median():.1f}, {g.circ_ps.max():.1f} | {g.prop_ps.max():.1f} | "
                     f"{g.prop_sc.mean():.1f} / {g.prop_sc_345.mean():.1f} |")
    return "\n".join(lines)


def cmd_report(args) -> None:
    import pandas as pd

    pd.set_option("display.width", 250)
    pd.set_option("display.max_columns", 40)
    df = load_rows(args.out)
    if args.csv:
        df.to_csv(args.csv, index=False, float_format="%.4g")
    cl = claims(df)
    if cl.empty:
        print("no complete (network, seed, shift) yet")
        return
    if args.seeds:
        cl = cl[cl.seed.isin(args.seeds)]
    print(cl.round(2).to_string(index=False))
    print()
    rate = cl.groupby(["network", "duration"])[["a", "b", "c", "c_345", "circ_fails_sc", "train_ok", "all"]].mean()
    rate["pairs"] = cl.groupby(["network", "duration"]).size()
    print(rate.round(2).to_string())
    print()
    print(cl.groupby(["network", "duration", "shift"])[["a", "b", "c", "all"]].mean().round(2).to_string())
    if args.markdown:
        print()
        print(markdown(cl))
    tr = df[df.scenario == "phase-shift"].drop_duplicates(["network", "seed", "arch"])
    cols = ["network", "seed", "arch"] + [f"train_{k}" for k in TRAIN_KEYS] + ["train_ok"]
    print()
    print(tr[cols].round(3).to_string(index=False))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("--network", nargs="+", required=True, help="network config YAML files (label = file stem)")
    r.add_argument("--seeds", nargs="+", type=int, default=[0])
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--keep-logs", action="store_true")
    r.add_argument("--duration", type=float, default=150.0,
                   help="scenario length, s (150: the paper's protocol; use another OUT, e.g. one whose network "
                        "folders link to the 150 s one's trainings)")
    r.add_argument("--training-duration", type=float, help="training seconds (default the paper's 400)")
    r.add_argument("--t-shift", type=float, default=T_SHIFT, help="shift onset, s (default protocol §7's 44.6)")
    r.set_defaults(func=cmd_run)
    p = sub.add_parser("report")
    p.add_argument("out", nargs="+", help="one or more OUT folders of `run`")
    p.add_argument("--csv")
    p.add_argument("--seeds", nargs="+", type=int)
    p.add_argument("--markdown", action="store_true", help="also print the claim rates as a Markdown table")
    p.set_defaults(func=cmd_report)
    args = ap.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    sys.exit(main())
