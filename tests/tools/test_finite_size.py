"""tools/finite-size on a synthetic finite-size campaign with known trends.

S1's drag exceeds S6's by an amount that grows with W (so drag_low's S1 > S6
moves toward the paper), S7's lift falls below S6's as h grows (lift_s7_s6
moves away), everything else is flat. The report must say so, the CSV must
hold every case, and bad input is refused.
"""
import csv
import importlib.util
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "finite-size")
SYSTEMS = {"W50": (50, 30), "W100": (100, 30), "W200": (200, 30), "h10": (100, 10), "h60": (100, 60),
           "h105": (100, 105)}


def make_db(path, systems=SYSTEMS, name_of=lambda series: series):
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, status TEXT,"
                " summary TEXT)")
    for series, (W, h) in systems.items():
        for shape in ("S1", "S3", "S6", "S7"):
            for v in (0.5, 2.0, 12.0):
                fd = 100.0 + (W / 25.0 if shape == "S1" else 0.0)   # S1 - S6 = W / 25, error 1.41
                fl = 5.0 - (h / 10.0 if shape == "S7" else 0.0) + (0 if shape != "S6" else -1.0)
                s = {"means": {"F_D": {"mean": fd, "stderr": 1.0}, "F_L": {"mean": fl, "stderr": 0.5},
                               "N": {"mean": 15.0, "stderr": 0.2}},
                     "steady_state": {"reached": True}, "depth": h + 0.3, "stop": {"travel": 40}}
                con.execute("INSERT INTO cases VALUES (?, ?, 0.1, ?, ?, 'done', ?)",
                            (name_of(series), shape, v, float(h), json.dumps(s)))
    con.commit()
    con.close()


class FiniteSize(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.db = os.path.join(self.dir.name, "campaign.sqlite")
        self.out = os.path.join(self.dir.name, "out")

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def test_report_table_and_trends(self):
        make_db(self.db)
        p = self.run_tool(self.db, self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(self.out, "tables", "finite_size.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 6 * 4 * 3)
        report = open(os.path.join(self.out, "REPORT.md")).read()
        width = report[report.index("## Against W"):report.index("## Against h")]
        depth = report[report.index("## Against h"):]
        s1_s6 = [l for l in width.splitlines() if "v=0.5: F_D(S1) > F_D(S6)" in l][0]
        self.assertIn("toward the paper", s1_s6)
        self.assertIn("unresolved (z = 1.4)", s1_s6)   # W = 50: 2 / 1.41; W = 200: 8 / 1.41 holds
        s7_s6 = [l for l in depth.splitlines() if "v=2: F_L(S7) > F_L(S6)" in l][0]
        self.assertIn("away from the paper", s7_s6)
        s6_neg = [l for l in width.splitlines() if "v=0.5: 0 > F_L(S6)" in l][0]
        self.assertIn("fails", s6_neg)          # F_L(S6) = +4 everywhere
        self.assertIn("unresolved within the errors", s6_neg)
        s6_s3 = [l for l in width.splitlines() if "v=0.5: F_D(S6) ~ F_D(S3)" in l][0]
        self.assertIn("holds (diff 0.0 %)", s6_s3)   # a "~" shows its relative difference, not a z
        claims = report[report.index("## What the series says"):]
        drag_low = claims[claims.index("`drag_low`"):claims.index("`drag_high`")]
        self.assertIn("against W, toward the paper (3 of 6 relations move, none away); at W = 200: 6 holds", drag_low)
        lift = claims[claims.index("`lift_s7_s6`"):claims.index("`lift_s6_negative`")]
        self.assertIn("against h, away from the paper (3 of 3 relations move, none toward)", lift)
        self.assertIn("h = 105, the paper's depth: 3 fails", lift)
        if importlib.util.find_spec("matplotlib"):
            self.assertTrue(os.path.getsize(os.path.join(self.out, "figures", "finite_size_width.png")) > 1000)

    def test_every_width_present_is_a_column_and_the_widest_ends_the_trend(self):
        make_db(self.db, dict(SYSTEMS, W300=(300, 30)))
        p = self.run_tool(self.db, self.out)
        self.assertEqual(p.returncode, 0, p.stderr)
        report = open(os.path.join(self.out, "REPORT.md")).read()
        self.assertIn("box width W = 50, 100, 200, 300 at h = 30", report)
        width = report[report.index("## Against W"):report.index("## Against h")]
        self.assertIn("| F_D | v | W = 50 | W = 100 | W = 200 | W = 300 |", width)
        s1_s6 = [l for l in width.splitlines() if "v=0.5: F_D(S1) > F_D(S6)" in l][0]
        self.assertIn("holds (z = 8.5)", s1_s6)   # W = 300: 12 / 1.41
        claims = report[report.index("## What the series says"):]
        drag_low = claims[claims.index("`drag_low`"):claims.index("`drag_high`")]
        self.assertIn("at W = 300: 6 holds", drag_low)

    def test_w100_from_the_study(self):
        # The finite-size campaign without W100; the study's velocity cases (one other
        # shape and velocity beside, which must be left out) give it.
        make_db(self.db, {k: v for k, v in SYSTEMS.items() if k != "W100"})
        study = os.path.join(self.dir.name, "study.sqlite")
        make_db(study, {"W100": SYSTEMS["W100"]}, name_of=lambda series: "velocity")
        con = sqlite3.connect(study)
        con.execute("INSERT INTO cases SELECT series, 'S2', mu, velocity, depth, status, summary FROM cases LIMIT 1")
        con.execute("INSERT INTO cases SELECT series, shape, mu, 4.0, depth, status, summary FROM cases LIMIT 1")
        con.commit()
        con.close()
        p = self.run_tool(self.db, self.out, "--study", study)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(self.out, "tables", "finite_size.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 6 * 4 * 3)
        self.assertEqual(sum(1 for r in rows if r["W"] == "100" and r["h"] == "30"), 12)
        report = open(os.path.join(self.out, "REPORT.md")).read()
        self.assertIn("the study's own cases", report)
        self.assertIn("--study " + study, report)
        # Without it, W = 100 at h = 30 is missing from the width series.
        p = self.run_tool(self.db, os.path.join(self.dir.name, "alone"))
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(self.dir.name, "alone", "tables", "finite_size.csv")) as f:
            self.assertEqual(len(list(csv.DictReader(f))), 5 * 4 * 3)

    def test_bed_drift_from_summaries_and_from_a_csv(self):
        make_db(self.db)
        con = sqlite3.connect(self.db)
        text = con.execute("SELECT summary FROM cases WHERE series = 'W200' AND shape = 'S3' AND velocity = 12").fetchone()[0]
        s = json.loads(text)
        s["bed_drift"] = {"overburden_vx_over_v": 0.07}
        con.execute("UPDATE cases SET summary = ? WHERE series = 'W200' AND shape = 'S3' AND velocity = 12", (json.dumps(s),))
        con.commit()
        con.close()
        drift = os.path.join(self.dir.name, "drift.csv")
        with open(drift, "w") as f:
            f.write("case,shape,mu,v,W,h,travel,F_D,over_v,base_v,dx_L\n"
                    "S1_mu0.1_v0.5_h30_r0,S1,0.1,0.5,50.0,30,40,100,0.42,0.01,0.4\n"
                    "S1_mu0_v0.5_h30_r0,S1,0.0,0.5,100.0,30,40,100,0.99,0.01,0.4\n")   # another friction: not read
        p = self.run_tool(self.db, self.out, "--drift", drift)
        self.assertEqual(p.returncode, 0, p.stderr)
        report = open(os.path.join(self.out, "REPORT.md")).read()
        width = report[report.index("## Against W"):report.index("## Against h")]
        self.assertIn("| S1 | 0.5 | 0.42 | – | – |", width)
        self.assertIn("| S3 | 12 | – | – | 0.07 |", width)
        self.assertIn("--drift " + drift, report)
        # Without either, no over/v table at all.
        make_db(os.path.join(self.dir.name, "plain.sqlite"))
        p = self.run_tool(os.path.join(self.dir.name, "plain.sqlite"), os.path.join(self.dir.name, "plain"))
        self.assertNotIn("| over/v |", open(os.path.join(self.dir.name, "plain", "REPORT.md")).read())
        bad = os.path.join(self.dir.name, "bad.csv")
        with open(bad, "w") as f:
            f.write("a,b\n1,2\n")
        p = self.run_tool(self.db, self.out, "--drift", bad)
        self.assertEqual(p.returncode, 1)
        self.assertIn("not a tools/bed-drift CSV", p.stderr)
        with open(bad, "w") as f:
            f.write("a,b\n")   # no rows, still the wrong columns
        p = self.run_tool(self.db, self.out, "--drift", bad)
        self.assertEqual(p.returncode, 1)
        self.assertIn("not a tools/bed-drift CSV", p.stderr)

    def test_approximately_is_an_equivalence_test(self):
        # "~ within 7 %" of 100 against 101: holds with 1 % errors (the 2-sigma interval of the
        # difference, 1 +- 2.8, lies inside 7.07); unresolved with 5 % errors; 20 % apart fails.
        import importlib.machinery
        loader = importlib.machinery.SourceFileLoader("finite_size", TOOL)
        spec = importlib.util.spec_from_loader("finite_size", loader)
        tool = importlib.util.module_from_spec(spec)
        loader.exec_module(tool)
        self.assertEqual(tool.judge((100.0, 1.0), "~", (101.0, 1.0))[1], "holds")
        self.assertEqual(tool.judge((100.0, 5.0), "~", (101.0, 5.0))[1], "unresolved")
        self.assertEqual(tool.judge((100.0, 1.0), "~", (120.0, 1.0))[1], "fails")

    def test_bad_input_is_refused(self):
        self.assertEqual(self.run_tool(self.db, self.out, "--study").returncode, 1)
        self.assertEqual(self.run_tool(os.path.join(self.dir.name, "none.sqlite"), self.out).returncode, 1)
        con = sqlite3.connect(self.db)
        con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, status TEXT,"
                    " summary TEXT)")
        con.execute("INSERT INTO cases VALUES ('velocity', 'S1', 0.1, 1, 30, 'done', ?)",
                    (json.dumps({"means": {q: {"mean": 1, "stderr": 1} for q in ("F_D", "F_L", "N")}}),))
        con.commit()
        con.close()
        p = self.run_tool(self.db, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("not one of examples/finite-size.toml's", p.stderr)


if __name__ == "__main__":
    unittest.main()
