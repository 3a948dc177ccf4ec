"""Statistics over seeds and the Fig. 8 claims per group of a sweep's result table (pandas in, pandas out):
bootstrap confidence intervals, claim groups (points that differ only in architecture) and claim rates.

The claims are ``cpgctl.analysis.claims``' (Sec. V-C, Fig. 8), judged on the final error (mean over the last
20 s) of the three architectures within one group, with the scenarios' recovery threshold. A group lacking a
complete row for one of the architectures or scenarios counts for no claim.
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


def claim_groups(table: pd.DataFrame, axes: list[str]) -> pd.DataFrame:
    """One row per group of points that differ only in architecture: its axis values, seed and claims
    (True / False, NaN where the group lacks a complete row that a claim needs)."""
    keys = [a for a in axes if a != "architecture"] + ["seed"]
    rows = []
    for key, group in table.groupby(keys, dropna=False, sort=True):
        ok = group[group["status"] == "complete"]
        final = {(r["architecture"], r["scenario_kind"]): r["final_error"] for _, r in ok.iterrows()}
        threshold = {r["scenario_kind"]: r["recovery_threshold"] for _, r in group.iterrows()}
        one_each = not group.duplicated(["architecture", "scenario_kind"]).any()  # else: which to compare?
        row = dict(zip(keys, key))
        holds = []
        for col, _, claim in CLAIMS:
            try:
                value = bool(claim(final, threshold)) if one_each else np.nan
            except KeyError:
                value = np.nan
            row[col] = value
            holds.append(value)
        row[ALL[0]] = np.nan if any(pd.isna(h) for h in holds) else all(holds)
        rows.append(row)
    return pd.DataFrame(rows)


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
