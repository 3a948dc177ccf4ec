"""The claims of Fig. 8 (Sec. V-C), judged on the final pose errors of the three tripod architectures.

One definition for ``cpgctl reproduce`` (``reproduce.sync_claims``), ``cpgctl sweep report`` and Fig. 10.
``final`` maps (architecture, scenario kind) to the final error (degrees, mean over the last 20 s,
``metrics.FINAL_WINDOW``) of one group of runs that differ only in their architecture (same seed,
same network, same shift); ``threshold`` maps the scenario kind to its recovery threshold. A final
error that is not finite (a diverged run) counts as the highest error: it neither recovers nor ends lowest.

* self-sense fails the phase shift: final error >= threshold;
* circ-sense recovers the phase shift: final error < threshold;
* circ-sense fails the sensory cut: final error >= threshold;
* proposed ends lowest, in the phase shift and in the sensory cut: its final error is *strictly* below
  both others' (a tie is not "the lowest").

The synchronisation study (issue 12, research/synchronisation-study) calls three of
them (a), (b), (c): (a) self-sense fails the phase shift, (b) circ-sense recovers it, (c) proposed ends
lowest in both scenarios (``STUDY``).
"""

from __future__ import annotations

import math

from cpgctl.analysis.summary import PAPER_OVERLAP

PS, SC = "phase-shift", "sensory-cut"
OTHERS = ("self-sense", "circ-sense")


def _f(final: dict, arch: str, kind: str) -> float:
    v = float(final[arch, kind])
    return v if math.isfinite(v) else math.inf


def lowest(final: dict, kind: str) -> str | None:
    """The architecture with the strictly lowest final error in scenario ``kind`` (None for a tie)."""
    values = {a: _f(final, a, kind) for a in ("proposed", *OTHERS)}
    best = min(values.values())
    winners = [a for a, v in values.items() if v == best]
    return winners[0] if len(winners) == 1 else None


#: (key, text, test of (final, threshold)); a test raises KeyError when a run it needs is missing.
CLAIMS = (
    ("self_fails_ps", "phase-shift: self-sense fails", lambda f, th: _f(f, "self-sense", PS) >= th[PS]),
    ("circ_recovers_ps", "phase-shift: circ-sense recovers", lambda f, th: _f(f, "circ-sense", PS) < th[PS]),
    ("circ_fails_sc", "sensory-cut: circ-sense fails", lambda f, th: _f(f, "circ-sense", SC) >= th[SC]),
    ("proposed_lowest_ps", "phase-shift: proposed ends lowest", lambda f, th: lowest(f, PS) == "proposed"),
    ("proposed_lowest_sc", "sensory-cut: proposed ends lowest", lambda f, th: lowest(f, SC) == "proposed"),
)

#: The study's three claims: (key, text, the CLAIMS keys that must all hold).
STUDY = (
    ("a", "(a) self-sense fails the phase shift", ("self_fails_ps",)),
    ("b", "(b) circ-sense recovers the phase shift", ("circ_recovers_ps",)),
    ("c", "(c) proposed ends lowest in both scenarios", ("proposed_lowest_ps", "proposed_lowest_sc")),
)


def holds(final: dict, threshold: dict) -> dict[str, bool]:
    """{key: whether the claim holds} for every claim of ``CLAIMS`` (KeyError: a run is missing)."""
    return {key: bool(test(final, threshold)) for key, _, test in CLAIMS}


def walks(net_speed: float, straightness: float, tripod_spread: float, tripod_antiphase: float,
          steps_cleanly: bool = True) -> bool:
    """The tripod walks at the end of its training: >= 5 cm/s net, straightness >= 0.8, each tripod
    group's touch-downs within 30 deg and the groups >= 150 deg apart, and ``steps_cleanly`` (issue 15;
    ``cpgctl reproduce``'s claim gives it, :func:`training_ok` does not)."""
    return bool(net_speed >= 0.05 and straightness >= 0.8 and tripod_spread <= 30 and tripod_antiphase >= 150
                and steps_cleanly)


def training_ok(sensory_min: float, extensor_min: float, flexor_min: float, net_speed: float,
                straightness: float, tripod_spread: float, tripod_antiphase: float) -> bool:
    """The study's training check (issue 12, as the search's): a tripod training within the paper's
    overlap bounds (the minima over the last 50 s at least the lower bounds of ``summary.PAPER_OVERLAP``)
    that :func:`walks` as the paper's does, without issue 15's clean stepping (the paper's own tripod
    steps cleanly on 1 of 5 seeds)."""
    minima = {"sensory": sensory_min, "extensor": extensor_min, "flexor": flexor_min}
    return bool(all(minima[k] >= lo for k, (lo, _) in PAPER_OVERLAP.items())
                and walks(net_speed, straightness, tripod_spread, tripod_antiphase))
