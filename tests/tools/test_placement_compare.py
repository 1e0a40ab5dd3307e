"""tools/placement-compare on two synthetic campaigns with known differences.

The poured side (series paper-box, asked h = 105) and the inserted side
(series inserted, asked the achieved 104.27) differ only in bed.placement and
intruder.depth, except where a test makes them differ in more. Each test
builds the cases it needs: the verdicts (equivalent, different, unresolved),
the sector sums of a hand-made profile and the refusals must come out as built.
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

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "placement-compare")

SCHEMA = ("CREATE TABLE cases(id INTEGER PRIMARY KEY, series TEXT NOT NULL, shape TEXT NOT NULL, mu REAL NOT NULL, "
          "velocity REAL NOT NULL, depth REAL NOT NULL, replica INTEGER NOT NULL, status TEXT NOT NULL, "
          "dir TEXT NOT NULL, attempts INTEGER NOT NULL DEFAULT 0, error TEXT, started REAL, finished REAL, "
          "wall_seconds REAL, summary TEXT, F_D REAL, F_D_err REAL, F_L REAL, F_L_err REAL, N REAL, N_err REAL, "
          "depth_achieved REAL, steady INTEGER, torque REAL, torque_err REAL, case_spec TEXT, bed_key TEXT, "
          "cost REAL, UNIQUE(series, shape, mu, velocity, depth, replica))")


def spec(shape, v, depth, placement, extra=""):
    """A case_spec as the database keeps it; the poured side leaves bed.placement at its default."""
    lines = [f"bed.cache = \"../beds-{placement}\"", "bed.grains = 63000", "bed.width = 300",
             f"intruder.depth = {depth}", f"intruder.shape = \"{shape}\"", f"intruder.velocity = {v}",
             "material.mu = 0.1"]
    if placement == "inserted":
        lines.append("bed.placement = \"inserted\"")
    return "\n".join(sorted(lines)) + "\n" + extra


def summary(v, depth, placement, start_time, over):
    return json.dumps({"depth": depth, "bed_placement": placement, "velocity": v,
                       "bed_drift": {"overburden_vx_over_v": over},
                       "steady_state": {"reached": True, "start_time": start_time, "end_time": 20.0}})


def write_profile(path, front, top, back, bottom):
    """Two bins per sector (the drag split in halves), one on each side of the sectors' edges at +-45 and 135 deg."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    bins = [(0.1, front), (math.radians(44), front), (math.radians(46), top), (math.radians(134), top),
            (math.radians(136), back), (math.radians(-136), back), (math.radians(-134), bottom),
            (math.radians(-46), bottom)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["theta_lo", "theta_hi", "theta", "drag", "lift", "contacts", "drag_fraction"])
        for theta, drag in bins:
            w.writerow([theta - 0.01, theta + 0.01, theta, drag / 2, 0.0, 1.0, 0.0])


def make_db(path, placement, cases, extra=""):
    """cases: dicts with shape, v, F_D, err (relative, of all three quantities), depth, achieved, sectors."""
    con = sqlite3.connect(path)
    con.execute(SCHEMA)
    series = "inserted" if placement == "inserted" else "paper-box"
    for c in cases:
        d = f"cases/{series}/{c['shape']}_v{c['v']:g}"
        fd, e = c["F_D"], c.get("err", 0.005)
        sectors = c.get("sectors", (0.7 * fd, 0.2 * fd, -0.05 * fd, 0.15 * fd))
        write_profile(os.path.join(os.path.dirname(path), d, "profile_theta.csv"), *sectors)
        f_l, n = c.get("F_L", 0.15 * fd), c.get("N", 24.0)
        con.execute("INSERT INTO cases(series, shape, mu, velocity, depth, replica, status, dir, summary, F_D, F_D_err, "
                    "F_L, F_L_err, N, N_err, depth_achieved, steady, case_spec) "
                    "VALUES (?, ?, 0.1, ?, ?, 0, 'done', ?, ?, ?, ?, ?, ?, ?, ?, ?, 1, ?)",
                    (series, c["shape"], c["v"], c["depth"], d,
                     summary(c["v"], c["achieved"], placement, c.get("start", 2.0), c.get("over", 0.03)),
                     fd, e * fd, f_l, e * fd, n, e * n, c["achieved"],
                     spec(c["shape"], c["v"], c["depth"], placement, c.get("extra", extra))))
    con.commit()
    con.close()


def poured(shape="S1", v=2.0, **kw):
    return {"shape": shape, "v": v, "F_D": 3600.0, "depth": 105.0, "achieved": 104.27, **kw}


def inserted(shape="S1", v=2.0, **kw):
    return {"shape": shape, "v": v, "F_D": 3600.0, "depth": 104.27, "achieved": 104.3, **kw}


class PlacementCompare(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.ins, self.pour = os.path.join(root, "ins", "db.sqlite"), os.path.join(root, "pour", "db.sqlite")
        os.makedirs(os.path.dirname(self.ins))
        os.makedirs(os.path.dirname(self.pour))
        self.out = os.path.join(root, "out")

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def compare(self, ins_cases, pour_cases, *args):
        make_db(self.ins, "inserted", ins_cases)
        make_db(self.pour, "poured", pour_cases)
        p = self.run_tool(self.ins, self.pour, self.out, *args)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(self.out, "placement.csv")) as f:
            return {(r["shape"], float(r["velocity"])): r for r in csv.DictReader(f)}

    def test_verdicts(self):
        # S1 v=2: equal means, errors 0.5 % (2-sigma half-width 1.4 % < 3 %): equivalent.
        # S1 v=12: 10 % more drag and contacts and 100 more lift (half-width 54), small errors: different.
        # S3 v=2: equal means, errors 5 % (half-width 14 %): unresolved, 4.7 times the tolerance.
        rows = self.compare(
            [inserted(), inserted(v=12.0, F_D=3960.0, F_L=640.0, N=26.4), inserted("S3", err=0.05)],
            [poured(), poured(v=12.0, F_L=540.0), poured("S3", err=0.05)])
        self.assertEqual(sorted(rows), [("S1", 2.0), ("S1", 12.0), ("S3", 2.0)])
        for q in ("F_D", "F_L", "N"):
            self.assertEqual(rows[("S1", 2.0)][f"{q}_verdict"], "equivalent", q)
            self.assertEqual(rows[("S1", 12.0)][f"{q}_verdict"], "different", q)
            self.assertEqual(rows[("S3", 2.0)][f"{q}_verdict"], "unresolved", q)
        r = rows[("S1", 12.0)]
        self.assertAlmostEqual(float(r["F_D_diff"]), 360.0, places=3)
        self.assertAlmostEqual(float(r["F_D_z"]), 360.0 / math.hypot(18.0, 19.8), places=3)
        self.assertAlmostEqual(float(r["F_D_tol"]), 108.0, places=3)
        self.assertAlmostEqual(float(r["N_tol"]), 0.72, places=4)
        # F_L's tolerance is in force units, a fraction of the poured drag.
        self.assertAlmostEqual(float(r["F_L_tol"]), 108.0, places=3)
        u = rows[("S3", 2.0)]
        self.assertAlmostEqual(float(u["F_D_half_over_tol"]), 2 * math.hypot(180.0, 180.0) / 108.0, places=3)

    def test_pairs_are_pooled_by_inverse_variance(self):
        # +2 % at 1 % errors and -1 % at 2 % errors (relative, each side): weights 4 : 1, pooled +1.4 %,
        # its error sqrt(2) x 1 % / sqrt(5 / 4); each pair alone is unresolved at 3 %, the pool is not.
        self.compare([inserted(F_D=3672.0, err=0.01), inserted("S3", F_D=3564.0, err=0.02)],
                     [poured(err=0.01), poured("S3", err=0.02)])
        with open(os.path.join(self.out, "TABLE.md")) as f:
            table = f.read()
        rel = [(0.02, 0.01 * math.hypot(1.0, 1.02)), (-0.01, 0.02 * math.hypot(1.0, 0.99))]
        w = [1 / e ** 2 for _, e in rel]
        mean = sum(wi * m for wi, (m, _) in zip(w, rel)) / sum(w)
        err = sum(w) ** -0.5
        self.assertIn(f"| F_D | {100 * mean:+.2f} % ± {100 * err:.2f} % |", table)
        self.assertIn(f"{100 * (abs(mean) + 2 * err):.2f} % |", table)

    def test_margin_decides(self):
        # A 2 % difference with 0.5 % errors: its interval (2 +- 1.4 %) reaches 3.4 %, outside
        # a 3 % margin (and excluding 0: different) but inside a 5 % one.
        pair = ([inserted(F_D=3672.0)], [poured()])
        self.assertEqual(self.compare(*pair)[("S1", 2.0)]["F_D_verdict"], "different")
        os.remove(self.ins)
        os.remove(self.pour)
        self.assertEqual(self.compare(*pair, "--margin", "0.05")[("S1", 2.0)]["F_D_verdict"], "equivalent")

    def test_beds_sectors_and_outputs(self):
        # Sectors: front 2000, top 800, back -100, bottom 300 poured; the inserted top carries 72 (2 % of F_D) more.
        rows = self.compare([inserted(sectors=(2000.0, 872.0, -100.0, 300.0), start=1.5, over=0.05)],
                            [poured(sectors=(2000.0, 800.0, -100.0, 300.0), start=2.0, over=0.036)])
        r = rows[("S1", 2.0)]
        for k, p in (("front", 2000.0), ("top", 800.0), ("back", -100.0), ("bottom", 300.0)):
            self.assertAlmostEqual(float(r[f"F_D_{k}_poured"]), p, places=3, msg=k)
        self.assertAlmostEqual(float(r["F_D_top_inserted"]), 872.0, places=3)
        self.assertAlmostEqual(float(r["F_D_top_diff_over_F_D"]), 0.02, places=6)
        self.assertAlmostEqual(float(r["F_D_front_diff_over_F_D"]), 0.0)
        self.assertAlmostEqual(float(r["transient_d_poured"]), 4.0)
        self.assertAlmostEqual(float(r["transient_d_inserted"]), 3.0)
        self.assertAlmostEqual(float(r["over_v_inserted"]), 0.05)
        self.assertAlmostEqual(float(r["depth_achieved_poured"]), 104.27)
        self.assertEqual((r["placement_poured"], r["placement_inserted"]), ("poured", "inserted"))
        with open(os.path.join(self.out, "TABLE.md")) as f:
            table = f.read()
        self.assertIn("| S1 | 0.1 | 2 | 3600 ± 18 | 3600 ± 18 | +0 | +0.0 | -50.91 .. +50.91 | ± 108 | 0.47 | "
                      "equivalent |", table)
        self.assertIn("| S1 | 0.1 | 2 | 105 / 104.27 | 104.27 / 104.30 | 4 / 3 | +0.036 / +0.050 | yes / yes |", table)
        self.assertIn("| S1 | 0.1 | 2 | 2000 -> 2000 (+0.0%) | 800 -> 872 (+2.0%) | -100 -> -100 (+0.0%) | "
                      "300 -> 300 (+0.0%) |", table)
        self.assertIn("1 pairs, 3 comparisons at a margin of 0.03: 3 equivalent, 0 unresolved, 0 different", table)
        self.assertIn(f"{self.ins} {self.pour} {self.out}`", table)

    def test_a_pair_that_differs_in_another_key_is_refused(self):
        make_db(self.ins, "inserted", [inserted(extra="material.kn = 3000000\n")])
        make_db(self.pour, "poured", [poured()])
        p = self.run_tool(self.ins, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("placement-compare: error: S1 mu=0.1 v=2: the two campaigns differ in material.kn", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "placement.csv")))

    def test_depths_2_d_apart_are_refused(self):
        make_db(self.ins, "inserted", [inserted(depth=102.27, achieved=102.3)])
        make_db(self.pour, "poured", [poured()])
        p = self.run_tool(self.ins, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("S1 mu=0.1 v=2: the intruder depths asked differ by 2.73 d", p.stderr)
        # Asked depths within 1 d, but the inserted intruder ended 2 d higher.
        os.remove(self.ins)
        make_db(self.ins, "inserted", [inserted(achieved=102.27)])
        p = self.run_tool(self.ins, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("S1 mu=0.1 v=2: the intruder depths achieved differ by 2.00 d", p.stderr)

    def make_places(self, places):
        """places: (shape, v, [F_D of each place]); F_L = 0.15 F_D, N = 24, errors 0.5 %."""
        path = os.path.join(self.dir.name, "places.sqlite")
        con = sqlite3.connect(path)
        con.execute(SCHEMA)
        for shape, v, drags in places:
            for k, fd in enumerate(drags):
                con.execute("INSERT INTO cases(series, shape, mu, velocity, depth, replica, status, dir, F_D, F_D_err, "
                            "F_L, F_L_err, N, N_err, steady) VALUES ('velocity', ?, 0.1, ?, 105, ?, 'done', ?, ?, ?, ?, "
                            "?, 24, 0.12, 1)", (shape, v, k, f"cases/{shape}_v{v:g}_r{k}", fd, 0.005 * fd,
                                                0.15 * fd, 0.005 * fd))
        con.commit()
        con.close()
        return path

    def test_the_poured_value_is_judged_against_the_scatter_between_places(self):
        # v = 2: places 3500 .. 3700 (SD 81.6, 4.5 times their 18 error) around the poured 3600: within.
        # v = 12: places at 3000 +- 8.2, the poured 3600: beyond the scatter. S3 has one place only: no columns.
        places = self.make_places([("S1", 2.0, [3600.0, 3500.0, 3700.0, 3600.0]),
                                   ("S1", 12.0, [3000.0, 3010.0, 2990.0, 3000.0]), ("S3", 2.0, [3600.0])])
        rows = self.compare([inserted(), inserted(v=12.0), inserted("S3")], [poured(), poured(v=12.0), poured("S3")],
                            "--replicas", places)
        a, b, c = rows[("S1", 2.0)], rows[("S1", 12.0)], rows[("S3", 2.0)]
        sd = math.sqrt(20000.0 / 3)
        self.assertEqual(a["F_D_places"], "4")
        self.assertAlmostEqual(float(a["F_D_places_sd"]), sd, places=2)
        self.assertAlmostEqual(float(a["F_D_R"]), sd / math.sqrt((18.0 ** 2 + 17.5 ** 2 + 18.5 ** 2 + 18.0 ** 2) / 4),
                               places=3)
        self.assertAlmostEqual(float(a["F_D_z_bed"]), 0.0, places=6)
        self.assertEqual(a["F_D_bed_verdict"], "within the scatter")
        self.assertAlmostEqual(float(b["F_D_z_bed"]), 600.0 / (math.sqrt(200.0 / 3) * math.sqrt(1.25)), places=2)
        self.assertEqual(b["F_D_bed_verdict"], "beyond the scatter")
        self.assertEqual(c.get("F_D_places", ""), "")
        with open(os.path.join(self.out, "TABLE.md")) as f:
            text = f.read()
        self.assertIn("## Against the scatter between places", text)
        # Pooled places' mean - poured: 0 at v = 2 and -600 / 3600 at v = 12, each weighted by
        # 1 / (SD^2 / n + max(err, SD)^2): at v = 12 the poured error 18 beats the SD 8.2.
        w2, w12 = 1 / (sd ** 2 / 4 + sd ** 2), 1 / (200.0 / 3 / 4 + 18.0 ** 2)
        mean, err = -600.0 / 3600 * w12 / (w2 + w12), 3600 ** -1 * (w2 + w12) ** -0.5
        self.assertIn(f"| F_D | {100 * mean:+.2f} % ± {100 * err:.2f} % |", text)

    def test_replicas_without_two_places_of_any_pair_are_refused(self):
        places = self.make_places([("S1", 2.0, [3600.0])])
        make_db(self.ins, "inserted", [inserted()])
        make_db(self.pour, "poured", [poured()])
        p = self.run_tool(self.ins, self.pour, self.out, "--replicas", places)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no pair's shape, mu and velocity has two done, steady replicas there", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "placement.csv")))

    def test_bad_input_is_refused(self):
        make_db(self.pour, "poured", [poured()])
        missing = os.path.join(self.dir.name, "missing.sqlite")
        p = self.run_tool(missing, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("placement-compare: error: ", p.stderr)
        self.assertIn("missing.sqlite", p.stderr)
        text = os.path.join(self.dir.name, "notes.txt")
        with open(text, "w") as f:
            f.write("not a database\n" * 100)
        p = self.run_tool(text, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("notes.txt': not a campaign database", p.stderr)
        make_db(self.ins, "inserted", [inserted("S3")])
        p = self.run_tool(self.ins, self.pour, self.out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no shape, mu and velocity is done", p.stderr)
        for args in ((self.ins,), (self.ins, self.pour, self.out, "--margin", "x"),
                     (self.ins, self.pour, self.out, "--margin", "-0.1")):
            p = self.run_tool(*args)
            self.assertEqual(p.returncode, 1, args)
            self.assertIn("placement-compare: error: ", p.stderr)


if __name__ == "__main__":
    unittest.main()
