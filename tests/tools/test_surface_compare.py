"""tools/surface-compare on two synthetic campaigns with known differences.

The particle side (series velocity) and the exact side (series exact) differ
only in intruder.surface, except where a test makes them differ in more. The
exact S1 at v = 2 has 10 less drag with errors 3 and 4 (z = -2), its top
sector carrying 10 less; the pairs, the z values, the sector split and the
refusals must come out as built.
"""
import csv
import math
import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "surface-compare")


def spec(shape, v, surface, extra=""):
    return (f"bed.grains = 7000\nbed.width = 100\nintruder.depth = 30\nintruder.shape = \"{shape}\"\n"
            f"intruder.surface = \"{surface}\"\nintruder.velocity = {v}\nmaterial.mu = 0.1\n{extra}")


def write_profile(path, front, top):
    """Four bins at theta = 0, 90, 180 and -90 degrees: front, top, back (-5) and bottom (7)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["theta_lo", "theta_hi", "theta", "drag", "lift", "contacts", "drag_fraction"])
        for theta, drag in ((0.0, front), (math.pi / 2, top), (math.pi - 0.01, -5.0), (-math.pi / 2, 7.0)):
            w.writerow([theta - 0.1, theta + 0.1, theta, drag, 0.0, 1.0, 0.0])


def make_db(path, series, surface, cases, extra=""):
    """cases: (shape, v, F_D, F_D_err, top-sector drag)."""
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, replica INTEGER,"
                " status TEXT, dir TEXT, F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL,"
                " steady INTEGER, case_spec TEXT)")
    for shape, v, fd, fde, top in cases:
        d = f"cases/{series}/{shape}_v{v:g}"
        write_profile(os.path.join(os.path.dirname(path), d, "profile_theta.csv"), fd - top - 2.0, top)
        con.execute("INSERT INTO cases VALUES (?, ?, 0.1, ?, 30, 0, 'done', ?, ?, ?, 5, 1, 20, 0.5, 1, ?)",
                    (series, shape, v, d, fd, fde, spec(shape, v, surface, extra)))
    con.commit()
    con.close()


class SurfaceCompare(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.study, self.surface = os.path.join(root, "study", "db.sqlite"), os.path.join(root, "surf", "db.sqlite")
        os.makedirs(os.path.dirname(self.study))
        os.makedirs(os.path.dirname(self.surface))
        self.out = os.path.join(root, "out")

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def test_pairs_z_and_sectors(self):
        # S3 only on the particle side and S4 only on the exact side: neither is a pair.
        make_db(self.study, "velocity", "particles", [("S1", 2.0, 100.0, 3.0, 30.0), ("S3", 2.0, 90.0, 3.0, 20.0)])
        make_db(self.surface, "exact", "exact", [("S1", 2.0, 90.0, 4.0, 20.0), ("S4", 2.0, 80.0, 3.0, 10.0)])
        p = self.run_tool(self.study, self.surface, self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("1 pairs compared", p.stdout)
        with open(os.path.join(self.out, "surface.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([(r["shape"], float(r["velocity"])) for r in rows], [("S1", 2.0)])
        r = rows[0]
        self.assertAlmostEqual(float(r["F_D_diff"]), -10.0)
        self.assertAlmostEqual(float(r["F_D_z"]), -2.0)
        self.assertAlmostEqual(float(r["F_D_top_particles"]), 30.0)
        self.assertAlmostEqual(float(r["F_D_top_exact"]), 20.0)
        self.assertAlmostEqual(float(r["F_D_back_exact"]), -5.0)
        self.assertAlmostEqual(float(r["F_D_bottom_exact"]), 7.0)
        # The sectors add up to the drag: front = F_D - top - 2, and back + bottom = 2.
        total = sum(float(r[f"F_D_{k}_exact"]) for k in ("front", "top", "back", "bottom"))
        self.assertAlmostEqual(total, 90.0)
        with open(os.path.join(self.out, "TABLE.md")) as f:
            table = f.read()
        self.assertIn("| S1 | 2 | 100 ± 3 | 90 ± 4 | -2.0 |", table)
        self.assertIn("| S1 | 2 | 68 -> 68 | 30 -> 20 | -5 -> -5 | 7 -> 7 |", table)

    def test_a_pair_that_differs_in_more_than_the_surface_is_refused(self):
        make_db(self.study, "velocity", "particles", [("S1", 2.0, 100.0, 3.0, 30.0)])
        make_db(self.surface, "exact", "exact", [("S1", 2.0, 90.0, 4.0, 20.0)], extra="bed.width_extra = 1\n")
        p = self.run_tool(self.study, self.surface, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("differ in bed.width_extra", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "surface.csv")))

    def test_bad_input_is_refused(self):
        make_db(self.study, "velocity", "particles", [("S1", 2.0, 100.0, 3.0, 30.0)])
        p = self.run_tool(self.study, os.path.join(self.dir.name, "missing.sqlite"), self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("missing.sqlite", p.stderr)
        make_db(self.surface, "exact", "exact", [("S4", 2.0, 80.0, 3.0, 10.0)])
        p = self.run_tool(self.study, self.surface, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no shape and velocity is done in both", p.stderr)
        self.assertEqual(self.run_tool(self.study).returncode, 1)


if __name__ == "__main__":
    unittest.main()
