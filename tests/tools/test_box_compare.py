"""tools/box-compare on two synthetic campaigns with known differences.

The narrow campaign (W = 100, 7000 grains) and the wide one (W = 200, 14000
grains) differ only in the box, except where a test makes them differ in
more. S1 at v = 2 has F_D 100 ± 3 narrow and 120 ± 4 wide: ratio 1.2, z(F_D)
= 20 / 5 = 4; the narrow case has no bed_drift in its summary, so its over/v
must come from the --drift table.
"""
import csv
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "box-compare")


def spec(shape, v, width, grains, extra=""):
    return (f"bed.cache = \"beds{width}\"\nbed.grains = {grains}\nbed.width = {width}\nintruder.depth = 30\n"
            f"intruder.shape = \"{shape}\"\nintruder.velocity = {v}\nmaterial.mu = 0.1\n{extra}")


def make_db(path, width, grains, cases, extra=""):
    """cases: (shape, v, F_D, F_D_err, over_v or None)."""
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, replica INTEGER,"
                " status TEXT, dir TEXT, F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL,"
                " steady INTEGER, case_spec TEXT, summary TEXT)")
    for shape, v, fd, fde, ov in cases:
        summary = json.dumps({"bed_drift": {"overburden_vx_over_v": ov}} if ov is not None else {})
        con.execute("INSERT INTO cases VALUES ('velocity', ?, 0.1, ?, 30, 0, 'done', ?, ?, ?, 5, 1, 20, 0.5, 1, ?, ?)",
                    (shape, v, f"cases/velocity/{shape}_mu0.1_v{v:g}_h30_r0", fd, fde,
                     spec(shape, v, width, grains, extra), summary))
    con.execute("INSERT INTO cases VALUES ('velocity', 'S7', 0.1, 2, 30, 0, 'pending', 'x', NULL, NULL, NULL, NULL,"
                " NULL, NULL, NULL, ?, NULL)", (spec("S7", 2, width, grains, extra),))
    con.commit()
    con.close()


class BoxCompare(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.narrow, self.wide = os.path.join(root, "narrow.sqlite"), os.path.join(root, "wide.sqlite")
        self.out = os.path.join(root, "out")
        self.drift = os.path.join(root, "drift.csv")
        with open(self.drift, "w") as f:
            f.write("case,shape,mu,v,W,h,travel,F_D,over_v,base_v,dx_L\n"
                    "S1_mu0.1_v2_h30_r0,S1,0.1,2,100,30,40,100,0.45,0.01,\n")

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def rows(self):
        with open(os.path.join(self.out, "box.csv")) as f:
            return list(csv.DictReader(f))

    def test_pairs_ratios_z_and_drift(self):
        # S3 only in the narrow box and S4 only in the wide one, S7 pending in both: none is a pair.
        make_db(self.narrow, 100, 7000, [("S1", 2.0, 100.0, 3.0, None), ("S3", 2.0, 90.0, 3.0, None)])
        make_db(self.wide, 200, 14000, [("S1", 2.0, 120.0, 4.0, 0.02), ("S4", 2.0, 80.0, 3.0, 0.0)])
        p = self.run_tool(self.narrow, self.wide, self.out, "--drift", self.drift)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("1 pairs compared", p.stdout)
        rows = self.rows()
        self.assertEqual([(r["shape"], float(r["velocity"])) for r in rows], [("S1", 2.0)])
        r = rows[0]
        self.assertAlmostEqual(float(r["F_D_ratio"]), 1.2)
        self.assertAlmostEqual(float(r["F_D_ratio_err"]), 1.2 * ((3 / 100) ** 2 + (4 / 120) ** 2) ** 0.5, places=5)
        self.assertAlmostEqual(float(r["F_D_z"]), 4.0)
        self.assertAlmostEqual(float(r["F_L_z"]), 0.0)
        self.assertAlmostEqual(float(r["over_v_narrow"]), 0.45)
        self.assertAlmostEqual(float(r["over_v_wide"]), 0.02)
        with open(os.path.join(self.out, "TABLE.md")) as f:
            table = f.read()
        self.assertIn("| velocity | S1 | 0.1 | 2 | 30 | 100 ± 3 | 120 ± 4 | 1.2 ± 0.054 |", table)
        # Per (series, v, h): one pair, steady in both, its ratio beyond 2 sigma of 1 and
        # z(F_D) = 4 > 2; N and F_L equal in both boxes; over/v from both boxes.
        self.assertIn("| velocity | 2 | 30 | 1 | 1 | 1.200 | 1.200 .. 1.200 | 1 | 1 | 0 | 0 | 0 | +0.45 | +0.02 |",
                      table)

    def test_the_summary_ratio_takes_only_pairs_steady_in_both(self):
        # Two pairs at v = 8: S1 steady (ratio 1.2), S3 unsteady in the narrow box
        # (ratio 2.0). The median and range are S1's alone; the z count has both.
        make_db(self.narrow, 100, 7000, [("S1", 8.0, 100.0, 3.0, None), ("S3", 8.0, 50.0, 2.0, None)])
        make_db(self.wide, 200, 14000, [("S1", 8.0, 120.0, 4.0, 0.05), ("S3", 8.0, 100.0, 3.0, 0.05)])
        con = sqlite3.connect(self.narrow)
        con.execute("UPDATE cases SET steady = 0 WHERE shape = 'S3'")
        con.commit()
        con.close()
        p = self.run_tool(self.narrow, self.wide, self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(self.out, "TABLE.md")) as f:
            table = f.read()
        self.assertIn("| velocity | 8 | 30 | 2 | 1 | 1.200 | 1.200 .. 1.200 | 1 | 2 | 0 | 0 | 0 | – | +0.05 |", table)

    def test_drift_rows_are_matched_by_case_name_and_box_width(self):
        # Neither summary has bed_drift; two tables hold rows of the same case name,
        # one per box. Each side takes its own width's row.
        make_db(self.narrow, 100, 7000, [("S1", 2.0, 100.0, 3.0, None)])
        make_db(self.wide, 200, 14000, [("S1", 2.0, 120.0, 4.0, None)])
        wide_drift = os.path.join(self.dir.name, "wide_drift.csv")
        with open(wide_drift, "w") as f:
            f.write("case,shape,mu,v,W,h,travel,F_D,over_v,base_v,dx_L\n"
                    "S1_mu0.1_v2_h30_r0,S1,0.1,2,200.0,30,40,120,0.03,0.0,\n"
                    "S1_mu0.1_v2_h30_r0,S1,0.1,2,50.0,30,40,80,0.99,0.0,\n")
        p = self.run_tool(self.narrow, self.wide, self.out, "--drift", self.drift, "--drift", wide_drift)
        self.assertEqual(p.returncode, 0, p.stderr)
        r = self.rows()[0]
        self.assertAlmostEqual(float(r["over_v_narrow"]), 0.45)
        self.assertAlmostEqual(float(r["over_v_wide"]), 0.03)

    def test_without_a_drift_table_the_narrow_over_v_is_missing(self):
        make_db(self.narrow, 100, 7000, [("S1", 2.0, 100.0, 3.0, None)])
        make_db(self.wide, 200, 14000, [("S1", 2.0, 120.0, 4.0, 0.02)])
        p = self.run_tool(self.narrow, self.wide, self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(self.rows()[0]["over_v_narrow"], "nan")

    def test_a_pair_that_differs_in_more_than_the_box_is_refused(self):
        make_db(self.narrow, 100, 7000, [("S1", 2.0, 100.0, 3.0, None)])
        make_db(self.wide, 200, 14000, [("S1", 2.0, 120.0, 4.0, 0.02)], extra="bed.settle_ke = 1e-7\n")
        p = self.run_tool(self.narrow, self.wide, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("differ in bed.settle_ke", p.stderr)
        self.assertIn("velocity S1 mu=0.1 v=2 h=30", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "box.csv")))

    def test_bad_input_is_refused(self):
        make_db(self.narrow, 100, 7000, [("S1", 2.0, 100.0, 3.0, None)])
        p = self.run_tool(self.narrow, os.path.join(self.dir.name, "missing.sqlite"), self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("missing.sqlite", p.stderr)
        make_db(self.wide, 200, 14000, [("S4", 2.0, 80.0, 3.0, 0.0)])
        p = self.run_tool(self.narrow, self.wide, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no case is done in both", p.stderr)
        p = self.run_tool(self.narrow, self.wide, self.out, "--drift", os.path.join(self.dir.name, "none.csv"))
        self.assertEqual(p.returncode, 1)
        self.assertIn("--drift", p.stderr)
        self.assertEqual(self.run_tool(self.narrow).returncode, 1)


if __name__ == "__main__":
    unittest.main()
