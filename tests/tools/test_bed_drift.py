"""tools/bed-drift on synthetic beds: an overburden that slides as a plug is
measured as one (its end velocity over v, its median displacement, wrapped
periodically), a bed at rest as at rest, grains that are not the bed's are
refused, and so is a data folder with no case in it."""
import importlib.machinery
import importlib.util
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "bed-drift")
loader = importlib.machinery.SourceFileLoader("bed_drift", TOOL)
spec = importlib.util.spec_from_loader("bed_drift", loader)
bed_drift = importlib.util.module_from_spec(spec)
loader.exec_module(bed_drift)


def bed(n=3000, width=100.0, depth=60.0, seed=3):
    rng = np.random.default_rng(seed)
    return np.arange(n), rng.uniform(0, width, n), rng.uniform(0.5, depth, n)


class BedDrift(unittest.TestCase):
    def test_a_plug_above_the_intruder(self):
        ids, x, y = bed()
        yc = 30.0
        over = y > yc + 10
        x1 = np.where(over, (x + 45.0) % 100.0, x)           # the overburden slid 45 d, wrapped
        vx1 = np.where(over, 1.5, 0.0)
        shuffle = np.random.default_rng(4).permutation(len(ids))  # any order at the end
        o, b, dx = bed_drift.drift(ids, x, y, ids[shuffle], x1[shuffle], vx1[shuffle], 100.0, yc)
        self.assertAlmostEqual(o, 1.5)
        self.assertAlmostEqual(b, 0.0)
        self.assertAlmostEqual(dx, 45.0)
        # A slide past half the box reads as one the other way: the tool leaves dx/L out there.
        x2 = np.where(over, (x + 60.0) % 100.0, x)
        self.assertAlmostEqual(bed_drift.drift(ids, x, y, ids, x2, vx1, 100.0, yc)[2], -40.0)

    def test_a_bed_at_rest_and_grains_that_are_not_the_beds(self):
        ids, x, y = bed()
        o, b, dx = bed_drift.drift(ids, x, y, ids, x, np.zeros_like(x), 100.0, 30.0)
        self.assertEqual((o, b, dx), (0.0, 0.0, 0.0))
        with self.assertRaises(ValueError):
            bed_drift.drift(ids, x, y, ids + 1, x, np.zeros_like(x), 100.0, 30.0)
        with self.assertRaises(ValueError):       # an intruder above every grain
            bed_drift.drift(ids, x, y, ids, x, np.zeros_like(x), 100.0, 80.0)

    def test_no_case_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run([sys.executable, TOOL, d], capture_output=True, text=True)
            self.assertEqual(p.returncode, 1)
            self.assertIn("bed-drift: error:", p.stderr)
            p = subprocess.run([sys.executable, TOOL, d, "--bogus"], capture_output=True, text=True)
            self.assertIn("unknown argument", p.stderr)


if __name__ == "__main__":
    unittest.main()
