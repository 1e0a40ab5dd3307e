"""tools/contact-decay on synthetic campaigns with a known contact decay.

Campaign "narrow" (W = 100): S1 at mu = 0.1 and h = 30 has N = 20 at v = 0.5
and 20 exp(-0.2 * 1.5) at v = 2, so eps = -0.2, and its v = 2 overburden
moves at 0.3 v (carried); the depth series' S1 at h = 60 has N = 30 exp(-0.15 v)
at v = 1 and 5 and no bed_drift in its summary, so its over/v must come from
the --drift table. S3's v = 2 is unsteady and S6 has one velocity: no pair.
The second campaign's database has no name in meta: it is named after its
results directory.
"""
import csv
import json
import math
import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "contact-decay")


def make_db(path, width, cases, name=None):
    """cases: (series, shape, v, depth, N, N_err, steady, over_v or None)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT)")
    if name:
        con.execute("INSERT INTO meta VALUES ('name', ?)", (name,))
    con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, replica INTEGER,"
                " status TEXT, dir TEXT, N REAL, N_err REAL, steady INTEGER, case_spec TEXT, summary TEXT)")
    for series, shape, v, depth, n, n_err, steady, ov in cases:
        summary = json.dumps({"bed_drift": {"overburden_vx_over_v": ov}} if ov is not None else {})
        con.execute("INSERT INTO cases VALUES (?, ?, 0.1, ?, ?, 0, 'done', ?, ?, ?, ?, ?, ?)",
                    (series, shape, v, depth, f"cases/{series}/{shape}_mu0.1_v{v:g}_h{depth:g}_r0", n, n_err,
                     steady, f"bed.width = {width}\nintruder.shape = \"{shape}\"\n", summary))
    con.execute("INSERT INTO cases VALUES ('velocity', 'S7', 0.1, 2, 30, 0, 'pending', 'x', NULL, NULL, NULL, '', NULL)")
    con.commit()
    con.close()


class ContactDecay(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.narrow = os.path.join(root, "narrow", "data", "campaign.sqlite")
        self.wide = os.path.join(root, "widebox", "data", "campaign.sqlite")
        self.out = os.path.join(root, "out")
        self.drift = os.path.join(root, "drift.csv")
        make_db(self.narrow, 100, [
            ("velocity", "S1", 0.5, 30, 20.0, 0.2, 1, 0.01),
            ("velocity", "S1", 2.0, 30, 20.0 * math.exp(-0.3), 0.1, 1, 0.3),
            ("velocity", "S3", 0.5, 30, 15.0, 0.2, 1, 0.0),
            ("velocity", "S3", 2.0, 30, 12.0, 0.2, 0, 0.0),
            ("velocity", "S6", 0.5, 30, 15.0, 0.2, 1, 0.0),
            ("depth", "S1", 1.0, 60, 30.0 * math.exp(-0.15), 0.3, 1, None),
            ("depth", "S1", 5.0, 60, 30.0 * math.exp(-0.75), 0.3, 1, None),
        ], name="narrow")
        make_db(self.wide, 200, [
            ("velocity", "S1", 0.5, 30, 21.0, 0.2, 1, None),
            ("velocity", "S1", 2.0, 30, 21.0 * math.exp(-0.45), 0.2, 1, None),
        ])
        with open(self.drift, "w") as f:
            f.write("case,W,over_v\nS1_mu0.1_v5_h60_r0,100,0.02\nS1_mu0.1_v5_h60_r0,200,0.5\n")

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def rows(self):
        with open(os.path.join(self.out, "decay.csv"), newline="") as f:
            return {(r["campaign"], r["series"], r["W"]): r for r in csv.DictReader(f)}

    def test_each_pair_of_steady_cases_gives_the_two_point_slope_with_its_error(self):
        p = self.run_tool(self.out, self.narrow, self.wide, "--drift", self.drift)
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = self.rows()
        self.assertEqual(set(rows), {("narrow", "velocity", "100"), ("narrow", "depth", "100"),
                                     ("widebox", "velocity", "200")})
        r = rows[("narrow", "velocity", "100")]
        self.assertAlmostEqual(float(r["eps"]), -0.2, places=5)
        n2 = 20.0 * math.exp(-0.3)
        self.assertAlmostEqual(float(r["eps_err"]), math.hypot(0.2 / 20.0, 0.1 / n2) / 1.5, places=5)
        self.assertAlmostEqual(float(rows[("narrow", "depth", "100")]["eps"]), -0.15, places=5)
        self.assertAlmostEqual(float(rows[("widebox", "velocity", "200")]["eps"]), -0.3, places=5)

    def test_the_faster_cases_overburden_says_whether_the_bed_was_carried(self):
        self.run_tool(self.out, self.narrow, self.wide, "--drift", self.drift)
        rows = self.rows()
        self.assertEqual(rows[("narrow", "velocity", "100")]["carried"], "True")  # 0.3 v from the summary
        depth = rows[("narrow", "depth", "100")]
        self.assertAlmostEqual(float(depth["over_v"]), 0.02)  # from --drift, matched by name and W
        self.assertEqual(depth["carried"], "False")
        self.assertEqual(rows[("widebox", "velocity", "200")]["over_v"], "nan")
        table = open(os.path.join(self.out, "TABLE.md")).read()
        self.assertIn("| 0.5 -> 2 | 0.1 | 100 | 30 | 1 | -0.200 | -0.200 .. -0.200 | 1 | 0 |", table)
        self.assertIn("| 0.5 -> 2 | 0.1 | 200 | 30 | 1 | -0.300 | -0.300 .. -0.300 | 0 | 1 |", table)
        self.assertIn("| 1 -> 5 | 0.1 | 100 | 60 | 1 | -0.150 |", table)

    def test_a_case_taken_from_another_campaign_is_one_measurement(self):
        copy = os.path.join(self.dir.name, "copy", "data", "campaign.sqlite")
        make_db(copy, 100, [("velocity", "S1", 0.5, 30, 20.0, 0.2, 1, 0.01),
                            ("velocity", "S1", 2.0, 30, 20.0 * math.exp(-0.3), 0.1, 1, 0.3)], name="copy")
        p = self.run_tool(self.out, self.narrow, copy)
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = self.rows()
        self.assertEqual(len(rows), 2)
        merged = [k for k in rows if k[1] == "velocity"]
        self.assertEqual(len(merged), 1)
        self.assertEqual(set(merged[0][0].split(" + ")), {"narrow", "copy"})

    def test_a_missing_database_or_no_pair_is_an_error_that_writes_nothing(self):
        p = self.run_tool(self.out, os.path.join(self.dir.name, "nowhere.sqlite"))
        self.assertEqual(p.returncode, 1)
        self.assertIn("nowhere.sqlite': no such database", p.stderr)
        lonely = os.path.join(self.dir.name, "lonely", "data", "campaign.sqlite")
        make_db(lonely, 100, [("velocity", "S1", 0.5, 30, 20.0, 0.2, 1, 0.0)], name="lonely")
        p = self.run_tool(self.out, lonely)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no pair of steady cases", p.stderr)
        self.assertFalse(os.path.exists(self.out))
        bad = os.path.join(self.dir.name, "bad.csv")
        with open(bad, "w") as f:
            f.write("name,width\n")
        p = self.run_tool(self.out, self.narrow, "--drift", bad)
        self.assertEqual(p.returncode, 1)
        self.assertIn("bad.csv': not a tools/bed-drift table", p.stderr)


if __name__ == "__main__":
    unittest.main()
