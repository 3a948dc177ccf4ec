"""`cpgctl reproduce` at reduced duration: every claim in the report, and a second call does no simulation."""

import pytest

from cpgctl.store.runfolder import RunExists
from cpgctl.studies.reproduce import PAPER_SEGMENTS, ROBUSTNESS, reproduce

pytestmark = pytest.mark.slow  # every test here trains and evaluates all runs (about a minute)

TRAIN_S, EVAL_S = 6.0, 10.0


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    import os
    from pathlib import Path

    root = tmp_path_factory.mktemp("reproduce")
    cwd = os.getcwd()
    os.chdir(root)  # a relative OUT, as `cpgctl reproduce` has by default (results/reproduce)
    try:
        report = reproduce(Path("out"), duration=TRAIN_S, eval_duration=EVAL_S, jobs=2)
    finally:
        os.chdir(cwd)
    return root / "out", root / report


def test_report_has_a_row_for_every_claim(finished):
    out, report = finished
    text = report.read_text()
    # the answer table first (issue 23) and the sections beyond the paper have tables of their own
    claims_part = text.split("## The paper's claims", 1)[1].split("## Beyond the paper", 1)[0]
    rows = [line for line in claims_part.splitlines() if line.startswith("| ") and not line.startswith("| claim")]
    expected = [
        "intrinsic period T0",
        "final sensory overlap", "final extensor overlap", "final flexor overlap",
        "motor CPGs lock",
        *[f"{gait}: coxa weights m_back(1),coxa(k) bind to {n} segments" for gait, n in PAPER_SEGMENTS.items()],
        "similar within {1,6,3}",
        "phase-shift: proposed ends with the lowest", "sensory-cut: proposed ends with the lowest",
        "phase-shift: self-sense fails", "phase-shift: circ-sense recovers", "sensory-cut: circ-sense fails",
        "walks the tripod gait", "ripple: walks poorly", "caterpillar: walks poorly",
        *[f"{gait}: steps cleanly, every leg 0.9-1.1 touch-downs per cycle" for gait in PAPER_SEGMENTS],
        *[f"{gait}: touch-down phase error to the {gait} pattern over the clean legs" for gait in PAPER_SEGMENTS],
    ]
    for claim in expected:
        assert any(claim in row for row in rows), claim
    for row in rows:
        assert row.rstrip().endswith(("| yes |", "| **no** |", "| n/a |")), row
    assert text.count("steps per cycle (legs 1..6): ") == 5  # per training, with R and the clean-leg error
    assert "compare.csv" in [p.name for p in out.iterdir()]
    for n in range(1, 10):
        assert f"figures/fig{n}" in text, n
        assert any(p.name.startswith(f"fig{n}") and p.suffix == ".png" for p in (out / "figures").iterdir())


def test_report_leads_with_the_answer(finished):
    import re

    from cpgctl.studies.reproduce import RECOMMENDED_RUN

    out, report = finished
    text = report.read_text()
    answer = text.split("## The answer", 1)[1].split("\n## ", 1)[0]
    assert text.index("## The answer") < text.index("## The paper's claims") and RECOMMENDED_RUN in answer
    rows = {line.split(" | ")[0][2:]: line for line in answer.splitlines()
            if line.startswith("| ") and not line.startswith("| claim")}
    for claim in ("final sensory overlap", "walks the tripod gait", "phase-shift: self-sense fails",
                  "sensory-cut: proposed ends with the lowest", "ripple: steps cleanly", "caterpillar: coxa weights"):
        (row,) = [r for c, r in rows.items() if claim in c]
        cells = row.rstrip(" |").split(" | ")[2:]
        assert len(cells) == 2 and all(re.match(r"\d+/1 \(", c) for c in cells), row  # held / run, both sides
    assert not any("just before t_shift" in c for c in rows)


def test_report_has_the_recommended_controller_section(finished):
    from cpgctl.studies.reproduce import RECOMMENDED
    from cpgctl.store.runfolder import read_attrs, run_of

    out, report = finished
    head, section = report.read_text().split("## Beyond the paper: the recommended controller", 1)
    assert "## The paper's claims" in head and f"configs/network/{RECOMMENDED}.yaml" in section
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| claim")]
    for claim in ("final sensory overlap", "walks the tripod gait", "phase-shift: self-sense fails",
                  "phase-shift: circ-sense recovers", "sensory-cut: proposed ends with the lowest"):
        assert any(claim in row and row.rstrip().endswith(("| yes |", "| **no** |")) for row in rows), claim
    assert "recommended/figures/fig8.png" in section and (out / "recommended" / "figures" / "fig8.png").is_file()
    for arch in ("proposed", "self-sense", "circ-sense"):
        net = run_of(read_attrs(out / "recommended" / f"tripod-{arch}-seed0" / "train.h5"))["network"]
        assert net["activation_threshold"] == 0.5 and net["motor_coupling"] == {"lambda1": 0.0, "lambda2": 0.3}
        paper = run_of(read_attrs(out / f"tripod-{arch}-seed0" / "train.h5"))["network"]
        assert paper["activation_threshold"] == 0.0 and paper["motor_coupling"]["lambda2"] is None  # the default


def test_report_shows_the_gaits_walked_by_the_designs(finished):
    from cpgctl.studies.reproduce import GAIT_DESIGNS

    out, report = finished
    section = report.read_text().split("## Beyond the paper: gaits that walk", 1)[1].split("\n## ", 1)[0]
    assert "### The gaits walked (seed 0)" in section
    for name in ("fig3", "fig4"):
        assert f"designs/figures/{name}.png" in section and (out / "designs" / "figures" / f"{name}.png").is_file()
    caption = (out / "designs" / "figures" / "fig3.txt").read_text()
    for gait, modulation, network in GAIT_DESIGNS:  # every design seed 0 walked in Fig. 3 and has its video
        folder = f"{gait}-phantomx-{modulation}-{network}-seed0"  # as 0.1 named it
        assert folder in caption and f"designs/{folder}/figures/walk.mp4" in section
        assert (out / "designs" / folder / "figures" / "walk.mp4").stat().st_size > 1000
    assert "tripod-proposed-seed0" in caption  # beside the paper's configs


def test_second_reproduce_does_no_simulation(finished, capfd):
    out, report = finished
    logs = sorted(out.glob("*/*.h5"))
    # 5 trainings; per tripod run a reference, the two scenarios, four extended and the robustness ones (issue 13)
    assert len(logs) == 5 + 3 * (7 + len(ROBUSTNESS))
    logs += sorted(out.glob("recommended/*/*.h5"))
    assert len(logs) == 5 + 3 * (7 + len(ROBUSTNESS)) + 3 * 4  # the recommended section: per architecture a training, reference, 2 scenarios
    logs += sorted(out.glob("designs/*/*.h5"))
    before = {p: p.stat().st_mtime_ns for p in logs}
    capfd.readouterr()
    reproduce(out, duration=TRAIN_S, eval_duration=EVAL_S, jobs=2)
    assert {p: p.stat().st_mtime_ns for p in logs} == before
    assert f"reproduce: nothing to simulate: {len(logs) - 6} logs complete" in capfd.readouterr().err  # no references


def test_reproduce_refuses_other_duration(finished):
    from cpgctl.engine.train import RunExists

    out, _ = finished
    with pytest.raises(RunExists, match="--force"):
        reproduce(out, duration=TRAIN_S + 1, eval_duration=EVAL_S, jobs=1)


def test_interrupted_reproduce_marks_logs_and_stops_workers(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    from cpgctl.store.log import read_status

    proc = subprocess.Popen(
        [sys.executable, "-m", "cpgctl", "reproduce", "--out", str(tmp_path), "--duration", "200",
         "--eval-duration", "100"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.time() + 60
    while len(list(tmp_path.glob("*/train.h5"))) < 2 and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err
    logs = list(tmp_path.glob("*/*.h5"))
    assert logs and all(read_status(p) in ("complete", "interrupted") for p in logs)
    assert any(read_status(p) == "interrupted" for p in logs)


def test_reproduce_redoes_a_training_that_is_not_what_its_folder_claims(tmp_path):
    from cpgctl.config import load_run
    from cpgctl.engine.train import train
    from cpgctl.store.runfolder import read_attrs
    from cpgctl.studies.reproduce import Training, check_kept
    from cpgctl.studies.sweep import train_batch_task

    folder = tmp_path / "tripod-proposed-seed0"
    train(load_run(gait="caterpillar", architecture="self-sense", duration=3.0), folder)
    run = load_run(gait="tripod", architecture="proposed", duration=3.0)
    check_kept([Training(run, folder, "full")])  # another run's log: not refused, redone
    (result,) = train_batch_task([(run.to_json(), str(folder))], None, "full")
    assert result["status"] == "complete" and not result["kept"]
    attrs = read_attrs(folder / "train.h5")
    assert (attrs["gait"], attrs["architecture"], attrs["seed"]) == ("tripod", "proposed", 0)
    (result,) = train_batch_task([(run.to_json(), str(folder))], None, "full")
    assert result["kept"]  # now it is what the folder claims
    with pytest.raises(RunExists, match="duration 3 s, not 4 s; use --force"):  # the folder's run, made otherwise
        check_kept([Training(load_run(gait="tripod", architecture="proposed", duration=4.0), folder, "full")])


def test_reproduce_redoes_scenario_logs_of_another_training(tmp_path):
    from cpgctl.config import load_run
    from cpgctl.engine.train import train
    from cpgctl.store.runfolder import read_attrs
    from cpgctl.studies.reproduce import ALL_SCENARIOS, scenario_configs
    from cpgctl.studies.sweep import folder_task

    folder = tmp_path / "tripod-proposed-seed0"
    train(load_run(duration=3.0), folder)
    scenarios = [[sc.model_dump(mode="json") for sc in scenario_configs(3.0, True)]]
    trained = {"status": "complete", "reason": None}
    folder_task(scenarios, str(folder), trained, None)
    train(load_run(duration=3.0, network="paper"), folder, force=True)  # retrained: a new train.h5
    (point,) = folder_task(scenarios, str(folder), trained, None)
    assert len(point["scenarios"]) == len(ALL_SCENARIOS) + len(ROBUSTNESS)  # a tripod folder
    assert not any(row.get("kept") for row in point["scenarios"])  # every one redone
    created = read_attrs(folder / "train.h5")["created"]
    assert all(read_attrs(folder / f"{name}.h5")["train_created"] == created for name in ALL_SCENARIOS)


def test_report_wall_time_counts_the_sections_beyond_the_paper(finished):
    """The report's wall time is the whole call's (issue 10: reproduce --seeds 20 is timed by it), with the
    runs' part (every section's, in the worker processes) and the paper's figures beside it; read back and ordered."""
    import re

    _, report = finished
    m = re.search(r"Wall time of this reproduction: ([0-9.]+) min \(([0-9.]+) min for the runs of every section "
                  r"in 2 processes, ([0-9.]+) min for the paper's figures and claims", report.read_text())
    assert m, "the report's wall-time line"
    assert float(m.group(1)) >= float(m.group(2)) + float(m.group(3)) - 0.2


def test_report_has_a_robustness_table(finished):
    """Issue 13: the report's robustness section tabulates the shipped scenarios run on each tripod architecture,
    each a speed retained (a number) and the falls, from the logs in the folders."""
    import re

    out, report = finished
    section = report.read_text().split("## Beyond the paper: robustness scenarios", 1)[1].split("\n## ", 1)[0]
    rows = {line.split("|")[1].strip(): line for line in section.splitlines() if line.startswith("| ")}
    assert set(ROBUSTNESS) <= set(rows), rows.keys()
    for name in ROBUSTNESS:
        cells = [c.strip() for c in rows[name].strip().strip("|").split("|")[1:]]
        assert len(cells) == 3 and all(re.fullmatch(r"-?[0-9.]+ \(\d/1 fell\)", c) for c in cells), rows[name]
        for arch in ("proposed", "self-sense", "circ-sense"):
            assert (out / f"tripod-{arch}-seed0" / f"{name}.h5").is_file() or \
                (out / f"tripod-{arch}-seed0" / f"{name}.diverged.h5").is_file()


def test_sections_beyond_the_paper_run_over_the_extra_seeds(tmp_path):
    """Issue 10: --seeds N runs the paper's claims over N seeds, the sections beyond the paper (600 s and robustness
    scenarios, gait designs, recommended controller) over the first --extra-seeds; the report says which, and its
    tables count the seeds that ran them."""
    import pandas as pd

    from cpgctl.studies.reproduce import ALL_SCENARIOS, GAIT_DESIGNS, SCENARIOS, design_folder, folder_of

    out = tmp_path / "out"
    report = reproduce(out, seeds=2, duration=TRAIN_S, eval_duration=EVAL_S, jobs=2, extra=1)
    text = report.read_text()
    assert "Seeds: 2 (0..1); the sections beyond the paper: 1 (0)." in text
    assert "min for the runs of every section in 2 processes" in text
    for seed, names in ((0, ALL_SCENARIOS + ROBUSTNESS), (1, SCENARIOS)):
        for arch in ("proposed", "self-sense", "circ-sense"):
            logs = {p.stem for p in folder_of(out, "tripod", arch, seed).glob("*.h5")} - {"train", "reference"}
            assert logs == set(names), (seed, arch, logs)
    assert (out / "recommended" / "tripod-proposed-seed0" / "phase-shift.h5").is_file()
    assert not (out / "recommended" / "tripod-proposed-seed1").exists()
    for gait, modulation, network in GAIT_DESIGNS:
        assert (design_folder(out, gait, modulation, network, 0) / "train.h5").is_file()
        assert not design_folder(out, gait, modulation, network, 1).exists()
    table = pd.read_csv(out / "compare.csv")
    paper = table["scenario_name"].isin(SCENARIOS)
    assert set(table[paper]["seed"]) == {0, 1} and set(table[~paper]["seed"]) == {0}
    assert "The paper's scenarios over seeds 2 (0..1), the others over 1 (0)." in text
    # the paper's claims over both seeds (a rate out of 2); the 600 s claims of one seed (holds: yes / no)
    paper_part, beyond = text.split("## Beyond the paper: synchronisation over 600 s", 1)
    assert any(f"| {k}/2 |" in paper_part for k in range(3))
    extended = beyond.split("\n## ", 1)[0]
    assert "/2 |" not in extended and ("| yes |" in extended or "| **no** |" in extended)


def test_forced_reproduce_simulates_each_run_once(finished, monkeypatch, capfd):
    """With --force the workers redo every run, each once; the sections drawn after them (gait designs,
    recommended controller) only read their logs: nothing is simulated in the main process."""
    import cpgctl.engine.evaluate
    import cpgctl.engine.train

    out, _ = finished
    # every log but the references: derived data, reused while their fingerprint holds (engine.reference)
    logs = [p for p in out.glob("**/*.h5") if "figures" not in p.parts and p.name != "reference.h5"]
    before = {p: p.stat().st_mtime_ns for p in logs}
    calls = []
    for module, name in ((cpgctl.engine.train, "train_many"), (cpgctl.engine.evaluate, "evaluate_many")):
        original = getattr(module, name)
        monkeypatch.setattr(module, name, lambda *a, _f=original, _n=name, **k: (calls.append(_n), _f(*a, **k))[1])
    capfd.readouterr()
    reproduce(out, duration=TRAIN_S, eval_duration=EVAL_S, jobs=2, force=True)
    assert calls == []
    assert all(p.stat().st_mtime_ns != before[p] for p in logs)
    assert f"reproduce: {len(logs)} runs simulated, 0 logs kept" in capfd.readouterr().err


def test_reproduce_on_a_scheduler_that_is_not_there_is_one_line(tmp_path):
    """`cpgctl reproduce --scheduler` runs its studies on that cluster; one that cannot be reached is one line, exit 2."""
    import socket

    from typer.testing import CliRunner

    from cpgctl.cli.app import app

    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    res = CliRunner().invoke(app, ["reproduce", "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / "o"),
                                   "--duration", "3"])
    assert res.exit_code == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert f"--scheduler tcp://127.0.0.1:{port}: cannot connect" in res.stderr
    assert not list((tmp_path / "o").glob("*/*.h5"))


def test_a_fallen_scenario_is_a_result_in_the_recommended_section(finished, tmp_path):
    """A robot that fell in a scenario (its log `<name>.diverged.h5`, final error NaN) is a result: the recommended
    section counts it as the highest error and says how many fell, instead of stopping the report at the missing
    `<name>.h5` (seen in `reproduce --seeds 20`: self-sense's sensory cut falls on seeds 1 and 3)."""
    import json
    import shutil

    import h5py

    from cpgctl.studies.reproduce import add_recommended_section

    out, _ = finished
    copy = tmp_path / "out"
    shutil.copytree(out / "recommended", copy / "recommended")
    log = copy / "recommended" / "tripod-self-sense-seed0" / "sensory-cut.h5"
    with h5py.File(log, "r+") as f:
        summary = json.loads(f.attrs["summary"])
        summary.update(final_error=float("nan"), status="diverged")
        f.attrs["summary"], f.attrs["status"] = json.dumps(summary), "diverged"
    log.rename(log.with_name("sensory-cut.diverged.h5"))
    report = tmp_path / "report.md"
    report.write_text("")
    (claims,) = add_recommended_section(copy, report, 1)
    text = report.read_text()
    (row,) = [line for line in text.splitlines() if line.startswith("sensory-cut ")]
    assert "(1 fell)" in row and "nan" not in row, row
    (lowest,) = [c for c in claims if c.claim.startswith("sensory-cut: proposed ends with the lowest")]
    assert "self-sense" not in lowest.unit  # the fallen run is not the lowest
