"""Runs and campaigns as pandas DataFrames, and dragdem.run()."""
import json
import os
import sqlite3
import urllib.parse
import tempfile
from pathlib import Path

from . import _core
from ._core import Config
from .config import load_config
from .fields import Fields


def _pandas():
    import pandas  # Debian's python3-pandas; only these functions need it

    return pandas


def _read_csv(path):
    # round_trip: each number comes back as the double nearest its digits,
    # as C++'s reader parses it.
    return _pandas().read_csv(path, float_precision="round_trip")


class Run:
    """A run directory written by `dragdem run` or dragdem.run().

    summary: summary.json as a dict; series: the time series (series.csv or
    series.csv.gz: t, x, F_D, F_L, torque, N) and profile: profile_theta.csv
    (drag, lift and contacts per contact angle), both pandas DataFrames read
    on first use; config: the resolved configuration it ran with; fields:
    the coarse-grained fields when the run recorded them."""

    def __init__(self, directory, summary=None):
        self.dir = Path(directory)
        self._summary = summary
        self._series = None
        self._profile = None

    @property
    def summary(self):
        """summary.json as a dict (steady-state means with errors under 'means')."""
        if self._summary is None:
            self._summary = json.loads((self.dir / "summary.json").read_text())
        return self._summary

    @property
    def series_path(self):
        """The time series file: series.csv, or series.csv.gz for a long run."""
        gz = self.dir / "series.csv.gz"
        return gz if gz.exists() else self.dir / "series.csv"

    @property
    def series(self):
        """The time series as a DataFrame: t, x, F_D, F_L, torque, N per sample."""
        if self._series is None:
            self._series = _read_csv(self.series_path)
        return self._series

    @property
    def profile(self):
        """profile_theta.csv as a DataFrame: per contact angle bin (theta in
        radians, 0 straight ahead) the mean drag, lift and contacts in the
        steady state, and each bin's fraction of the drag."""
        if self._profile is None:
            self._profile = _read_csv(self.dir / "profile_theta.csv")
        return self._profile

    @property
    def config(self):
        """The resolved configuration the run used (config.toml)."""
        return Config.load(str(self.dir / "config.toml"))

    def means(self):
        """The steady-state means as a DataFrame: one row per quantity (F_D,
        F_L, N, torque) with mean, stderr and the other estimate fields."""
        return _pandas().DataFrame(self.summary.get("means", {})).T

    @property
    def fields(self):
        """The coarse-grained fields ([fields] every > 0) as a dragdem.Fields."""
        return Fields(self.dir)

    def checkpoint(self):
        """The final state (final.ckpt, else checkpoint.ckpt) as read_checkpoint() gives it."""
        final = self.dir / "final.ckpt"
        return _core.read_checkpoint(str(final if final.exists() else self.dir / "checkpoint.ckpt"))

    def __repr__(self):
        return f"<dragdem.Run {self.dir}>"


def open_run(directory):
    """A run directory as a Run (summary dict, series and profile DataFrames)."""
    d = Path(directory)
    if not (d / "config.toml").exists():
        raise _core.Error(f"{d}: not a run directory (no config.toml)")
    return Run(d)


def _output_of(config, output, resume):
    if resume is not None:
        return Path(resume)
    if output is not None:
        return Path(output)
    run = config.to_dict()["run"]
    return Path(run.get("output") or Path("runs") / run["name"])


def _check_run_arguments(**args):
    """Every argument's type, before any work: a wrong one would otherwise
    surface only after the whole run (issue 34, defect 12)."""
    for name in ("output", "bed", "resume"):
        v = args[name]
        if v is not None and not isinstance(v, (str, os.PathLike)) or isinstance(v, bytes):
            raise TypeError(f"run: {name} = {v!r}: expected a path (str or os.PathLike) or None")
    t = args["threads"]
    if t is not None and (isinstance(t, bool) or not isinstance(t, int)):
        raise TypeError(f"run: threads = {t!r}: expected an integer or None")
    if args["progress"] is not None and not callable(args["progress"]):
        raise TypeError(f"run: progress = {args['progress']!r}: expected a callable or None")
    c = args["callback_every"]
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not c >= 0:
        raise TypeError(f"run: callback_every = {c!r}: expected a number of seconds >= 0")
    for name in ("force", "quiet"):
        if not isinstance(args[name], bool):
            raise TypeError(f"run: {name} = {args[name]!r}: expected True or False")


def run(config=None, output=None, threads=None, bed=None, progress=None, resume=None, force=False, quiet=True,
        callback_every=0.2):
    """Runs a drag as `dragdem run` does and returns it as a Run.

    config: a Config or the path of a TOML file (not needed with resume);
    output: the run directory (default run.output, else runs/<run.name>);
    threads: OpenMP threads (as -j); bed: a bed checkpoint (as --bed);
    resume: continue the interrupted run in this directory (as --resume);
    force: replace a run already there; quiet: no progress lines on stderr.
    progress: called with a dragdem.RunProgress (step, total_steps, travel,
    wall_seconds) about every callback_every seconds of the drag and once at
    its end; the GIL is released in between.

    Ctrl-C raises KeyboardInterrupt after the run has written
    checkpoint.ckpt, exactly as the command line does: run(resume=dir) (or
    `dragdem run --resume DIR`) continues it to the same bytes. An exception
    raised by `progress` stops the run the same way and is re-raised."""
    _check_run_arguments(output=output, bed=bed, resume=resume, threads=threads, progress=progress,
                         callback_every=callback_every, force=force, quiet=quiet)
    if config is None:
        if resume is None:
            raise _core.Error("run: a configuration is required, or resume=DIR")
        config = Config()
    elif resume is not None:
        # As `dragdem run --resume DIR` takes no CONFIG: the checkpoint's configuration is what runs.
        raise _core.Error("run: resume=DIR takes its configuration from the checkpoint: give no config (edit "
                          "nothing; a new run with force=True starts again)")
    elif not isinstance(config, Config):
        config = load_config(config)
    args = dict(threads=threads, force=force, quiet=quiet, progress=progress, callback_every=callback_every)
    summary = _core.run_drag(config, output=None if output is None else str(output),
                             bed=None if bed is None else str(bed),
                             resume=None if resume is None else str(resume), **args)
    return Run(_output_of(config, output, resume), summary)


class Campaign:
    """A campaign database (campaign.sqlite, written by `dragdem sweep`), read-only.

    cases: every case (series, shape, mu, velocity, depth, replica, status,
    F_D, F_D_err, F_L, F_L_err, N, N_err, torque, torque_err, ...);
    results: the replicas combined per parameter point; tables(): the
    paper's tables as `dragdem analyze` computes them."""

    def __init__(self, db):
        self.db = Path(db)
        if not self.db.exists():
            raise _core.Error(f"{self.db}: no such campaign database")

    def _query(self, sql):
        # Read-only: a sweep may be writing the database at the same time. The
        # path is quoted into the URI, so '#', '?' and '%' in it stay part of it.
        uri = "file:" + urllib.parse.quote(str(self.db.resolve())) + "?mode=ro"
        pd = _pandas()
        try:
            with sqlite3.connect(uri, uri=True) as con:
                return pd.read_sql_query(sql, con)
        except (sqlite3.DatabaseError, pd.errors.DatabaseError) as e:
            raise _core.Error(f"{self.db}: not a campaign database, or not readable as one ({e})") from e

    @property
    def cases(self):
        """The cases table as a DataFrame, one row per run (means and errors as columns)."""
        return self._query("SELECT * FROM cases ORDER BY id")

    @property
    def done(self):
        """The finished cases only."""
        df = self.cases
        return df[df["status"] == "done"].reset_index(drop=True)

    @property
    def results(self):
        """The results table: per parameter point, the replicas' combined means and errors."""
        return self._query("SELECT * FROM results")

    def tables(self, out_dir=None):
        """The paper's tables as `dragdem analyze` computes them: {name: DataFrame}, one per CSV it writes."""
        return analyze(self.db, out_dir)

    def __repr__(self):
        return f"<dragdem.Campaign {self.db}>"


def open_campaign(db):
    """A campaign database as a Campaign (cases, results, tables())."""
    return Campaign(db)


def analyze(db, out_dir=None, quiet=True):
    """Runs `dragdem analyze DB -o OUT_DIR` and reads its CSV tables back:
    {table name: DataFrame}. out_dir defaults to a new temporary directory
    (not beside the database, where a running sweep may be writing)."""
    out = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="dragdem-analyze-"))
    _core.analyze(str(db), str(out), quiet)
    return {p.stem: _read_csv(p) for p in sorted(out.glob("*.csv"))}
