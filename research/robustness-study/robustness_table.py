"""Reduce the robustness sweep's table to results/robustness-study.csv, draw Fig. 11 from it, print its CIs.

    python scripts/robustness_table.py /work/runs/i13/sweep/robustness/results.csv   # (the sweep folder's table)

Writes results/robustness-study.csv (the columns Fig. 11 and the README use) and results/figures/fig11.png,
and prints per scenario x controller: mean [95 % bootstrap CI] of speed retained (a fallen run counts 0), the
falls (k/n), the gait phase error over all legs and the motor CPG phase coherence.
"""

import sys
from pathlib import Path

import pandas as pd

from cpgctl.figures.common import save
from cpgctl.figures.fig11_robustness import controllers_of, figure_11, reduce_table, stats

src = Path(sys.argv[1])
table = reduce_table(pd.read_csv(src))
out = Path("results/robustness-study.csv")
table.to_csv(out, index=False)
print(f"wrote {out} ({len(table)} rows)")
print(f"wrote {save(figure_11(table), Path('results/figures'), 'fig11', 'png')}")
s = stats(table)
ctrls = controllers_of(set(s["controller"]))
for key, label in (("speed", "speed retained"), ("fell", "fell"), ("robustness_gait_phase_error_all_legs", "gait phase error"),
                   ("robustness_coherence", "coherence")):
    print(f"\n{label}: mean [95 % CI] (n)")
    print("| scenario | " + " | ".join(ctrls) + " |")
    print("|---|" + "---|" * len(ctrls))
    for scenario in dict.fromkeys(table["scenario"]):
        cells = []
        for c in ctrls:
            r = s[(s["scenario"] == scenario) & (s["controller"] == c)]
            if r.empty:
                cells.append("")
                continue
            r = r.iloc[0]
            cells.append(f"{r[key]:.2f} [{r[key + '_lo']:.2f}, {r[key + '_hi']:.2f}] ({r['n']})")
        print(f"| {scenario} | " + " | ".join(cells) + " |")
