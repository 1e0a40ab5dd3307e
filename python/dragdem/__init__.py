"""dragdem from Python: configurations, drag runs, step-level engines, results.

A 2D discrete-element simulator of an intruder dragged through a bed of disks
(LAMMPS gran/hertz/history contacts). The package wraps the same C++ libraries
as the `dragdem` command line, so a run from here writes the same run
directory, bit for bit.

    import dragdem
    cfg = dragdem.load_config("examples/demo.toml", ["intruder.travel=2"])
    r = dragdem.run(cfg, output="runs/py-demo", threads=1)
    print(r.summary["means"]["F_D"]["mean"])
    r.series.plot(x="t", y="F_D")

NumPy and pandas (Debian's python3-numpy, python3-pandas) are imported only
by the functions that return arrays and DataFrames.
"""
from ._core import Config, Engine, Error, RunProgress, SimulationError, read_checkpoint
from .config import load_config
from .fields import Fields
from .results import Campaign, Run, analyze, open_campaign, open_run, run

__all__ = ["Config", "Engine", "Error", "SimulationError", "RunProgress", "read_checkpoint", "load_config",
           "Campaign", "Fields", "Run", "analyze", "open_campaign", "open_run", "run"]
