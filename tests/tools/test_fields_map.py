"""tools/fields-map on a synthetic run: a bed of packing 0.8 around a 2 x 2 square body,
with a void of packing 0.1 behind it (x in [-4, -1], y in [-1, 2]); the maps must be drawn,
the void's threshold among them, and bad input must be refused. (The void itself is measured
in C++, tests/observe/test_void_measure.cpp and tests/python/test_fields.py.)"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "fields-map")
NAMES = ["packing", "density", "vx", "vy", "vx_rel", "vy_rel", "temperature", "sxx", "sxy", "syx", "syy",
         "pressure", "shear", "tx", "ty"]


def write_run(d, spacing=0.5, lo=-8.0, hi=8.0):
    n = int(round((hi - lo) / spacing)) + 1
    os.makedirs(d, exist_ok=True)
    outline = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"shape": "S1", "mu": 0.1, "velocity": 2.0, "depth": 30.0,
                   "fields": {"grid": {"nx": n, "ny": n, "spacing": spacing}, "outline": outline,
                              "void": {"threshold": 0.4}}}, f)
    with open(os.path.join(d, "fields.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y"] + [c for nm in NAMES for c in (nm, nm + "_err")])
        for j in range(n):
            for i in range(n):
                x, y = lo + i * spacing, lo + j * spacing
                in_void = -4 <= x < -1 and -1 <= y <= 2
                phi = 0.1 if in_void else 0.8
                vals = {nm: 0.0 for nm in NAMES}
                vals.update(packing=phi, vx_rel=-2.0, pressure=30 - y)
                w.writerow([x, y] + [v for nm in NAMES for v in (vals[nm], 0.01)])
    return n


class FieldsMap(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.run_dir = os.path.join(self.dir.name, "S1_run")
        self.out = os.path.join(self.dir.name, "out")

    def tearDown(self):
        self.dir.cleanup()

    def tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def test_the_maps_are_drawn(self):
        write_run(self.run_dir)
        p = self.tool(self.run_dir, "-o", self.out)
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            self.assertEqual(p.returncode, 1)
            self.assertIn("needs matplotlib", p.stderr)
            return
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertGreater(os.path.getsize(os.path.join(self.out, "S1_run.png")), 5000)
        self.assertGreater(os.path.getsize(os.path.join(self.out, "S1_run.pdf")), 1000)

    def test_bad_input_is_refused(self):
        p = self.tool(self.run_dir, "-o", self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("fields-map: error:", p.stderr)
        self.assertIn("summary.json", p.stderr)
        n = write_run(self.run_dir)
        with open(os.path.join(self.run_dir, "summary.json")) as f:
            s = json.load(f)
        s["fields"]["grid"]["nx"] = n + 1
        with open(os.path.join(self.run_dir, "summary.json"), "w") as f:
            json.dump(s, f)
        p = self.tool(self.run_dir, "-o", self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("rows", p.stderr)


if __name__ == "__main__":
    unittest.main()
