"""tools/replica-check on synthetic campaigns whose true error is known.

Replica means are drawn with a known standard deviation sigma; the runs'
reported errors are sigma (right), sigma / 2 (too small) or 2 sigma (too
large). The tool must call each what it is, and refuse bad input.
"""
import json
import os
import random
import sqlite3
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "replica-check")


def make_db(path, error_scale, cases=6, replicas=6, seed=1, shift=0.0):
    rng = random.Random(seed)
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE cases(series TEXT, shape TEXT, mu REAL, velocity REAL, depth REAL, replica INTEGER,"
                " status TEXT, summary TEXT)")
    for c in range(cases):
        for r in range(replicas):
            means = {}
            for q, (mean, sigma) in {"F_D": (500.0, 15.0), "F_L": (20.0, 8.0), "N": (18.0, 0.4)}.items():
                means[q] = {"mean": rng.gauss(mean + (shift if q == "F_D" else 0.0), sigma), "stderr": error_scale * sigma,
                            "stderr_blocking": 0.5 * sigma}
            s = {"means": means, "steady_state": {"reached": True}}
            con.execute("INSERT INTO cases VALUES ('replicas', ?, 0.1, ?, 30, ?, 'done', ?)",
                        (f"S{c + 1}", 1.0 + c, r, json.dumps(s)))
    con.commit()
    con.close()


def run(db):
    return subprocess.run([sys.executable, TOOL, db], capture_output=True, text=True)


class ReplicaCheck(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def report(self, scale):
        db = os.path.join(self.dir.name, f"c{scale}.sqlite")
        make_db(db, scale)
        p = run(db)
        self.assertEqual(p.returncode, 0, p.stderr)
        return p.stdout

    def test_right_errors_hold_up_and_halved_ones_do_not(self):
        out = self.report(1.0)
        self.assertEqual(out.count("autocorrelation (reported): pooled R"), 3)
        for line in out.splitlines():
            if line.startswith("- autocorrelation"):
                self.assertIn("the errors hold up", line)
            if line.startswith("- blocking"):
                self.assertIn("are too small", line)  # blocking's column is half of sigma here

    def test_too_small_and_too_large(self):
        small = [l for l in self.report(0.5).splitlines() if l.startswith("- autocorrelation")]
        self.assertTrue(all("are too small" in l for l in small), small)
        large = [l for l in self.report(2.0).splitlines() if l.startswith("- autocorrelation")]
        self.assertTrue(all("are too large" in l for l in large), large)

    def test_against_finds_a_shift_and_no_shift(self):
        a = os.path.join(self.dir.name, "a.sqlite")
        same = os.path.join(self.dir.name, "same.sqlite")
        shifted = os.path.join(self.dir.name, "shifted.sqlite")
        make_db(a, 1.0, seed=1)
        make_db(same, 1.0, seed=4)  # other draws of the same truth (a seed with 0 of 6 false alarms; 5 % each)
        make_db(shifted, 1.0, seed=3, shift=60.0)  # F_D 60 higher: 4 sigma per replica, ~10 over six
        p = subprocess.run([sys.executable, TOOL, a, "--against", same], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        fd = [l for l in p.stdout.splitlines() if "| F_D |" in l]
        self.assertEqual(len(fd), 6)
        self.assertTrue(all("no change" in l for l in fd), fd)
        p = subprocess.run([sys.executable, TOOL, a, "--against", shifted], capture_output=True, text=True)
        fd = [l for l in p.stdout.splitlines() if "| F_D |" in l]
        self.assertTrue(all("changed" in l for l in fd), fd)

    def test_bad_input_is_refused(self):
        self.assertEqual(run(os.path.join(self.dir.name, "missing.sqlite")).returncode, 1)
        db = os.path.join(self.dir.name, "one.sqlite")
        make_db(db, 1.0, replicas=1)
        p = run(db)
        self.assertEqual(p.returncode, 1)
        self.assertIn("no case has two done replicas", p.stderr)


if __name__ == "__main__":
    unittest.main()
