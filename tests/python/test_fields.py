"""Issue 35 from Python and the command line: a run's coarse-grained fields as
arrays (dragdem.Fields), and `dragdem fields` (void.csv and the maps), both
measuring the void with the one C++ definition the run's summary uses."""
import csv

import numpy as np
import pytest

import dragdem
from conftest import run_cli

FIELDS = ["fields.every=4", "fields.x_min=-5", "fields.x_max=5", "fields.y_min=-4", "fields.y_max=4",
          "intruder.travel=1"]


@pytest.fixture(scope="module")
def fields_run(tiny_toml, tmp_path_factory):
    out = tmp_path_factory.mktemp("fields") / "run"
    return dragdem.run(dragdem.load_config(tiny_toml, FIELDS), output=out)


def test_the_fields_are_arrays_of_the_grid(fields_run):
    f = fields_run.fields
    meta = fields_run.summary["fields"]
    assert f.shape == (meta["grid"]["ny"], meta["grid"]["nx"]) == (17, 21)
    assert f["packing"].shape == f.shape and f.error("packing").shape == f.shape
    np.testing.assert_array_equal(f.x, np.linspace(-5, 5, 21))
    np.testing.assert_array_equal(f.y, np.linspace(-4, 4, 17))
    # Row-major with x fastest, as fields.csv lists them.
    assert f["packing"][3, 7] == f.frame["packing"][3 * 21 + 7]
    assert "pressure" in f.names and "packing_err" not in f.names
    assert f.outline.shape[1] == 2
    with pytest.raises(KeyError, match="no such field"):
        f["nonsense"]


def test_the_void_is_the_summarys_read_back_from_the_files(fields_run, cli, tmp_path):
    at_end = fields_run.summary["fields"]["void"]
    assert 0 < at_end["bulk_packing"] < 0.95
    # fields.csv keeps 8 digits: the same points, the same numbers to 1e-7.
    again = fields_run.fields.void()
    assert again.keys() == at_end.keys()
    for k, v in at_end.items():
        assert again[k] == (v if v is None or isinstance(v, int) else pytest.approx(v, rel=1e-7)), k
    assert fields_run.fields.void(0.9)["points"] >= at_end["points"]
    out = tmp_path / "maps"
    r = run_cli(cli, "fields", fields_run.dir, "-o", out, "--no-maps")
    assert "void.csv" in r.stdout
    with open(out / "void.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["run"] == "run" and row["shape"] == "S3"
    assert float(row["area"]) == pytest.approx(at_end["area"], rel=1e-7, abs=0)
    assert float(row["bulk_packing"]) == pytest.approx(at_end["bulk_packing"], rel=1e-7)
    assert not (out / "run.png").exists()


def test_the_command_draws_the_maps(fields_run, cli, tmp_path):
    pytest.importorskip("matplotlib")
    r = run_cli(cli, "fields", str(fields_run.dir) + "/")
    maps = fields_run.dir / "fields-maps"
    assert (maps / "void.csv").exists()
    assert (maps / "run.png").stat().st_size > 5000 and (maps / "run.pdf").exists()
    assert str(maps / "run.png") in r.stdout


def test_a_run_without_fields_is_refused_by_name(tiny_toml, cli, tmp_path):
    plain = dragdem.run(tiny_toml, output=tmp_path / "plain")
    with pytest.raises(dragdem.Error, match=r"summary.json: the run has no coarse-grained fields.*\[fields\] every"):
        plain.fields
    r = run_cli(cli, "fields", plain.dir, "--no-maps", check=False)
    assert r.returncode == 1
    assert "summary.json: the run has no coarse-grained fields" in r.stderr
    assert not (plain.dir / "fields-maps" / "void.csv").exists()
    r = run_cli(cli, "fields", tmp_path / "nowhere", "--no-maps", check=False)
    assert r.returncode == 1 and "not a finished run directory" in r.stderr
    r = run_cli(cli, "fields", plain.dir, plain.dir, check=False)
    assert r.returncode == 1 and "several runs need -o" in r.stderr


def test_the_share_is_checked(fields_run, cli):
    with pytest.raises(dragdem.Error, match=r"void share 1\.5: expected a share of the bulk packing in \(0, 1\)"):
        fields_run.fields.void(1.5)
    r = run_cli(cli, "fields", fields_run.dir, "--void", "1.5", "--no-maps", check=False)
    assert r.returncode == 1 and "--void" in r.stderr
