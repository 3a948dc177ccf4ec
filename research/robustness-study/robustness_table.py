"""Reduce the robustness sweep's table to robustness-study.csv, draw Fig. 11 from it, print its CIs.

    python research/robustness-study/robustness_table.py runs/robustness/results.csv   # the sweep folder's table
    python research/robustness-study/robustness_table.py SWEEP_TABLE [--out DIR]       # default: this folder

Writes DIR/robustness-study.csv (the columns Fig. 11 and the notes use) and DIR/figures/fig11.png, and prints
per scenario x controller: mean [95 % bootstrap CI] of speed retained (a fallen run counts 0), the falls (k/n),
the gait phase error over all legs and the motor CPG phase coherence.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

import cpgctl

PANELS = (("speed", "speed retained"), ("fell", "fell"), ("robustness_gait_phase_error_all_legs", "gait phase error"),
          ("robustness_coherence", "coherence"))


def markdown(table: pd.DataFrame) -> str:
    """One Markdown table per panel: scenario x controller, mean [95 % CI] (n)."""
    s = cpgctl.robustness_stats(table)
    ctrls = cpgctl.robustness_controllers(s["controller"])
    lines = []
    for key, label in PANELS:
        lines += [f"\n{label}: mean [95 % CI] (n)", "| scenario | " + " | ".join(ctrls) + " |",
                  "|---|" + "---|" * len(ctrls)]
        for scenario in dict.fromkeys(table["scenario"]):
            cells = []
            for c in ctrls:
                r = s[(s["scenario"] == scenario) & (s["controller"] == c)]
                if r.empty:
                    cells.append("")
                    continue
                r = r.iloc[0]
                cells.append(f"{r[key]:.2f} [{r[key + '_lo']:.2f}, {r[key + '_hi']:.2f}] ({r['n']})")
            lines.append(f"| {scenario} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> pd.DataFrame:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path, help="the robustness sweep's results.csv (or results.parquet)")
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent, help="folder of the outputs")
    a = ap.parse_args(argv)
    raw = pd.read_parquet(a.table) if a.table.suffix == ".parquet" else pd.read_csv(a.table)
    table = cpgctl.robustness_table(raw)
    out = a.out / "robustness-study.csv"
    table.to_csv(out, index=False)
    print(f"wrote {out} ({len(table)} rows)")
    print(f"wrote {cpgctl.figure_11(table, a.out / 'figures')}")
    print(markdown(table))
    return table


if __name__ == "__main__":
    main(sys.argv[1:])
