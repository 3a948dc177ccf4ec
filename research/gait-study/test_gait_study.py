"""The gait study (research/gait-study): its driver at reduced size, its variant names, and its leftover configs
(not shipped) against the shipped designs at reduced duration."""

from pathlib import Path

import numpy as np
import pytest

import cpgctl
from cpgctl.config import load

CONFIGS = Path(__file__).resolve().parent / "configs"


@pytest.fixture(scope="module")
def study(driver):
    return driver("gait-study", "gait_study")


def test_gait_study_driver_trains_and_tabulates_at_reduced_size(study, tmp_path):
    """`gait_study.py train` of two variants, one seed, 3 s, then `table`: one Markdown row per run folder, with
    the summary's numbers finite and plausible for so short a run."""
    out, table = tmp_path / "study", tmp_path / "table.md"
    study.main(["train", "tripod", "tripod_kf0.6_rf0", "--seeds", "0", "--duration", "3", "--out", str(out)])
    assert sorted(p.name for p in out.iterdir()) == ["tripod-seed0", "tripod_kf0.6_rf0-seed0"]
    study.main(["table", "--out", str(out), "--markdown", str(table)])
    lines = table.read_text().splitlines()
    assert lines[0] == "| " + " | ".join(study.COLUMNS) + " |" and len(lines) == 4
    for folder in sorted(out.iterdir()):
        row = study.row(folder)
        assert row["seed"] == 0 and 0 <= row["clean_legs"] <= 6 and len(row["steps"].split("/")) == 6
        numbers = [row[c] for c in ("net_cm_s", "fwd_cm_s", "straight", "roll", "pitch", "ov_sens", "ov_e", "ov_f")]
        assert np.isfinite(numbers).all() and abs(row["net_cm_s"]) < 30 and row["roll"] < 45 and row["pitch"] < 45
        assert all(0 <= row[c] <= 1 for c in ("ov_sens", "ov_e", "ov_f"))
    # a variant naming a study config (not shipped) resolves it from configs/
    v = study.parse_variant("caterpillar-middle-brake+phantomx-coxa-stance-ends_ms0.5")
    assert v["gait"] == str(CONFIGS / "gait" / "caterpillar-middle-brake.yaml")
    assert v["modulation_file"] == str(CONFIGS / "modulation" / "coxa-stance-ends.yaml")


def test_study_leftovers_are_not_shipped_and_still_validate():
    from cpgctl.config import shipped

    for part, names in (("gait", ["caterpillar-middle-brake"]),
                        ("modulation", ["femur-peak-search", "coxa-stance-ends"])):
        for name in names:
            assert name not in shipped(part)
            assert load(part, CONFIGS / part / f"{name}.yaml").name == name


def test_study_variant_names_say_what_they_change(study):
    from cpgctl.studies.reproduce import paper_gait as paper_gait_of

    v = study.parse_variant("ripple_e40_kf0.8_tc0.008_lf0.67")
    assert v == {"gait": "ripple", "over": {"network": {"eps_motor": 40.0},
                                            "modulation": {"kappa": {"femur": 0.8}, "theta2_coxa": 0.008},
                                            "gait": {"lift_fraction": 0.67}}}
    run = study.variant_run("tripod_kf0.6_rf0", 3, 50.0)
    design = load("modulation", "femur-peak")  # the shipped tripod design is that variant (tripod_kf0.6_rf0)
    assert run.modulation.model_copy(update={"name": design.name}) == design and run.training.seed == 3
    ripple = load("modulation", CONFIGS / "modulation" / "femur-peak-search.yaml")  # and the earlier closest ripple is ripple_kf0.8_rf0_sr0.3
    assert study.variant_run("ripple_kf0.8_rf0_sr0.3", 0, 50.0).modulation.model_copy(update={"name": ripple.name}) == ripple
    # the shipped ripple design (modulation and gait files) is ripple_kf0.8_rf0_sr0.3_st0.5_pc1_gc1.5_rl0.2
    run = study.variant_run("ripple_kf0.8_rf0_sr0.3_st0.5_pc1_gc1.5_rl0.2", 0, 50.0)
    modulation, gait = load("modulation", "coxa-stance"), load("gait", "ripple-short-retraction")
    assert run.modulation.model_copy(update={"name": modulation.name}) == modulation
    assert run.gait.model_copy(update={"name": gait.name}) == gait
    assert paper_gait_of(gait.name) == "ripple"
    # the shipped caterpillar design is caterpillar+phantomx-coxa-stance-ends_mes0_mee0.15_rs-0.15_w0.32_ms2
    run = study.variant_run("caterpillar+phantomx-coxa-stance-ends_mes0_mee0.15_rs-0.15_w0.32_ms2", 0, 50.0)
    modulation = load("modulation", "coxa-stance-ends-middle-sweep")
    gait = load("gait", "caterpillar-middle-early-retraction")
    assert run.modulation.model_copy(update={"name": modulation.name}) == modulation
    assert run.gait.model_copy(update={"name": gait.name}) == gait
    with pytest.raises(SystemExit, match="unknown token"):
        study.parse_variant("tripod_zz1")


def test_coxa_stance_reflex_moves_the_ripples_protraction_into_the_air(tmp_path):
    """30 s trainings (reduced from the study's 400 s): with the shipped slow ripple's modulation most of the coxa's
    protraction happens with the foot on the ground (the near-sinusoid of eq. 6 drags it forward: 0.70 measured);
    with the modulation coxa-stance the protraction is cut by touch and happens in the air (0.25 measured, the rest
    is contact chatter at touch-down). research/gait-study/README.md §5."""
    import h5py


    share = {}
    for gait, modulation in (("ripple", CONFIGS / "modulation" / "femur-peak-search.yaml"),
                             ("ripple-short-retraction", "coxa-stance")):
        folder = tmp_path / Path(modulation).stem
        cpgctl.train_many([(cpgctl.load_config(gait=gait, modulation=modulation, seed=0, duration=30.0), folder)],
                          log="summary", nthread=1, progress=False)
        with h5py.File(folder / "train.h5") as f:
            time, p, contact = f["time"][:], f["control/p"][:, :6], f["robot/contact"][:]
        keep = time >= 10.0
        protraction = np.clip(-np.diff(p[keep], axis=0), 0.0, None)  # coxa p falls: protraction (sigma_f < 0)
        share[Path(modulation).stem] = protraction[contact[keep][:-1] > 0].sum() / protraction.sum()
    assert share["femur-peak-search"] > 0.5
    assert share["coxa-stance"] < 0.35


def test_caterpillar_design_pushes_with_its_middle_legs_on_the_ground_and_walks_forward(tmp_path):
    """30 s trainings (reduced from the study's 400 s), last 20 s: the earlier closest caterpillar (middle legs
    retracting in the air, braking on the ground) retracts its middle coxae on the ground for only about half of
    their retraction (0.54 measured) and drifts backward (-0.27 cm/s over the last 10 s); the design
    (caterpillar-middle-early-retraction, modulation coxa-stance-ends-middle-sweep) retracts them right after
    touch-down, on the ground (0.94), and walks forward (3.8 cm/s). research/gait-study/README.md §7."""
    import h5py

    from cpgctl.analysis.metrics import forward_speed
    from cpgctl.studies.reproduce import GAIT_DESIGNS

    design = ("caterpillar-middle-early-retraction", "coxa-stance-ends-middle-sweep")
    assert design + ("paper",) in GAIT_DESIGNS
    share, speed = {}, {}
    brake = (str(CONFIGS / "gait" / "caterpillar-middle-brake.yaml"),
             str(CONFIGS / "modulation" / "coxa-stance-ends.yaml"))
    for gait, modulation in (brake, design):
        folder = tmp_path / Path(modulation).stem
        cpgctl.train_many([(cpgctl.load_config(gait=gait, modulation=modulation, seed=0, duration=30.0), folder)],
                          log="summary", nthread=1, progress=False)
        with h5py.File(folder / "train.h5") as f:
            time, p, contact = f["time"][:], f["control/p"][:, 4:6], f["robot/contact"][:, 4:6]
            base, quat = f["robot/base_pos"][:], f["robot/quat"][:]
        keep = time >= 10.0
        retraction = np.clip(np.diff(p[keep], axis=0), 0.0, None)  # coxa p rises: retraction (sigma_e > 0)
        share[Path(gait).stem] = retraction[contact[keep][:-1] > 0].sum() / retraction.sum()
        w, x, y, z = quat.T
        yaw = np.degrees(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
        speed[Path(gait).stem] = forward_speed(base, yaw, time, 10.0)
    assert share["caterpillar-middle-brake"] < 0.7 and share[design[0]] > 0.85
    assert speed["caterpillar-middle-brake"] < 0.0 < 0.02 < speed[design[0]]
