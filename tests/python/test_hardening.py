"""Issue 34's classes from Python: the command line's rules for writing
files, one engine shared by threads, one run's stop, and the argument and
configuration checks the command line makes."""
import json
import os
import random
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import dragdem
from conftest import run_cli


def test_save_checkpoint_replaces_a_file_only_with_force(tiny_toml, tmp_path):
    e = dragdem.Engine.from_config(dragdem.load_config(tiny_toml))
    target = tmp_path / "mine.txt"
    target.write_text("a user's file\n")
    with pytest.raises(dragdem.Error, match="exists: refusing to replace it.*force=True"):
        e.save_checkpoint(str(target))
    assert target.read_text() == "a user's file\n"
    e.save_checkpoint(str(target), force=True)
    assert dragdem.read_checkpoint(str(target))["meta"]["kind"] == "engine"


# --- one engine, several threads (defect 1) ------------------------------------

def _engine(tiny_toml):
    return dragdem.Engine.from_config(dragdem.load_config(tiny_toml))


def test_two_threads_stepping_one_engine_take_turns(tiny_toml):
    e = _engine(tiny_toml)
    solo = _engine(tiny_toml)
    start = e.step_count
    threads = [threading.Thread(target=e.step, args=(300,)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    solo.step(600)
    assert e.step_count == start + 600
    # Serialised calls are the same steps, one after the other: the same state as one thread's.
    for name in ["x", "y", "vx", "vy", "omega"]:
        assert np.array_equal(getattr(e, name), getattr(solo, name)), name


def test_every_engine_method_from_several_threads_at_random(tiny_toml, tmp_path):
    """A stress test: four threads call every method of one engine at random
    for about three seconds (at most 4000 steps each); nothing crashes,
    nothing turns NaN, every step is counted once."""
    e = _engine(tiny_toml)
    start = e.step_count
    steps = [0] * 4
    errors = []
    calls = [
        lambda k: e.intruder_force(), lambda k: e.contacts(), lambda k: e.intruder_contacts(),
        lambda k: e.kinetic_energy(), lambda k: (e.x.sum(), e.vy.max(), e.id[0], e.role[-1]),
        lambda k: (e.step_count, e.drag_steps, e.time, e.dt, e.box_width, e.size, e.meta, e.config),
        lambda k: e.set_intruder_velocity(2.0),
        lambda k: e.save_checkpoint(str(tmp_path / f"t{k}.ckpt"), force=True),
    ]

    # The steps are capped so that a fast machine does not drive the tiny bed
    # into a physical failure (CI met an overlap error at step 160212); the
    # test is about serialised calls, not about the scene surviving any length.
    step_budget = 4000

    def worker(k):
        rng = random.Random(k)
        deadline = time.monotonic() + 3
        try:
            while time.monotonic() < deadline:
                if rng.random() < 0.3 and steps[k] < step_budget:
                    n = rng.randrange(1, 40)
                    e.step(n)
                    steps[k] += n
                else:
                    rng.choice(calls)(k)
        except Exception as exc:  # noqa: BLE001 - the test reports whatever a thread met
            errors.append(repr(exc))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert e.step_count == start + sum(steps)
    assert np.all(np.isfinite(e.x)) and np.all(np.isfinite(e.vx))
    f = dragdem.Engine.from_checkpoint(str(tmp_path / "t0.ckpt"), e.config)
    assert f.size == e.size


# --- an engine after a simulation error (defect 14) -----------------------------

def test_an_engine_stops_for_good_after_a_simulation_error(tiny_toml, tmp_path):
    e = _engine(tiny_toml)
    for bad in [float("nan"), float("inf"), -1e9]:
        with pytest.raises(dragdem.Error, match="set_intruder_velocity: vx"):
            e.set_intruder_velocity(bad)
    with pytest.raises(dragdem.Error, match="vy"):
        e.set_intruder_velocity(1.0, float("nan"))
    e.set_intruder_velocity(1000.0)  # far faster than dt was chosen for: the guards trip
    with pytest.raises(dragdem.SimulationError):
        e.step(100000)
    for call in [lambda: e.step(1), lambda: e.save_checkpoint(str(tmp_path / "nan.ckpt")),
                 lambda: e.set_intruder_velocity(2.0)]:
        with pytest.raises(dragdem.Error, match="stopped with a simulation error and cannot go on"):
            call()
    assert not (tmp_path / "nan.ckpt").exists()
    e.intruder_force()  # its state can still be looked at
    with pytest.raises(dragdem.Error, match="n = -1"):
        _engine(tiny_toml).step(-1)


# --- one run's stop (defect 7) -------------------------------------------------

def test_one_runs_stop_stops_that_run_only(tiny_toml, tmp_path):
    results = {}
    started = threading.Barrier(2)

    def stopping():
        def progress(p):
            raise RuntimeError("this run only")
        try:
            started.wait()
            dragdem.run(tiny_toml, output=tmp_path / "a", progress=progress, callback_every=0)
        except Exception as exc:  # noqa: BLE001
            results["a"] = exc

    def going_on():
        seen = []
        started.wait()
        results["b"] = dragdem.run(tiny_toml, output=tmp_path / "b", progress=lambda p: seen.append(p.step),
                                   callback_every=0, bed=None)
        results["b_calls"] = len(seen)

    cfg = tiny_toml.read_text().replace("travel = 0.2", "travel = 1.0")
    long = tmp_path / "long.toml"
    long.write_text(cfg)
    tiny_toml = long
    threads = [threading.Thread(target=stopping), threading.Thread(target=going_on)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert isinstance(results["a"], RuntimeError) and "this run only" in str(results["a"])
    assert (tmp_path / "a" / "checkpoint.ckpt").exists()
    assert results["b"].summary["status"] == "ok", "the other run was stopped too"
    assert (tmp_path / "b" / "final.ckpt").exists()


POUR_INTERRUPTED = textwrap.dedent("""
    import os, signal, sys, threading
    import dragdem
    cfg = dragdem.load_config(sys.argv[1], ["bed.grains=3000", "bed.width=60", "bed.settle_max_time=500",
                                            "bed.allow_unsettled=false"])
    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        dragdem.Engine.from_config(cfg)
    except KeyboardInterrupt as e:
        print("KeyboardInterrupt:", e, file=sys.stderr)
        sys.exit(130)
    sys.exit(0)
""")


def test_ctrl_c_during_an_engines_pour_raises_keyboard_interrupt(tiny_toml):
    r = subprocess.run([sys.executable, "-c", POUR_INTERRUPTED, str(tiny_toml)], capture_output=True, text=True,
                       timeout=120, env=os.environ)
    assert r.returncode == 130, r.stderr
    assert "KeyboardInterrupt:" in r.stderr and "stopped" in r.stderr


# --- one validation path for the command line and Python (defects 8-10, 12, 13) --

def _cli_error(cli, *args):
    r = run_cli(cli, *args, check=False)
    assert r.returncode == 1, r.stderr
    prefix = "dragdem: error: "
    assert r.stderr.startswith(prefix), r.stderr
    return r.stderr[len(prefix):].rstrip("\n")


def _bad_value(v):
    """A value of the wrong type for a key holding v."""
    if isinstance(v, bool):
        return "1"
    if isinstance(v, int):
        return "1.5"
    if isinstance(v, float):
        return '"x"'
    if isinstance(v, str):
        return "3"
    return '{a = 1}'


def test_every_key_is_refused_alike_by_the_command_line_and_python(tiny_toml, cli):
    keys = [(s, k, v) for s, t in dragdem.Config().to_dict().items() for k, v in t.items()]
    assert len(keys) > 50
    for section, key, value in keys:
        assignment = f"{section}.{key}={_bad_value(value)}"
        expected = _cli_error(cli, "config", tiny_toml, "--set", assignment)
        with pytest.raises(dragdem.Error) as e:
            dragdem.load_config(tiny_toml, [assignment])
        assert str(e.value) == expected, assignment
        assert f"{section}.{key}" in expected


def test_run_checks_are_the_same_from_python(tiny_toml, cli, tmp_path):
    cfg = dragdem.load_config(tiny_toml)
    # A bed prepared for another shape (defect 8): refused by all three alike.
    s1 = tmp_path / "s1.ckpt"
    run_cli(cli, "prepare", tiny_toml, "--set", 'intruder.shape="S1"', "-o", s1, "-q")
    expected = _cli_error(cli, "run", tiny_toml, "--bed", s1, "-o", tmp_path / "cli", "-q")
    assert "was prepared for intruder S1" in expected
    for call in [lambda: dragdem.Engine.from_config(cfg, bed=str(s1)),
                 lambda: dragdem.run(cfg, bed=s1, output=tmp_path / "py")]:
        with pytest.raises(dragdem.Error) as e:
            call()
        assert str(e.value) == expected
    # Threads out of range (defect 9): -j's message, named after the argument.
    for bad in [10000, -1]:
        expected = _cli_error(cli, "run", tiny_toml, "-j", str(bad), "-o", tmp_path / "cli", "-q")
        assert expected == f"-j = {bad}: expected an integer in [0, 1024] (OpenMP threads, as run.threads; 0: all cores)"
        for call in [lambda: dragdem.run(cfg, threads=bad, output=tmp_path / "py"),
                     lambda: dragdem.Engine.from_config(cfg, threads=bad)]:
            with pytest.raises(dragdem.Error) as e:
                call()
            assert str(e.value) == expected.replace("-j", "threads", 1)
        with pytest.raises(dragdem.Error, match="Config.threads"):
            cfg.copy().threads = bad
    # A run length the command line refuses (time.dt far too short): refused before an engine pours.
    short = cfg.with_overrides("time.dt=1e-300")
    expected = _cli_error(cli, "run", tiny_toml, "--set", "time.dt=1e-300", "-o", tmp_path / "cli", "-q")
    with pytest.raises(dragdem.Error) as e:
        dragdem.Engine.from_config(short)
    assert str(e.value) == expected
    # An exact body thinner than a grain may overlap it (issue 34: a 1e-6 wide S5 failed mid-pour, blaming dt).
    thin = ["intruder.shape=\"S5\"", "intruder.surface=\"exact\"", "intruder.length_y=1e-6"]
    expected = _cli_error(cli, "run", tiny_toml, *[a for t in thin for a in ("--set", t)], "-o", tmp_path / "cli", "-q")
    assert "thick at its narrowest" in expected
    for call in [lambda: dragdem.Engine.from_config(cfg.with_overrides(*thin)),
                 lambda: dragdem.run(cfg.with_overrides(*thin), output=tmp_path / "py")]:
        with pytest.raises(dragdem.Error) as e:
            call()
        assert str(e.value) == expected
    assert not (tmp_path / "py").exists() and not (tmp_path / "cli").exists()


def test_a_directory_is_not_a_configuration(tmp_path):
    for call in [lambda: dragdem.load_config(tmp_path), lambda: dragdem.run(str(tmp_path), output=tmp_path / "r")]:
        with pytest.raises(dragdem.Error, match="is a directory, not a configuration file"):
            call()
    with pytest.raises(TypeError, match="load_config: path = None"):
        dragdem.load_config(None)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("kwargs", [dict(output=123), dict(output=b"runs/x"), dict(bed=4.5), dict(threads="2"),
                                    dict(threads=True), dict(progress=3), dict(callback_every="often"),
                                    dict(callback_every=-1), dict(force="yes")])
def test_argument_types_are_checked_before_any_work(tiny_toml, tmp_path, kwargs):
    # No work means nothing written: a run that had started would have made its directory.
    with pytest.raises(TypeError, match="run: " + next(iter(kwargs))):
        dragdem.run(tiny_toml, **({"output": tmp_path / "r"} | kwargs))
    assert list(tmp_path.iterdir()) == []


def test_a_resume_takes_no_configuration_and_no_edits(tiny_toml, tmp_path, cli):
    # Progress lines on: a quiet resume turns them off in its own checkpoints, which is no edit.
    loud = tmp_path / "loud.toml"
    loud.write_text(tiny_toml.read_text().replace("progress_every = 0", "progress_every = 5"))
    tiny_toml = loud
    out = tmp_path / "r"
    def progress(p):
        raise RuntimeError("stop")
    with pytest.raises(RuntimeError):
        dragdem.run(tiny_toml, output=out, progress=progress, callback_every=0)
    with pytest.raises(dragdem.Error, match="resume=DIR takes its configuration from the checkpoint"):
        dragdem.run(dragdem.load_config(tiny_toml), resume=out)
    config = out / "config.toml"
    original = config.read_text()
    config.write_text(original.replace("mu = 0.1", "mu = 0.5").replace("velocity = 2.0", "velocity = 3.0"))
    expected = _cli_error(cli, "run", "--resume", out, "-q")
    assert "material.mu, intruder.velocity differ" in expected and "--force" in expected
    with pytest.raises(dragdem.Error) as e:
        dragdem.run(resume=out)
    assert str(e.value) == expected
    config.write_text(original)
    # A quiet resume stopped again, and resumed again: its own checkpoint is no edit.
    with pytest.raises(RuntimeError):
        dragdem.run(resume=out, progress=progress, callback_every=0, quiet=True)
    run_cli(cli, "run", "--resume", out, "-q")
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"


# --- open_campaign's path (defect 11) -----------------------------------------

@pytest.mark.parametrize("name", ["a#b", "a?mode=rwc", "100%done", "plain"])
def test_open_campaign_takes_any_path_read_only(tmp_path, name):
    d = tmp_path / name
    d.mkdir()
    db = d / "campaign.sqlite"
    con = sqlite3.connect(db)
    con.executescript("CREATE TABLE cases(id INTEGER PRIMARY KEY, status TEXT); INSERT INTO cases VALUES(1, 'done');")
    con.commit()
    con.close()
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert list(dragdem.open_campaign(db).cases["status"]) == ["done"]
    assert sorted(p.name for p in tmp_path.rglob("*")) == before, "stray files"
    (d / "junk.sqlite").write_text("not a database at all\n")
    with pytest.raises(dragdem.Error, match="not a campaign database"):
        dragdem.open_campaign(d / "junk.sqlite").cases


# --- a damaged bed cache (defect 20) -------------------------------------------

def test_a_damaged_cached_bed_is_moved_aside_and_poured_again(tiny_toml, tmp_path, capfd):
    """Engine.from_config and dragdem.run read the cache through the same
    reader as the command line: a damaged entry is kept aside, byte for
    byte, and the bed poured again, instead of an error on every call."""
    cache = tmp_path / "beds"
    cfg = dragdem.load_config(tiny_toml, [f'bed.cache="{cache}"'])
    first = dragdem.run(cfg, output=tmp_path / "first")
    (bed,) = cache.glob("bed-*.ckpt")
    for n, make in enumerate([lambda: dragdem.Engine.from_config(cfg),
                              lambda: dragdem.run(cfg, output=tmp_path / "again")], start=1):
        damaged = bed.read_bytes()[:200]
        bed.write_bytes(damaged)
        capfd.readouterr()
        make()
        err = capfd.readouterr().err
        assert f"moved aside as {bed}.corrupt-{n}" in err
        assert (cache / f"{bed.name}.corrupt-{n}").read_bytes() == damaged
        dragdem.read_checkpoint(str(bed))  # a good bed again
    again = tmp_path / "again" / "series.csv"
    assert again.read_text() == (tmp_path / "first" / "series.csv").read_text()
    assert first.summary["status"] == "ok"
