"""The paper's Sec. V-B claim on the hexapod: a full 400 s tripod training learns the gait and walks.

This is the issue's acceptance check at full length (about 15-30 s of CPU); measured over the last
50 s of the run, as the summary prints it.
"""

import pytest

from cpgctl.config import load_run
from cpgctl.engine.train import train


@pytest.mark.slow
def test_tripod_training_walks(tmp_path):
    result = train(load_run(gait="tripod", seed=0), tmp_path / "tripod")
    s = result.summary
    assert result.status == "complete"
    # overlap minima: the paper's bounds or better (sensory >= 0.95, extensor and flexor >= 0.995)
    assert s.overlap["sensory"].min >= 0.95
    assert s.overlap["extensor"].min >= 0.995
    assert s.overlap["flexor"].min >= 0.995
    # the body walks: >= 5 cm/s net, along its own heading, straight, torso well off the floor
    assert s.net_speed >= 0.05
    assert s.forward_speed >= 0.05
    assert s.straightness >= 0.8
    assert s.torso_height >= 0.08
    # tripod: {1,6,3} touch down together, in anti-phase with {2,5,4}
    assert s.tripod_spread <= 30
    assert s.tripod_antiphase >= 150
