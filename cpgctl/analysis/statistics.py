"""Statistics over seeds and the Fig. 8 claims per group of a sweep's result table (pandas in, pandas out):
bootstrap confidence intervals, claim groups (points that differ only in architecture) and claim rates.

The claims are ``cpgctl.analysis.claims``' (Sec. V-C, Fig. 8), judged on the final error (mean over the last
20 s) of the three architectures within one group, with the scenarios' recovery threshold. A group is judged
per pair of scenarios that belong together (a phase shift and the sensory cut of the same shift and duration),
so that a sweep of several shifts gets claims per shift. A group lacking a complete row for one of the
architectures or scenarios counts for no claim, and says which rows it lacks (``why``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cpgctl.analysis import claims


CLAIMS = claims.CLAIMS  # (column, text, test of ({(architecture, kind): final error}, {kind: threshold}))


ALL = ("all_claims", "all five hold")


N_BOOT = 2000


def bootstrap_ci(values, level: float = 0.95, n_boot: int = N_BOOT, seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of the finite ``values`` (NaN, NaN for fewer than 2)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), size=(n_boot, len(x)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


#: Table columns a phase shift shares with the sensory cut it belongs with (the same shift and duration).
PAIR = ("delta", "t_shift", "scenario_duration")

ARCHITECTURES = ("self-sense", "circ-sense", "proposed")


def _pair_problems(pair: pd.DataFrame, in_sweep: set) -> tuple[list[str], bool]:
    """What keeps the claims of one group's pair of scenarios from being judged: (lines, ambiguous)."""
    problems, ambiguous = [], False
    for kind in (claims.PS, claims.SC):
        rows = pair[pair["scenario_kind"] == kind]
        names = list(dict.fromkeys(rows["scenario"]))
        if len(names) > 1:
            problems.append(f"ambiguous: {len(names)} {kind} scenarios with this shift and duration "
                            f"({', '.join(map(str, names))}): which to compare?")
            ambiguous = True
            continue
        if not names:
            problems.append(f"missing: no {kind} scenario with this shift and duration")
            continue
        for arch in ARCHITECTURES:
            mine = rows[rows["architecture"] == arch]
            if len(mine) > 1:
                problems.append(f"ambiguous: {len(mine)} rows of {arch} {names[0]}")
                ambiguous = True
            elif arch not in in_sweep:
                problems.append(f"missing: {arch} (not in this sweep)")
            elif mine.empty:
                problems.append(f"missing: {arch} {names[0]} (no row)")
            elif mine["status"].iloc[0] != "complete":
                problems.append(f"missing: {arch} {names[0]} ({mine['status'].iloc[0]})")
    return list(dict.fromkeys(problems)), ambiguous


def claim_groups(table: pd.DataFrame, axes: list[str]) -> pd.DataFrame:
    """One row per group of points that differ only in architecture (same seed and other axis values) and
    pair of scenarios that belong together (a phase shift and its sensory cut: the same ``PAIR`` values):
    its axis values, seed, ``scenarios`` (the pair's scenario names), claims (True / False, NaN where the
    group lacks a complete row that a claim needs, or where two rows could be compared) and ``why`` (None
    where every claim was judged, else which rows are missing or ambiguous, '; '-separated).

    Only the paper's kinds (phase-shift, sensory-cut) take part; a table without them gives no rows."""
    keys = [a for a in axes if a != "architecture"] + ["seed"]
    pair_keys = [c for c in PAIR if c in table and c not in keys]
    paper = table[table["scenario_kind"].isin((claims.PS, claims.SC))]
    in_sweep = set(table["architecture"])
    rows = []
    for key, group in paper.groupby(keys, dropna=False, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        pairs = group.groupby(pair_keys, dropna=False, sort=True) if pair_keys else [((), group)]
        for _, pair in pairs:
            ok = pair[pair["status"] == "complete"]
            final = {(r["architecture"], r["scenario_kind"]): r["final_error"] for _, r in ok.iterrows()}
            threshold = {r["scenario_kind"]: r["recovery_threshold"] for _, r in pair.iterrows()}
            problems, ambiguous = _pair_problems(pair, in_sweep)
            row = dict(zip(keys, key))
            row["scenarios"] = " + ".join(map(str, dict.fromkeys(pair.sort_values("scenario_kind")["scenario"])))
            holds = []
            for col, _, claim in CLAIMS:
                try:
                    value = np.nan if ambiguous else bool(claim(final, threshold))
                except KeyError:
                    value = np.nan
                row[col] = value
                holds.append(value)
            row[ALL[0]] = np.nan if any(pd.isna(h) for h in holds) else all(holds)
            row["why"] = "; ".join(problems) if any(pd.isna(h) for h in holds) else None
            rows.append(row)
    return pd.DataFrame(rows, columns=None if rows else [*keys, "scenarios", *(c for c, _, _ in CLAIMS), ALL[0], "why"])


def claim_rates(groups: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per cell of ``by``: the rate at which each claim holds and over how many groups (n)."""
    cols = [c for c, _, _ in CLAIMS] + [ALL[0]]
    out = []
    for key, cell in (groups.groupby(by, dropna=False, sort=True) if by else [((), groups)]):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        for c in cols:
            v = pd.to_numeric(cell[c], errors="coerce").dropna()
            row[c], row[f"{c}_n"] = (float(v.mean()) if len(v) else np.nan), int(len(v))
        out.append(row)
    return pd.DataFrame(out)


def metric_stats(table: pd.DataFrame, by: list[str], metric: str = "final_error",
                 keys: tuple[str, ...] = ("architecture", "scenario"), status: str = "status") -> pd.DataFrame:
    """Per cell of ``by`` and ``keys``: n, mean and 95 % bootstrap CI of ``metric`` over the rows whose
    ``status`` column is complete."""
    keys = [*by, *keys]
    ok = table[table[status] == "complete"]
    out = []
    for key, cell in ok.groupby(keys, dropna=False, sort=True):
        values = cell[metric].to_numpy(float)
        lo, hi = bootstrap_ci(values)
        finite = values[np.isfinite(values)]
        out.append({**dict(zip(keys, key)), "n": len(finite),
                    "mean": float(finite.mean()) if len(finite) else np.nan, "ci_lo": lo, "ci_hi": hi})
    return pd.DataFrame(out)
