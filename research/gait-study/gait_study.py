"""The gait study of issue 15: train design variants of the three gaits over seeds, tabulate how they step.

    python research/gait-study/gait_study.py train VARIANT... --seeds 0,1,2 --duration 200 --out runs/gait-study
    python research/gait-study/gait_study.py table [VARIANT...] --out runs/gait-study [--markdown TABLE.md]
    python research/gait-study/gait_study.py phases FOLDER... --out runs/gait-study   (speed, coxa, pitch per 1/12 cycle)

A variant is a gait with overrides of its gait, network, robot and modulation configs (``TOKENS`` below); the
gait may name a modulation config too, GAIT+MODULATION (caterpillar-middle-brake+coxa-stance-ends_ms0.5; a 0.1
robot name, phantomx-coxa-stance-ends, names the modulation without its 'phantomx-'), each a shipped name, a
study config of this folder (``configs/<gait|modulation>/<name>.yaml``: the study's leftovers, not shipped) or
a YAML file of the folder ``--cfg``; its trainings are run folders ``OUT/<variant>-seed<k>`` (log level
``summary``), the variants of one robot config and standing pose batched together. ``table`` reads every run folder's training summary (the stepping metrics of
issue 15) and the torso's roll and pitch over the last 50 s, and prints one row per variant and seed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

import cpgctl
from cpgctl import RunConfig

# A variant's name is its gait and the values it changes, '_'-separated: ripple_e40_gf3 is the ripple
# with eps_motor 40 and femur gain 3. Each token is a key of TOKENS and a number.
TOKENS = {
    "e": ("network", "eps_motor"),
    "gc": ("modulation", "gain", "coxa"), "gf": ("modulation", "gain", "femur"),
    "kc": ("modulation", "kappa", "coxa"), "kf": ("modulation", "kappa", "femur"),
    "t2": ("modulation", "theta2"), "tc": ("modulation", "theta2_coxa"),
    "rf": ("modulation", "p_rest", "femur"), "rc": ("modulation", "p_rest", "coxa"),
    "tb": ("robot", "tibia_stance"), "sr": ("modulation", "search"),
    "st": ("modulation", "stance_retract"), "pc": ("modulation", "protract_cut"),
    "w": ("gait", "swing_duration"),
    "lf": ("gait", "lift_fraction"),
    "rs": ("gait", "retract_shift"), "rl": ("gait", "retract_fraction"),
    "es": ("network", "eps_sensory"),
    "ms": ("modulation", "coxa_sweep", (5, 6)),  # the middle legs' coxa sweep scale
    "mr": ("modulation", "coxa_rest", (5, 6)),  # the middle legs' coxa rest
    "mes": ("gait", "middle_retraction", "start"), "mee": ("gait", "middle_retraction", "end"),  # the middle
    # legs' coxa d^e on [mes, mee) (gait events of coxa(5), coxa(6)), as configs/gait/caterpillar-middle-early-retraction
}
STUDY_CONFIGS = Path(__file__).resolve().parent / "configs"
"""The study's own gait and modulation configs (``configs/gait/``, ``configs/modulation/``), not shipped in the wheel."""
CFG: Path | None = None
"""Folder of further unshipped gait and modulation YAML files that variant names may name (``--cfg``)."""


def parse_variant(name: str) -> dict:
    """{'gait': name, 'over': {part: {field: value}}} of a variant name (see TOKENS)."""
    base, *tokens = name.split("_")
    gait, _, modulation = base.partition("+")
    modulation = modulation.removeprefix("phantomx-")  # a 0.1 robot name (phantomx-coxa-stance-ends): its modulation
    over: dict = {}
    for tok in tokens:
        key = next((k for k in sorted(TOKENS, key=len, reverse=True) if tok.startswith(k)), None)
        if key is None:
            raise SystemExit(f"variant {name}: unknown token {tok!r} (known: {', '.join(TOKENS)})")
        *path, last = TOKENS[key]
        legs = None
        if isinstance(last, tuple):  # a per-leg option: the same value for these legs
            *path, last, legs = TOKENS[key]
        node = over
        for p in path:
            node = node.setdefault(p, {})
        value = float(tok[len(key):])
        node[last] = value if legs is None else {leg: value for leg in legs}
    return {"gait": _config("gait", gait), "over": over} | (
        {"modulation_file": _config("modulation", modulation)} if modulation else {})


def _config(part: str, name: str) -> str:
    """A config name, or the YAML file CFG/<name>.yaml or STUDY_CONFIGS/<part>/<name>.yaml where that exists."""
    for path in ([CFG / f"{name}.yaml"] if CFG is not None else []) + [STUDY_CONFIGS / part / f"{name}.yaml"]:
        if path.exists():
            return str(path)
    return name


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def variant_run(name: str, seed: int, duration: float) -> RunConfig:
    v = parse_variant(name)
    run = cpgctl.load_config(gait=v["gait"], network=v.get("network_file"), modulation=v.get("modulation_file"),
                             seed=seed, duration=duration)
    data = run.model_dump(mode="json")
    over = v.get("over", {})
    window = over.get("gait", {}).pop("middle_retraction", None)
    if window is not None:  # replace the middle coxa's d^e events
        data["gait"]["events"] = [e for e in data["gait"]["events"] if not (e["direction"] == "e" and e["joint"] in
                                  ("coxa(5)", "coxa(6)"))] + [{"joint": j, "direction": "e", **window}
                                                              for j in ("coxa(5)", "coxa(6)")]
    for part in ("gait", "network", "robot", "modulation"):
        if part in over:
            data[part] = _merge(data[part], over[part])
    return RunConfig.model_validate(data)


def train(names: list[str], seeds: list[int], duration: float, out: Path) -> None:
    items = [(variant_run(n, s, duration), out / f"{n}-seed{s}") for n in names for s in seeds]
    groups: dict[str, list] = {}
    for run, folder in items:
        if (folder / "train.h5").exists():
            continue
        groups.setdefault((run.robot.model_dump_json(), run.modulation.p_rest.model_dump_json()), []).append((run, folder))
    for group in groups.values():
        cpgctl.train_many(group, log="summary", nthread=1, progress=False)


def row(folder: Path, last: float = 50.0) -> dict | None:
    path = folder / "train.h5"
    if not path.exists():
        if not (folder / "train.diverged.h5").exists():
            return None
        name, seed = folder.name.rsplit("-seed", 1)
        return {c: "" for c in COLUMNS} | {"variant": name, "seed": int(seed), "steps": "diverged (flipped)"}
    s = cpgctl.open_run(folder).summary()
    with h5py.File(path) as f:
        time, quat = f["time"][:], f["robot/quat"][:]
    roll, pitch = cpgctl.roll_pitch_deg(quat[time >= time[-1] - last])
    name, seed = folder.name.rsplit("-seed", 1)
    return {
        "variant": name, "seed": int(seed),
        "net_cm_s": 100 * s.net_speed, "fwd_cm_s": 100 * s.forward_speed, "straight": s.straightness,
        "clean_legs": int(sum(s.clean_legs)),
        "steps": "/".join(f"{v:.2f}" for v in s.steps_per_cycle),
        "R_min": float(np.nanmin(s.phase_concentration)) if not np.all(np.isnan(s.phase_concentration)) else float("nan"),
        "phase_err": s.gait_phase_error,
        "roll": float(np.max(np.abs(roll))), "pitch": float(np.max(np.abs(pitch))),
        "ov_sens": s.overlap["sensory"].min, "ov_e": s.overlap["extensor"].min, "ov_f": s.overlap["flexor"].min,
    }


COLUMNS = ["variant", "seed", "net_cm_s", "fwd_cm_s", "straight", "clean_legs", "steps", "R_min", "phase_err", "roll", "pitch",
           "ov_sens", "ov_e", "ov_f"]


def fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if np.isnan(v) else f"{v:.2f}" if abs(v) < 10 else f"{v:.1f}"
    return str(v)


def table(out: Path, markdown: Path | None, names: list[str] | None = None) -> None:
    """One row per run folder of OUT (of the variants ``names`` in their order, if given)."""
    folders = sorted(f for f in out.iterdir() if f.is_dir())
    if names:
        folders = sorted((f for f in folders if f.name.rsplit("-seed", 1)[0] in names),
                         key=lambda f: (names.index(f.name.rsplit("-seed", 1)[0]), int(f.name.rsplit("-seed", 1)[1])))
    rows = [r for folder in folders if (r := row(folder)) is not None]
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(f"{r[c]:.4f}" if c.startswith("ov_") and isinstance(r[c], float) else fmt(r[c])
                                for c in COLUMNS) + " |" for r in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    if markdown is not None:
        markdown.write_text(text)


def phases(folders: list[Path], last: float = 50.0, bins: int = 12) -> None:
    """Where in the cycle a run gains ground: per 1/bins of the gait cycle over the last ``last`` s, the torso's
    speed along its heading, the coxa commands of legs 1, 3, 5, the pitch and each foot's contact."""
    for folder in folders:
        with h5py.File(folder / "train.h5") as f:
            time, p, quat = f["time"][:], f["control/p"][:], f["robot/quat"][:]
            contact, base = f["robot/contact"][:], f["robot/base_pos"][:]
            period = json.loads(f.attrs["config"])["gait"]["period"]
        sel = time >= time[-1] - last
        w, x, y, z = quat[sel].T
        yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        speed = (np.gradient(base[sel, :2], time[sel], axis=0) * np.c_[np.cos(yaw), np.sin(yaw)]).sum(1)
        _, pitch = cpgctl.roll_pitch_deg(quat[sel])
        phase = (time[sel] / period) % 1
        print(f"{folder.name}: {100 * speed.mean():.2f} cm/s along the heading\n"
              "  phase  cm/s  coxa1  coxa3  coxa5  pitch  contact 1-6")
        for k in range(bins):
            m = (phase >= k / bins) & (phase < (k + 1) / bins)
            print(f"  {k / bins:.2f} {100 * speed[m].mean():+6.2f} " + " ".join(f"{p[sel][m][:, j].mean():+6.1f}" for j in (0, 2, 4))
                  + f" {pitch[m].mean():+5.1f}  " + " ".join(f"{c:.1f}" for c in contact[sel][m].mean(0)))


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["train", "table", "show", "phases"])
    ap.add_argument("variants", nargs="*")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--duration", type=float, default=200.0)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--markdown", type=Path)
    ap.add_argument("--cfg", type=Path, help="folder of unshipped gait/robot YAML files named by variants")
    a = ap.parse_args(argv)
    global CFG
    CFG = a.cfg
    if a.what == "train":
        a.out.mkdir(parents=True, exist_ok=True)
        train(a.variants, [int(s) for s in a.seeds.split(",")], a.duration, a.out)
        table(a.out, a.markdown, a.variants)
    elif a.what == "phases":  # variants here are run folders of OUT
        phases([a.out / v for v in a.variants])
    elif a.what == "show":
        for n in a.variants:
            print(n, json.dumps(parse_variant(n)))
    else:
        table(a.out, a.markdown, a.variants)


if __name__ == "__main__":
    main(sys.argv[1:])
