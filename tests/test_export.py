"""cpgctl export / cpgctl.export: a run folder's logs as netCDF, Parquet or CSV, never replacing a file without --force."""

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from typer.testing import CliRunner

import cpgctl
from cpgctl.cli.app import app


@pytest.fixture(scope="module")
def run(tmp_path_factory):  # its own: a compact log (no sensors/x, the tables' columns), not the shared full one
    folder = tmp_path_factory.mktemp("export") / "run"
    assert cpgctl.train(seed=0, duration=3, out=folder, progress=False, log="compact").status == "complete"
    cpgctl.evaluate(folder, "phase-shift", t_shift=1.5, duration=3, progress=False)
    return cpgctl.open_run(folder)


def test_netcdf_round_trip(run, tmp_path):
    written = cpgctl.export(run, tmp_path)
    assert written == [tmp_path / f"{name}.nc" for name in ("phase-shift", "reference", "train")]
    for name in ("train", "phase-shift"):
        ours = run[name]
        with xr.open_dataset(tmp_path / f"{name}.nc", engine="h5netcdf") as back:
            assert set(back.data_vars) == set(ours.data_vars) and dict(back.sizes) == dict(ours.sizes)
            for var in ours.data_vars:
                assert back[var].dims == ours[var].dims
                np.testing.assert_array_equal(back[var].values, ours[var].values.astype(back[var].dtype))
            assert list(back.joint.values) == list(ours.joint.values)
            assert back.attrs["config"] == ours.attrs["config"] and back.attrs["status"] == "complete"
    with xr.open_dataset(tmp_path / "phase-shift.nc", engine="h5netcdf") as back:
        assert back.attrs["onset"] == 1.5 and back.attrs["train_mjcf_matches"] == 1
        assert back.sensory_rbf_a.dtype == np.float32  # netCDF has no float16


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_tables_have_a_column_per_element(run, tmp_path, fmt):
    written = cpgctl.export(run, tmp_path, fmt=fmt, names=["train"])
    assert written == [tmp_path / f"train.time.{fmt}", tmp_path / f"train.weight_time.{fmt}", tmp_path / "train.attrs.json"]
    read = pd.read_csv if fmt == "csv" else pd.read_parquet
    steps, weights = read(written[0]), read(written[1])
    ds = run.train
    assert len(steps) == ds.sizes["time"] and list(steps.columns[:2]) == ["time", "control_p[coxa(1)]"]
    np.testing.assert_allclose(steps["time"], ds.time.values)
    np.testing.assert_allclose(steps["control_p[femur(6)]"], ds.control_p.sel(joint="femur(6)").values)
    np.testing.assert_allclose(steps["sensory_cpg_y[back(2),v2]"], ds.sensory_cpg_y.sel(sensor="back(2)", cpg_state="v2"),
                               rtol=1e-6)
    np.testing.assert_allclose(steps["robot_contact[3]"], ds.robot_contact.sel(leg=3))
    assert "sensors_x[touch(1)]" not in steps  # a compact log has no sensors/x
    assert len(weights) == ds.sizes["weight_time"] and weights.shape[1] == 2 + 18 * 12 * 4 + 2 * 12 * 4
    np.testing.assert_array_equal(weights["weight_step"], ds.weight_step.values)
    attrs = json.loads(written[2].read_text())
    assert attrs["kind"] == "train" and attrs["seed"] == 0 and json.loads(attrs["config"])["gait"]["name"] == "tripod"


def test_no_overwrite_without_force(run, tmp_path):
    first = cpgctl.export(run, tmp_path, names=["phase-shift"])
    before = first[0].stat().st_mtime_ns
    with pytest.raises(cpgctl.CpgctlError, match=r"phase-shift.nc exists; use --force to replace it"):
        cpgctl.export(run, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["phase-shift.nc"]  # not even the other logs
    assert first[0].stat().st_mtime_ns == before
    assert cpgctl.export(run, tmp_path, force=True)[0] == first[0]
    assert first[0].stat().st_mtime_ns != before


def test_cli_export_and_its_mistakes(run, tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["export", str(run.folder), "--out", str(tmp_path / "out"), "--name", "reference"])
    assert res.exit_code == 0, res.output
    assert res.stdout.strip() == f"wrote {tmp_path / 'out' / 'reference.nc'}"
    res = runner.invoke(app, ["export", str(run.folder), "--out", str(tmp_path / "out"), "--name", "reference"])
    assert res.exit_code == 2 and res.stderr.strip() == f"error: {tmp_path / 'out' / 'reference.nc'} exists; use --force to replace it"
    (tmp_path / "file").write_text("x")
    for args, line in (
        (["--format", "xls"], "error: --format: must be one of netcdf, parquet, csv, got 'xls'"),
        (["--name", "sensory-cut"], f"error: {run.folder / 'sensory-cut.h5'}: no such log (logs in {run.folder}: "
                                    "phase-shift, reference, train)"),
        (["--out", str(tmp_path / "file")], f"error: {tmp_path / 'file'}: is a file, not a folder (--out: the folder "
                                            "to export into)"),
    ):
        res = runner.invoke(app, ["export", str(run.folder), *args])
        assert res.exit_code == 2 and res.stderr.strip() == line, res.output
    assert not (run.folder / "export").exists()
    res = runner.invoke(app, ["export", str(tmp_path / "nope")])
    assert res.exit_code == 2 and res.stderr.strip() == f"error: {tmp_path / 'nope'}: no such run folder"
