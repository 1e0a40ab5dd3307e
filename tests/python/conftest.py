"""Shared set-up of the Python module's tests: the command line to compare
with (DRAGDEM_CLI, set by CTest) and a tiny configuration that runs in well
under a second (60 grains in a 12 d box, as tests/cli/test_numeric_keys.cpp)."""
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

TINY = """[run]
name = "py"
threads = 1
[bed]
width = 12
grains = 60
settle_max_time = 2
allow_unsettled = true
cache = ""
[intruder]
shape = "S3"
length_x = 2
length_y = 2
depth = 2
travel = 0.2
[output]
progress_every = 0
"""


@pytest.fixture(scope="session")
def cli():
    """The dragdem program the module is compared with."""
    path = Path(os.environ.get("DRAGDEM_CLI", ROOT / "build" / "release" / "dragdem"))
    if not path.exists():
        pytest.fail(f"no dragdem program at {path}: set DRAGDEM_CLI")
    return path


@pytest.fixture(scope="session")
def tiny_toml(tmp_path_factory):
    """The tiny configuration's file."""
    p = tmp_path_factory.mktemp("config") / "tiny.toml"
    p.write_text(TINY)
    return p


def run_cli(cli, *args, check=True):
    """Runs the command line; returns the CompletedProcess (text)."""
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=120)
    if check and r.returncode != 0:
        raise AssertionError(f"dragdem {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli_run(cli, tiny_toml, tmp_path_factory):
    """The command line's run of the tiny configuration (its directory)."""
    out = tmp_path_factory.mktemp("cli") / "run"
    run_cli(cli, "run", tiny_toml, "-o", out, "-q")
    return out
