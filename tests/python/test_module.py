"""The Python module against the command line: the same run, bit for bit;
an engine stepped from Python against the command line's final checkpoint;
arrays, errors, and Ctrl-C with its checkpoint and resume."""
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import dragdem
from conftest import TINY, run_cli

ARRAYS = ["x", "y", "vx", "vy", "omega", "fx", "fy", "torque", "radius", "mass", "id", "role"]


def read_bytes(p):
    return p.read_bytes()


# --- configurations ----------------------------------------------------------

def test_config_round_trip_and_values(tiny_toml, cli):
    c = dragdem.load_config(tiny_toml, ["intruder.velocity=3"])
    d = c.to_dict()
    assert d["bed"]["grains"] == 60
    assert d["intruder"]["velocity"] == 3.0
    assert c.get("material.kn") == d["material"]["kn"]
    # Every resolved value: the same text `dragdem config` prints.
    shown = run_cli(cli, "config", tiny_toml, "--set", "intruder.velocity=3").stdout
    assert c.to_toml() == shown
    assert dragdem.Config().get("bed.grains") == 1200
    c2 = c.with_overrides("bed.width=14")
    assert c2.get("bed.width") == 14 and c.get("bed.width") == 12


@pytest.mark.parametrize("sets", [["intruder.velocty=1"], ["material.mu=-1"], ["bed.grains=abc"],
                                  ["nosuchsection.key=1"], ["intruder.velocity"]])
def test_bad_key_raises_the_cli_message(tiny_toml, cli, sets):
    r = run_cli(cli, "run", tiny_toml, *sum((["--set", s] for s in sets), []), "-q", check=False)
    assert r.returncode == 1
    prefix = "dragdem: error: "
    assert r.stderr.startswith(prefix)
    with pytest.raises(dragdem.Error) as e:
        dragdem.load_config(tiny_toml, sets)
    assert str(e.value) == r.stderr[len(prefix):].rstrip("\n")


def test_bad_file_raises_the_cli_message(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("travel = 0.2", "travle = 0.2"))
    r = run_cli(cli, "run", bad, "-q", check=False)
    with pytest.raises(dragdem.Error) as e:
        dragdem.Config.load(str(bad))
    assert str(e.value) == r.stderr[len("dragdem: error: "):].rstrip("\n")
    assert isinstance(e.value, Exception)


# --- a run --------------------------------------------------------------------

def test_run_is_the_command_lines_bit_for_bit(tiny_toml, cli_run, tmp_path):
    calls = []
    r = dragdem.run(tiny_toml, output=tmp_path / "py", threads=1, progress=calls.append)
    for name in ["series.csv", "profile_theta.csv"]:
        assert read_bytes(r.dir / name) == read_bytes(cli_run / name), name
    assert r.config.with_overrides(f"run.output={cli_run}").to_toml() == (cli_run / "config.toml").read_text()
    cli_summary = json.loads((cli_run / "summary.json").read_text())
    assert r.summary["means"] == cli_summary["means"]
    assert r.summary["steps"] == cli_summary["steps"] and r.summary["status"] == "ok"
    assert r.summary == json.loads((r.dir / "summary.json").read_text())
    # The DataFrames hold the files' doubles exactly.
    assert list(r.series.columns) == ["t", "x", "F_D", "F_L", "torque", "N"]
    assert len(r.series) == r.summary["samples"]
    assert list(r.profile.columns)[:3] == ["theta_lo", "theta_hi", "theta"]
    opened = dragdem.open_run(cli_run)
    assert opened.series.equals(r.series) and opened.profile.equals(r.profile)
    assert opened.means().loc["F_D", "mean"] == cli_summary["means"]["F_D"]["mean"]
    # At least the final call, with the whole drag done.
    assert calls and calls[-1].step == calls[-1].total_steps == cli_summary["steps"]


def test_run_refuses_as_the_command_line_does(tiny_toml, cli_run, cli):
    r = run_cli(cli, "run", tiny_toml, "-o", cli_run, "-q", check=False)
    with pytest.raises(dragdem.Error) as e:
        dragdem.run(tiny_toml, output=cli_run)
    assert str(e.value) == r.stderr[len("dragdem: error: "):].rstrip("\n")


# --- the engine ---------------------------------------------------------------

def test_engine_stepped_from_python_is_the_cli_checkpoint(tiny_toml, cli_run):
    summary = json.loads((cli_run / "summary.json").read_text())
    e = dragdem.Engine.from_config(dragdem.load_config(tiny_toml))
    e.step(summary["steps"])
    assert e.drag_steps == summary["steps"]
    ck = dragdem.read_checkpoint(cli_run / "final.ckpt")
    assert e.step_count == ck["step"] and e.dt == ck["dt"] and e.box_width == ck["box_width"]
    for name in ARRAYS:
        assert np.array_equal(getattr(e, name), ck[name]), name
    # The force the run sampled at its last step.
    last = dragdem.open_run(cli_run).series.iloc[-1]
    f = e.intruder_force()
    for key in ["t", "x", "F_D", "F_L", "torque", "N"]:  # series.csv has 10 significant digits
        assert f[key] == pytest.approx(last[key], rel=1e-9, abs=1e-12), key
    assert len(e.intruder_contacts()) == f["N"]


def test_engine_arrays_are_read_only_views(tiny_toml):
    e = dragdem.Engine.from_config(dragdem.load_config(tiny_toml))
    n = e.size
    for name in ARRAYS:
        a = getattr(e, name)
        assert a.shape == (n,), name
        assert a.dtype == {"id": np.uint32, "role": np.uint8}.get(name, np.float64), name
        assert not a.flags.writeable and not a.flags.owndata, name
        with pytest.raises(ValueError):
            a[0] = 0
    roles = e.role
    assert np.count_nonzero(roles == 0) == 60
    assert np.count_nonzero(roles == 1) > 0 and np.count_nonzero(roles == 2) > 0
    assert np.array_equal(np.sort(e.id), np.arange(n, dtype=np.uint32))
    grains = roles == 0
    assert np.all((e.radius[grains] >= 0.45) & (e.radius[grains] <= 0.55))
    assert np.all((e.x >= 0) & (e.x < e.box_width))
    assert np.allclose(e.mass[grains], np.pi * e.radius[grains] ** 2)
    # A view, not a copy: it follows the engine (and keeps it alive).
    x, vx = e.x, e.vx
    before = x.copy()
    e.step(50)
    assert not np.array_equal(before, x) and np.shares_memory(x, e.x)
    del e
    assert np.all(np.isfinite(vx))


def test_engine_checkpoint_continues_exactly(tiny_toml, tmp_path):
    e = dragdem.Engine.from_config(dragdem.load_config(tiny_toml))
    e.step(100)
    e.save_checkpoint(str(tmp_path / "e.ckpt"))
    f = dragdem.Engine.from_checkpoint(str(tmp_path / "e.ckpt"), e.config)
    assert f.drag_steps == 100 and f.meta["kind"] == "engine"
    e.step(200)
    f.step(200)
    for name in ARRAYS:
        assert np.array_equal(getattr(e, name), getattr(f, name)), name
    c = f.contacts()
    assert len(c["id_a"]) > 0 and np.all(c["id_a"] < c["id_b"])


# --- Ctrl-C -------------------------------------------------------------------

INTERRUPTED = textwrap.dedent("""
    import os, signal, sys
    import dragdem
    calls = []
    def progress(p):
        calls.append(p.step)
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)
    try:
        dragdem.run(sys.argv[1], output=sys.argv[2], progress=progress, callback_every=0)
    except KeyboardInterrupt as e:
        print(e, file=sys.stderr)
        sys.exit(130)
    sys.exit(0)
""")


def test_keyboard_interrupt_leaves_a_checkpoint_that_resumes_byte_identically(tiny_toml, cli_run, cli, tmp_path):
    out = tmp_path / "stopped"
    r = subprocess.run([sys.executable, "-c", INTERRUPTED, str(tiny_toml), str(out)], capture_output=True, text=True,
                       timeout=120, env=os.environ)
    assert r.returncode == 130, r.stderr
    assert "interrupted at step" in r.stderr and "--resume" in r.stderr
    assert (out / "checkpoint.ckpt").exists()
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    by_cli = tmp_path / "by-cli"
    shutil.copytree(out, by_cli)
    resumed = dragdem.run(resume=out)
    run_cli(cli, "run", "--resume", by_cli, "-q")
    straight = read_bytes(cli_run / "series.csv")
    assert read_bytes(out / "series.csv") == straight
    assert read_bytes(by_cli / "series.csv") == straight
    assert resumed.summary["means"] == json.loads((cli_run / "summary.json").read_text())["means"]
    assert not (out / "checkpoint.ckpt").exists() and (out / "final.ckpt").exists()


def test_progress_exception_stops_the_run_and_is_raised(tiny_toml, tmp_path):
    def progress(p):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        dragdem.run(tiny_toml, output=tmp_path / "r", progress=progress, callback_every=0)
    assert (tmp_path / "r" / "checkpoint.ckpt").exists()
    # The stop request does not leak into the next run.
    assert dragdem.run(tiny_toml, output=tmp_path / "r2").summary["status"] == "ok"


# --- campaigns ----------------------------------------------------------------

def test_campaign_cases_and_tables(cli_run, tmp_path):
    db = tmp_path / "campaign.sqlite"
    means = json.loads((cli_run / "summary.json").read_text())["means"]
    con = sqlite3.connect(db)
    con.executescript("""
        CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
        CREATE TABLE cases(id INTEGER PRIMARY KEY, series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL,
          velocity REAL NOT NULL, depth REAL NOT NULL, replica INTEGER NOT NULL, status TEXT NOT NULL, dir TEXT NOT NULL,
          attempts INTEGER NOT NULL DEFAULT 0, error TEXT, started REAL, finished REAL, wall_seconds REAL, summary TEXT,
          F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, depth_achieved REAL, steady INTEGER);
        INSERT INTO meta VALUES('name', 'py');
    """)
    rows = []
    for k, v in enumerate([1.0, 2.0, 4.0, 8.0]):
        rows.append((k + 1, "velocity", "S3", 0.5, v, 2.0, 0, "done", "run", 1.5 * v + means["F_D"]["mean"], 0.1,
                     0.2, 0.01, 5.0, 0.1, 2.0, 1))
    rows.append((9, "velocity", "S3", 0.5, 16.0, 2.0, 0, "pending", "none", None, None, None, None, None, None, None,
                 None))
    con.executemany("INSERT INTO cases(id, series, shape, mu, velocity, depth, replica, status, dir, F_D, F_D_err, F_L, "
                    "F_L_err, N, N_err, depth_achieved, steady) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", rows)
    con.commit()
    con.close()
    shutil.copytree(cli_run, tmp_path / "run")
    camp = dragdem.open_campaign(db)
    cases = camp.cases
    assert len(cases) == 5 and len(camp.done) == 4
    assert list(cases["velocity"][:4]) == [1.0, 2.0, 4.0, 8.0]
    assert cases.loc[0, "F_D"] == 1.5 + means["F_D"]["mean"]
    tables = camp.tables(tmp_path / "tables")
    assert tables, "analyze wrote no CSV table"
    assert all(len(t.columns) > 0 for t in tables.values())
