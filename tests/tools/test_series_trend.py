"""tools/series-trend on synthetic runs: a flat drag gives 1 in every eighth but the
first, a drag falling linearly along the run gives the eighths a linear fall must
give, bins of travel (--bin) line runs up by distance, gzip and plain series are
both read, and bad input is refused. Sample i is at t = i + 1."""
import gzip
import os
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "series-trend")


def write_series(path, drag):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    text = "t,x,F_D,F_L,torque,N\n" + "".join(f"{i + 1},0,{d},0,0,1\n" for i, d in enumerate(drag))
    if path.endswith(".gz"):
        with gzip.open(path, "wt") as f:
            f.write(text)
    else:
        with open(path, "w") as f:
            f.write(text)


def table_row(out, v):
    for line in out.splitlines():
        if line.startswith(f"| {v} |"):
            return [c.strip() for c in line.strip("|").split("|")]
    return None


class SeriesTrend(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.data = self.dir.name
        cases = os.path.join(self.data, "cases", "velocity")
        # v = 1: flat at 100 after a start at 300 (the first eighth); two cases, one gzipped.
        for name, ext in (("S1_mu0.1_v1_h30_r0", "csv"), ("S3_mu0.1_v1_h30_r0", "csv.gz")):
            write_series(os.path.join(cases, name, "series." + ext), [300.0] * 100 + [100.0] * 700)
        # v = 16: falls linearly from 200 to 40 over 800 samples, one sample per 0.2.
        write_series(os.path.join(cases, "S1_mu0.1_v16_h30_r0", "series.csv"), [200.0 - 0.2 * i for i in range(800)])
        write_series(os.path.join(cases, "S3_mu0.1_v16_h30_r0", "series.csv"), [200.0 - 0.2 * i for i in range(800)])

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def test_flat_and_falling_runs(self):
        p = self.run_tool(self.data)
        self.assertEqual(p.returncode, 0, p.stderr)
        flat = table_row(p.stdout, "1")
        self.assertEqual(flat[1], "2")
        self.assertEqual(flat[2], "3.000 ± 0.000")
        for cell in flat[3:]:
            self.assertEqual(cell, "1.000 ± 0.000")
        # Eighth k (0-based) of a line falling by 20 per eighth has mean 190 - 20 k; eighths 2..7 average 120.
        falling = table_row(p.stdout, "16")
        for k, cell in enumerate(falling[2:]):
            self.assertAlmostEqual(float(cell.split(" ± ")[0]), (190.1 - 20 * k) / 120.1, places=3)
        p = self.run_tool(self.data, "--from-velocity", "4")
        self.assertIsNone(table_row(p.stdout, "1"))
        self.assertIsNotNone(table_row(p.stdout, "16"))

    def test_bins_of_travel(self):
        p = self.run_tool(self.data, "--bin", "100")
        self.assertEqual(p.returncode, 0, p.stderr)
        # v = 1: travel = t, so 0-100 d holds the 100 samples at 300, the seven bins after them 100.
        flat = table_row(p.stdout, "1")
        self.assertEqual(flat[2:10], ["3.000 ± 0.000"] + ["1.000 ± 0.000"] * 7)
        self.assertEqual(set(flat[10:]), {"–"})        # v = 1 never reached the v = 16 runs' bins
        # v = 16: 100 d is 6.25 samples, so a bin's mean wanders; bin 0 (t = 1 .. 6) and
        # the reference (eighths 2 .. 7, mean 120.1) are exact.
        falling = table_row(p.stdout, "16")
        self.assertAlmostEqual(float(falling[2].split(" ± ")[0]), (200.0 - 0.2 * 2.5) / 120.1, places=3)
        self.assertEqual(len(falling), 2 + 128)        # 800 samples x 16 d = 12800 d
        header = next(l for l in p.stdout.splitlines() if l.startswith("| v |"))
        self.assertIn("| 0-100 d | 100-200 d |", header)
        self.assertEqual(self.run_tool(self.data, "--bin", "0").returncode, 1)
        self.assertIn("positive bin width", self.run_tool(self.data, "--bin", "x").stderr)

    def test_bad_input_is_refused(self):
        self.assertEqual(self.run_tool().returncode, 1)
        p = self.run_tool(os.path.join(self.data, "nowhere"))
        self.assertEqual(p.returncode, 1)
        self.assertIn("no case with a series", p.stderr)
        self.assertEqual(self.run_tool(self.data, "--bogus").returncode, 1)


if __name__ == "__main__":
    unittest.main()
