#!/usr/bin/env python3
"""Replay every LAMMPS fixture in pure Python and compare bit for bit.

An independent check that tests/fixtures/lammps/ is self-contained: starting only
from <case>.json it re-implements gran/hertz/history + fix nve/sphere (+ fix
gravity, fix freeze, fix move linear) in the operation order of the LAMMPS
source (see /work/shared/lammps-contact.md) and compares every value of
<case>.csv and <case>.freeze.csv.  Standard library only; no LAMMPS needed.

    python3 tools/lammps-fixtures/check_fixtures.py [case ...]
"""

import csv
import glob
import json
import math
import os
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FIXDIR = os.path.join(REPO, "tests", "fixtures", "lammps")


def replay(case):
    P = case["particles"]
    n = len(P)
    dt = case["dt"]
    dtf = 0.5 * dt
    inertia = 0.5 if case["inertia"] == "disc" else 0.4
    dtfrotate = dtf / inertia
    kn, kt, gn, gt, mu = (case[k] for k in ("kn", "kt", "gamma_n", "gamma_t", "mu"))
    g = case["gravity"]
    yacc = g * -1.0
    role = [p["role"] for p in P]
    frozen = [r != "grain" for r in role]
    x = [[p["x"], p["y"]] for p in P]
    x0 = [list(q) for q in x]
    v = [[p["vx"], p["vy"]] for p in P]
    w = [p["omega"] for p in P]
    rad = [p["diameter"] / 2.0 for p in P]
    m = [p["mass"] for p in P]
    mv = case.get("move_velocity", [0.0, 0.0])
    shear = {}

    def forces(update):
        f = [[0.0, 0.0] for _ in range(n)]
        t = [0.0] * n
        for i in range(n):
            for j in range(i + 1, n):
                delx, dely = x[i][0] - x[j][0], x[i][1] - x[j][1]
                rsq = delx * delx + dely * dely
                radsum = rad[i] + rad[j]
                if rsq >= radsum * radsum:
                    shear.pop((i, j), None)
                    continue
                r = math.sqrt(rsq)
                rinv = 1.0 / r
                rsqinv = 1.0 / rsq
                vr1, vr2 = v[i][0] - v[j][0], v[i][1] - v[j][1]
                vnnr = vr1 * delx + vr2 * dely
                vt1 = vr1 - delx * vnnr * rsqinv
                vt2 = vr2 - dely * vnnr * rsqinv
                wr3 = (rad[i] * w[i] + rad[j] * w[j]) * rinv
                meff = m[i] * m[j] / (m[i] + m[j])
                if frozen[i]:
                    meff = m[j]
                if frozen[j]:
                    meff = m[i]
                damp = meff * gn * vnnr * rsqinv
                ccel = kn * (radsum - r) * rinv - damp
                polyhertz = math.sqrt((radsum - r) * rad[i] * rad[j] / radsum)
                ccel *= polyhertz
                if case["limit_damping"] and ccel < 0.0:
                    ccel = 0.0
                vtr1 = vt1 - (0.0 - dely * wr3)
                vtr2 = vt2 - (delx * wr3 - 0.0)
                s = shear.setdefault((i, j), [0.0, 0.0])
                if update:
                    s[0] += vtr1 * dt
                    s[1] += vtr2 * dt
                shrmag = math.sqrt(s[0] * s[0] + s[1] * s[1])
                rsht = (s[0] * delx + s[1] * dely) * rsqinv
                if update:
                    s[0] -= rsht * delx
                    s[1] -= rsht * dely
                fs1 = -polyhertz * (kt * s[0] + meff * gt * vtr1)
                fs2 = -polyhertz * (kt * s[1] + meff * gt * vtr2)
                fs = math.sqrt(fs1 * fs1 + fs2 * fs2)
                fn = mu * abs(ccel * r)
                if fs > fn:
                    if shrmag != 0.0:
                        s[0] = (fn / fs) * (s[0] + meff * gt * vtr1 / kt) - meff * gt * vtr1 / kt
                        s[1] = (fn / fs) * (s[1] + meff * gt * vtr2 / kt) - meff * gt * vtr2 / kt
                        fs1 *= fn / fs
                        fs2 *= fn / fs
                    else:
                        fs1 = fs2 = 0.0
                fx = delx * ccel + fs1
                fy = dely * ccel + fs2
                tor3 = rinv * (delx * fs2 - dely * fs1)
                f[i][0] += fx
                f[i][1] += fy
                t[i] -= rad[i] * tor3
                f[j][0] -= fx
                f[j][1] -= fy
                t[j] -= rad[j] * tor3
        # fix freeze: record, then zero; fix gravity on grains
        ff = [0.0, 0.0, 0.0]
        for i in range(n):
            if frozen[i]:
                ff[0] += f[i][0]
                ff[1] += f[i][1]
                ff[2] += t[i]
                f[i] = [0.0, 0.0]
                t[i] = 0.0
            elif g != 0.0:
                f[i][1] += m[i] * yacc
        return f, t, ff

    f, t, ff = forces(False)
    out = {0: ([list(q) for q in x], [list(q) for q in v], list(w),
               [list(q) for q in f], list(t), ff)}
    for step in range(1, case["steps"] + 1):
        for i in range(n):
            if role[i] == "grain":
                dtfm = dtf / m[i]
                v[i][0] += dtfm * f[i][0]
                v[i][1] += dtfm * f[i][1]
                x[i][0] += dt * v[i][0]
                x[i][1] += dt * v[i][1]
                w[i] += dtfrotate / (rad[i] * rad[i] * m[i]) * t[i]
            elif role[i] == "moving":
                delta = step * dt
                v[i] = [mv[0], mv[1]]
                x[i] = [x0[i][0] + mv[0] * delta, x0[i][1] + mv[1] * delta]
        f, t, ff = forces(True)
        for i in range(n):
            if role[i] == "grain":
                dtfm = dtf / m[i]
                v[i][0] += dtfm * f[i][0]
                v[i][1] += dtfm * f[i][1]
                w[i] += dtfrotate / (rad[i] * rad[i] * m[i]) * t[i]
        if step % case["dump_every"] == 0:
            out[step] = ([list(q) for q in x], [list(q) for q in v], list(w),
                         [list(q) for q in f], list(t), ff)
    return out


def check(name):
    base = os.path.join(FIXDIR, name)
    case = json.load(open(base + ".json"))
    ids = [p["id"] for p in case["particles"]]
    sim = replay(case)
    worst, nval = 0.0, 0
    for row in csv.DictReader(open(base + ".csv")):
        xs, vs, ws, fs, ts, _ = sim[int(row["step"])]
        k = ids.index(int(row["id"]))
        ours = [xs[k][0], xs[k][1], vs[k][0], vs[k][1], ws[k], fs[k][0], fs[k][1], ts[k]]
        theirs = [float(row[c]) for c in ("x", "y", "vx", "vy", "omega", "fx", "fy", "torque")]
        for a, b in zip(ours, theirs):
            nval += 1
            if a != b:
                worst = max(worst, abs(a - b) / max(abs(b), 1e-300))
    if os.path.exists(base + ".freeze.csv"):
        for row in csv.DictReader(open(base + ".freeze.csv")):
            ff = sim[int(row["step"])][5]
            for a, c in zip(ff, ("fx", "fy", "tz")):
                nval += 1
                b = float(row[c])
                if a != b:
                    worst = max(worst, abs(a - b) / max(abs(b), 1e-300))
    return worst, nval


def main():
    names = sys.argv[1:] or sorted(os.path.basename(p)[:-5]
                                   for p in glob.glob(os.path.join(FIXDIR, "*.json")))
    bad = 0
    for name in names:
        worst, nval = check(name)
        print("%-14s %7d values  max rel. diff %s" % (
            name, nval, "0 (bit-identical)" if worst == 0.0 else "%.3g" % worst))
        bad += worst != 0.0
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
