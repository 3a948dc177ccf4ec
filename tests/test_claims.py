"""The claims of Fig. 8 (cpgctl.analysis.claims): one definition for reproduce, sweep report and Fig. 10."""

import math

import pytest

from cpgctl.analysis import claims

TH = {"phase-shift": 5.0, "sensory-cut": 5.0}
#: The paper's Fig. 8: self-sense fails, circ-sense recovers the shift but not the cut, proposed lowest.
PAPER = {("self-sense", "phase-shift"): 20.0, ("circ-sense", "phase-shift"): 3.0, ("proposed", "phase-shift"): 1.0,
         ("self-sense", "sensory-cut"): 25.0, ("circ-sense", "sensory-cut"): 15.0, ("proposed", "sensory-cut"): 4.0}


def test_the_papers_outcome_holds_every_claim():
    assert claims.holds(PAPER, TH) == {key: True for key, _, _ in claims.CLAIMS}
    assert claims.lowest(PAPER, "phase-shift") == "proposed"


def test_each_claim_fails_on_its_own_counterexample():
    cases = {
        "self_fails_ps": {("self-sense", "phase-shift"): 4.9},
        "circ_recovers_ps": {("circ-sense", "phase-shift"): 5.0},  # at the threshold: not recovered
        "circ_fails_sc": {("circ-sense", "sensory-cut"): 4.99},
        "proposed_lowest_ps": {("proposed", "phase-shift"): 3.5},
        "proposed_lowest_sc": {("proposed", "sensory-cut"): 15.0},  # a tie with circ-sense is not the lowest
    }
    for key, change in cases.items():
        result = claims.holds({**PAPER, **change}, TH)
        assert [k for k, v in result.items() if not v] == [key], key
    assert claims.lowest({**PAPER, ("proposed", "sensory-cut"): 15.0}, "sensory-cut") is None


def test_a_diverged_run_counts_as_the_highest_error():
    diverged = {**PAPER, ("proposed", "phase-shift"): math.nan, ("circ-sense", "phase-shift"): math.inf}
    result = claims.holds(diverged, TH)
    assert not result["proposed_lowest_ps"] and not result["circ_recovers_ps"]
    assert claims.lowest(diverged, "phase-shift") == "self-sense"


def test_a_missing_run_is_a_key_error():
    partial = {k: v for k, v in PAPER.items() if k[0] != "circ-sense"}
    with pytest.raises(KeyError):
        claims.holds(partial, TH)


def test_study_claims_name_existing_claims():
    keys = {key for key, _, _ in claims.CLAIMS}
    assert [k for k, _, _ in claims.STUDY] == ["a", "b", "c"]
    assert all(set(parts) <= keys for _, _, parts in claims.STUDY)


def test_training_ok_needs_the_overlap_bounds_and_walking_not_clean_stepping():
    good = dict(sensory_min=0.93, extensor_min=0.996, flexor_min=0.995, net_speed=0.065, straightness=0.97,
                tripod_spread=25.0, tripod_antiphase=175.0)
    assert claims.training_ok(**good)
    for key, bad in (("flexor_min", 0.994), ("sensory_min", 0.91), ("net_speed", 0.04), ("tripod_spread", 30.4),
                     ("tripod_antiphase", 149.0), ("straightness", 0.79)):
        assert not claims.training_ok(**{**good, key: bad}), key
    assert claims.walks(0.065, 0.97, 25.0, 175.0) and not claims.walks(0.065, 0.97, 25.0, 175.0, steps_cleanly=False)
