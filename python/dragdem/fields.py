"""A run's coarse-grained fields ([fields] every > 0) as NumPy arrays and a DataFrame."""
import json
from pathlib import Path

from . import _core


class Fields:
    """The steady-state fields of one run directory (fields.csv, and
    summary.json's "fields": the grid, the kernel, the body's outline).

    fields["packing"] is a 2D array [j, i] (y rows, x columns, relative to the
    intruder's centre), fields.error("packing") its error, fields.x and
    fields.y the axes, fields.frame every column as one pandas DataFrame
    (x, y, then each field and its *_err), fields.void() the void behind the
    body as `dragdem fields` measures it."""

    def __init__(self, run_dir):
        self.dir = Path(run_dir)
        summary = self.dir / "summary.json"
        if not summary.is_file():
            raise _core.Error(f"{summary}: no such file: '{self.dir}' is not a finished run directory")
        meta = json.loads(summary.read_text()).get("fields")
        if not isinstance(meta, dict):
            raise _core.Error(f"{summary}: the run has no coarse-grained fields (its configuration needs "
                              f"[fields] every > 0)")
        self.meta = meta
        self._frame = None

    @property
    def frame(self):
        """fields.csv as a DataFrame: one row per grid point (x fastest)."""
        if self._frame is None:
            import pandas  # Debian's python3-pandas

            self._frame = pandas.read_csv(self.dir / "fields.csv", float_precision="round_trip")
            expected = self.shape[0] * self.shape[1]
            if len(self._frame) != expected:
                raise _core.Error(f"{self.dir / 'fields.csv'}: {len(self._frame)} rows, but the grid of "
                                  f"summary.json has {self.shape[1]} x {self.shape[0]} points")
        return self._frame

    @property
    def shape(self):
        """(ny, nx): the grid's rows and columns."""
        g = self.meta["grid"]
        return g["ny"], g["nx"]

    @property
    def names(self):
        """The fields (packing, density, vx, ... tx, ty), without x, y and the errors."""
        return [c for c in self.frame.columns if c not in ("x", "y") and not c.endswith("_err")]

    def __getitem__(self, name):
        if name not in self.frame.columns:
            raise KeyError(f"{name!r}: no such field in {self.dir / 'fields.csv'}; there are {self.names}")
        return self.frame[name].to_numpy().reshape(self.shape)

    def error(self, name):
        """The error of a field per grid point (the blocks' scatter over sqrt(blocks))."""
        return self[name + "_err"]

    @property
    def x(self):
        return self["x"][0, :]

    @property
    def y(self):
        return self["y"][:, 0]

    @property
    def outline(self):
        """The body's nominal outline about its centre, an (n, 2) array."""
        import numpy

        return numpy.asarray(self.meta["outline"], dtype=float)

    def void(self, share=0.5):
        """The void behind the body (see dragdem._core.run_void): area, top, bottom, length, bulk_packing..."""
        return _core.run_void(str(self.dir), share)

    def __repr__(self):
        return f"<dragdem.Fields {self.dir} {self.shape[1]} x {self.shape[0]}>"
