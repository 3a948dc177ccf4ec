"""`cpgctl reproduce` at reduced duration: every claim in the report, and a second call does no simulation."""

import pytest

from cpgctl.reproduce import PAPER_SEGMENTS, reproduce

TRAIN_S, EVAL_S = 6.0, 10.0


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    report = reproduce(out, duration=TRAIN_S, eval_duration=EVAL_S, jobs=2)
    return out, report


def test_report_has_a_row_for_every_claim(finished):
    out, report = finished
    text = report.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| claim")]
    expected = [
        "intrinsic period T0",
        "final sensory overlap", "final extensor overlap", "final flexor overlap",
        "motor CPGs lock",
        *[f"{gait}: coxa weights m_back(1),coxa(k) bind to {n} segments" for gait, n in PAPER_SEGMENTS.items()],
        "similar within {1,6,3}",
        "phase-shift: proposed ends with the lowest", "sensory-cut: proposed ends with the lowest",
        "phase-shift: self-sense fails", "phase-shift: circ-sense recovers", "sensory-cut: circ-sense fails",
        "walks the tripod gait", "ripple: walks poorly", "caterpillar: walks poorly",
    ]
    for claim in expected:
        assert any(claim in row for row in rows), claim
    for row in rows:
        assert row.rstrip().endswith(("| yes |", "| **no** |", "| n/a |")), row
    assert "compare.csv" in [p.name for p in out.iterdir()]
    for n in range(1, 10):
        assert f"figures/fig{n}" in text, n
        assert any(p.name.startswith(f"fig{n}") and p.suffix == ".png" for p in (out / "figures").iterdir())


def test_second_reproduce_does_no_simulation(finished):
    out, report = finished
    logs = sorted(out.glob("*/*.h5"))
    assert len(logs) == 5 + 3 * 7  # 5 trainings; per tripod run a reference, the two scenarios and four extended
    before = {p: p.stat().st_mtime_ns for p in logs}
    reproduce(out, duration=TRAIN_S, eval_duration=EVAL_S, jobs=2)
    assert {p: p.stat().st_mtime_ns for p in logs} == before


def test_reproduce_refuses_other_duration(finished):
    from cpgctl.train import RunExists

    out, _ = finished
    with pytest.raises(RunExists, match="--force"):
        reproduce(out, duration=TRAIN_S + 1, eval_duration=EVAL_S, jobs=1)
