#!/usr/bin/env python3
"""Generate LAMMPS reference trajectories for dragdem's contact-law tests.

For every case in CASES this script writes tests/fixtures/lammps/<case>.in (the
LAMMPS input that was run), runs `lmp` on it in a temporary directory and
writes

  <case>.json         the case: parameters and the exact initial state
  <case>.csv          step,id,x,y,vx,vy,omega,fx,fy,torque every dump_every steps
  <case>.freeze.csv   step,fx,fy,tz: total force/torque on the frozen group
                      (only for cases with "fixed" or "moving" particles)

It then checks the run (no dangerous neighbour builds, the contact really
happens, the Coulomb cap is or is not reached where the case says so) and
prints a summary.  Standard library only; needs LAMMPS (`lmp`) on PATH or
--lmp.  The C++ tests read the outputs and never need LAMMPS;
check_fixtures.py (beside this file) replays them in pure Python.

    python3 tools/lammps-fixtures/make_fixtures.py            # all cases
    python3 tools/lammps-fixtures/make_fixtures.py head_on    # some cases
"""

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUTDIR = os.path.join(REPO, "tests", "fixtures", "lammps")

# Contact-law parameters of the paper (DESIGN.md section 1).
LAW = dict(kn=2e6, kt=2.54e6, gamma_n=3200.0, gamma_t=3200.0, limit_damping=False)
BOX = dict(xlo=0.0, xhi=20.0, ylo=0.0, yhi=20.0)


def grain(pid, x, y, d, vx=0.0, vy=0.0, omega=0.0, role="grain"):
    return dict(id=pid, role=role, x=x, y=y, vx=vx, vy=vy, omega=omega, diameter=d)


def oblique_pair():
    """d = 0.9 and 1.1, centre offset 0.4 in y, gap 0.0055 along the centre line."""
    dx = 0.9225  # sqrt(0.9225^2 + 0.4^2) = 1.00549... > 1 = R1 + R2
    return [grain(1, 9.5, 10.0, 0.9, vx=1.0, omega=-8.0),
            grain(2, 9.5 + dx, 10.4, 1.1, vx=-1.0, omega=3.0)]


def long_contact_particles():
    # grain 0.2 off-centre, 1e-5 above touching, at rest: under gravity it
    # lands after about 220 steps and then stays in contact until it rolls off.
    x_off = 0.2
    y = 10.0 + math.sqrt(1.0 - x_off * x_off) + 1e-5
    return [grain(1, 10.0, 10.0, 1.0, role="fixed"),
            grain(2, 10.0 + x_off, y, 1.0)]


CASES = [
    dict(case="head_on",
         description="Two equal grains (d = 1) colliding head on at relative speed 2; "
                     "no gravity, mu = 0.3.",
         dt=1e-5, steps=1400, dump_every=2, mu=0.3, inertia="sphere", gravity=0.0,
         skin=0.3,
         particles=[grain(1, 9.497, 10.0, 1.0, vx=1.0),
                    grain(2, 10.503, 10.0, 1.0, vx=-1.0)],
         expect=dict(cap="none")),
    dict(case="oblique_slide",
         description="Unequal grains (d = 0.9, 1.1), oblique impact (y offset 0.4) with "
                     "opposite spins, mu = 0.3: the contact slides (Coulomb cap active).",
         dt=1e-5, steps=1400, dump_every=2, mu=0.3, inertia="sphere", gravity=0.0,
         skin=0.3, particles=oblique_pair(), expect=dict(cap="reached")),
    dict(case="oblique_stick",
         description="Same geometry as oblique_slide with mu = 2: the contact sticks "
                     "(tangential force below the Coulomb cap) for part of the contact.",
         dt=1e-5, steps=1400, dump_every=2, mu=2.0, inertia="sphere", gravity=0.0,
         skin=0.3, particles=oblique_pair(), expect=dict(cap="below")),
    dict(case="oblique_disc",
         description="As oblique_slide but integrated with fix nve/sphere disc "
                     "(moment of inertia m r^2 / 2).",
         dt=1e-5, steps=1400, dump_every=2, mu=0.3, inertia="disc", gravity=0.0,
         skin=0.3, particles=oblique_pair(), expect=dict(cap="reached")),
    dict(case="fixed_disk",
         description="A spinning grain (d = 1.05) falls under gravity 1 onto a fixed "
                     "disk (d = 1) 0.45 off-centre, mu = 0.5, and slides off it.",
         dt=1e-5, steps=3000, dump_every=5, mu=0.5, inertia="sphere", gravity=1.0,
         skin=0.3,
         particles=[grain(1, 10.0, 10.0, 1.0, role="fixed"),
                    grain(2, 10.45, 10.925, 1.05, vy=-1.0, omega=4.0)],
         expect=dict(cap="any")),
    dict(case="moving_disk",
         description="A disk (d = 1) moved kinematically at velocity (2, 0) hits a "
                     "resting grain (d = 0.95) obliquely (y offset 0.3); gravity 1, "
                     "mu = 0.5.",
         dt=1e-5, steps=2000, dump_every=4, mu=0.5, inertia="sphere", gravity=1.0,
         skin=0.3, move_velocity=[2.0, 0.0],
         particles=[grain(1, 9.0, 10.0, 1.0, vx=2.0, role="moving"),
                    grain(2, 9.0 + 0.9337, 10.3, 0.95)],
         expect=dict(cap="any")),
    dict(case="long_contact",
         description="A grain (d = 1) lands at rest 0.2 off-centre on top of a fixed "
                     "disk (d = 1) under gravity 1, mu = 0.5, skin 0.002, and rolls "
                     "off in one long contact while LAMMPS rebuilds the neighbour list "
                     "many times.",
         dt=2e-5, steps=150000, dump_every=100, mu=0.5, inertia="sphere", gravity=1.0,
         skin=0.002, particles=long_contact_particles(), neighbor_stats=True,
         expect=dict(cap="any")),
]


# --------------------------------------------------------------------------- input

def f2s(v):
    """A float as LAMMPS and JSON will read it back to the same double."""
    return repr(float(v))


# Runs inside LAMMPS's embedded Python, called by `fix python/invoke ... post_force`
# BEFORE fix freeze zeroes the frozen particles' forces and torques: it records the
# total torque (and force) on the frozen group, which fix freeze does not report
# (its vector is fx, fy, fz).  Uses the C library interface through ctypes.
PY_CAPTURE = '''python frozen_capture input 1 SELF format p here """
import ctypes
_lib = ctypes.CDLL('liblammps.so.0')
_lib.lammps_extract_atom.restype = ctypes.c_void_p
_lib.lammps_extract_atom.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
_lib.lammps_extract_global.restype = ctypes.c_void_p
_lib.lammps_extract_global.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
ctypes.pythonapi.PyCapsule_GetPointer.restype = ctypes.c_void_p
ctypes.pythonapi.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
_frozen_ids = set([{ids}])
_out = open('frozen_capture.txt', 'w')
def frozen_capture(cap, vflag=0):
    p = ctypes.pythonapi.PyCapsule_GetPointer(cap, None)
    nlocal = ctypes.cast(_lib.lammps_extract_global(p, b'nlocal'), ctypes.POINTER(ctypes.c_int))[0]
    step = ctypes.cast(_lib.lammps_extract_global(p, b'ntimestep'), ctypes.POINTER(ctypes.c_int64))[0]
    tag = ctypes.cast(_lib.lammps_extract_atom(p, b'id'), ctypes.POINTER(ctypes.c_int))
    f = ctypes.cast(_lib.lammps_extract_atom(p, b'f'), ctypes.POINTER(ctypes.POINTER(ctypes.c_double)))
    t = ctypes.cast(_lib.lammps_extract_atom(p, b'torque'), ctypes.POINTER(ctypes.POINTER(ctypes.c_double)))
    fx = 0.0
    fy = 0.0
    tz = 0.0
    for i in range(nlocal):
        if tag[i] in _frozen_ids:
            fx += f[i][0]
            fy += f[i][1]
            tz += t[i][2]
    print(step, repr(fx), repr(fy), repr(tz), file=_out)
    _out.flush()
"""
'''


def lammps_input(c):
    ps = c["particles"]
    ids = lambda roles: [p["id"] for p in ps if p["role"] in roles]
    grains, frozen, moving = ids(("grain",)), ids(("fixed", "moving")), ids(("moving",))
    b = c["box"]
    L = []
    add = L.append
    add("# LAMMPS reference for dragdem: case %s" % c["case"])
    add("# generated by tools/lammps-fixtures/make_fixtures.py -- do not edit")
    add("units lj")
    add("dimension 2")
    add("atom_style sphere")
    add("boundary p f p")
    add("comm_modify vel yes")
    add("newton on")
    add("region box block %s %s %s %s -0.5 0.5" % tuple(
        f2s(b[k]) for k in ("xlo", "xhi", "ylo", "yhi")))
    add("create_box 1 box")
    for p in ps:
        add("create_atoms 1 single %s %s 0.0 units box" % (f2s(p["x"]), f2s(p["y"])))
    add("group grains id %s" % " ".join(map(str, grains)))
    if frozen:
        add("group frozen id %s" % " ".join(map(str, frozen)))
    if moving:
        add("group moving id %s" % " ".join(map(str, moving)))
    for p in ps:
        add("set atom %d diameter %s" % (p["id"], f2s(p["diameter"])))
    add("set group all density/disc 1.0")
    for p in ps:
        add("set atom %d vx %s vy %s omega 0.0 0.0 %s" % (
            p["id"], f2s(p["vx"]), f2s(p["vy"]), f2s(p["omega"])))
    add("pair_style gran/hertz/history %s %s %s %s %s 1%s" % (
        f2s(c["kn"]), f2s(c["kt"]), f2s(c["gamma_n"]), f2s(c["gamma_t"]), f2s(c["mu"]),
        " limit_damping" if c["limit_damping"] else ""))
    add("pair_coeff * *")
    add("neighbor %s bin" % f2s(c["skin"]))
    add("neigh_modify delay 0 every 1 check yes")
    add("timestep %s" % f2s(c["dt"]))
    add("write_dump all custom init.dump id mass diameter x y z vx vy vz omegax omegay "
        "omegaz modify format float %.17g sort id")
    add("fix nve grains nve/sphere%s" % (" disc" if c["inertia"] == "disc" else ""))
    if moving:
        mv = c["move_velocity"]
        add("fix mv moving move linear %s %s 0.0" % (f2s(mv[0]), f2s(mv[1])))
    if c["gravity"] != 0.0:
        add("fix grav grains gravity %s vector 0.0 -1.0 0.0" % f2s(c["gravity"]))
    if frozen:
        L.extend(PY_CAPTURE.replace("{ids}", ", ".join(map(str, frozen))).splitlines())
        add("fix cap frozen python/invoke %d post_force frozen_capture" % c["dump_every"])
        add("fix fr frozen freeze")
    add("fix e2d all enforce2d")
    add("dump d all custom %d traj.dump id x y vx vy omegaz fx fy tqz" % c["dump_every"])
    add("dump_modify d format float %.17g sort id")
    # every-step positions and forces, for the checks only (not a fixture)
    add("dump a all custom 1 check.dump id x y fx fy tqz")
    add("dump_modify a format float %.17g sort id")
    add("thermo %d" % c["dump_every"])
    if frozen:
        add("thermo_style custom step f_fr[1] f_fr[2] f_fr[3]")
    else:
        add("thermo_style custom step")
    add("thermo_modify norm no format float %.17g")
    add("run %d" % c["steps"])
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------- parsing

def read_dump(path):
    """{step: {id: [floats...]}} and the column names."""
    frames, cols = {}, None
    with open(path) as fh:
        lines = iter(fh)
        for line in lines:
            if line.startswith("ITEM: TIMESTEP"):
                step = int(next(lines))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                n = int(next(lines))
            elif line.startswith("ITEM: ATOMS"):
                cols = line.split()[2:]
                rows = {}
                for _ in range(n):
                    vals = next(lines).split()
                    rows[int(vals[0])] = [float(v) for v in vals[1:]]
                frames[step] = rows
    return frames, cols[1:]


def read_thermo(log):
    """[(step, [floats])] of the (single) run's thermo block."""
    out, on = [], False
    for line in log.splitlines():
        if line.startswith("Step"):
            on = True
            continue
        if on:
            if line.startswith("Loop time"):
                break
            v = line.split()
            out.append((int(v[0]), [float(x) for x in v[1:]]))
    return out


def log_int(log, label):
    m = re.search(r"^%s\s*=\s*(\d+)" % re.escape(label), log, re.M)
    if not m:
        raise RuntimeError("no '%s' in the LAMMPS log" % label)
    return int(m.group(1))


# --------------------------------------------------------------------------- output

def jnum(v, digits17):
    if isinstance(v, bool) or isinstance(v, int):
        return json.dumps(v)
    t = ("%.17g" % v) if digits17 else repr(float(v))
    if not any(ch in t for ch in ".en"):
        t += ".0"  # keep it a JSON float: 10 -> 10.0 (same double)
    return t


def write_json(path, meta, particles):
    keys = ["case", "description", "lammps_version", "dt", "steps", "dump_every", "kn",
            "kt", "gamma_n", "gamma_t", "mu", "limit_damping", "inertia", "gravity", "skin"]
    L = ["{"]
    for k in keys:
        v = meta[k]
        L.append(' "%s": %s,' % (k, json.dumps(v) if isinstance(v, (str, bool))
                                 else jnum(v, False)))
    b = meta["box"]
    L.append(' "box": {%s},' % ", ".join('"%s": %s' % (k, jnum(b[k], False))
                                          for k in ("xlo", "xhi", "ylo", "yhi")))
    if "move_velocity" in meta:
        L.append(' "move_velocity": [%s],' % ", ".join(jnum(v, False)
                                                       for v in meta["move_velocity"]))
    for k in ("neighbor_builds", "dangerous_builds"):
        if k in meta:
            L.append(' "%s": %d,' % (k, meta[k]))
    L.append(' "particles": [')
    prow = []
    for p in particles:
        fields = ['"id": %d' % p["id"], '"role": "%s"' % p["role"]]
        fields += ['"%s": %s' % (k, jnum(p[k], True))
                   for k in ("x", "y", "vx", "vy", "omega", "diameter", "mass")]
        prow.append("  {" + ", ".join(fields) + "}")
    L.append(",\n".join(prow))
    L.append(" ]")
    L.append("}")
    text = "\n".join(L) + "\n"
    json.loads(text)  # must be valid JSON
    with open(path, "w") as fh:
        fh.write(text)


# --------------------------------------------------------------------------- checks

def analyse(c, full, particles, thermo_full, captured):
    """Contact statistics and the Coulomb-cap check on the every-step dump.

    All cases are two-body.  The pair force on the grain is its dumped force minus
    gravity (two grains: grain 1's force, no gravity)."""
    a, b = particles
    ra, rb = a["diameter"] / 2.0, b["diameter"] / 2.0
    radsum = ra + rb
    # body g is a grain; o is the other body
    g, o = (b, a) if a["role"] != "grain" else (a, b)
    rg = g["diameter"] / 2.0
    mu, grav = c["mu"], c["gravity"]
    contact_steps, intervals, prev = [], 0, False
    ratios = []
    for step in sorted(full):
        fr = full[step]
        xg, yg, fx, fy, tq = fr[g["id"]]
        xo, yo = fr[o["id"]][0], fr[o["id"]][1]
        dx, dy = xg - xo, yg - yo
        rsq = dx * dx + dy * dy
        touching = rsq < radsum * radsum
        if touching:
            contact_steps.append(step)
            if not prev:
                intervals += 1
        prev = touching
        if not touching:
            if step > 0 and (fx != 0.0 or abs(fy + g["mass"] * grav) > 1e-12 or tq != 0.0):
                raise RuntimeError("%s: force without contact at step %d" % (c["case"], step))
            continue
        if step == 0:
            raise RuntimeError("%s: bodies touch at step 0" % c["case"])
        fy_pair = fy + g["mass"] * grav
        r = math.sqrt(rsq)
        nx, ny = dx / r, dy / r
        fn = fx * nx + fy_pair * ny
        ftx, fty = fx - fn * nx, fy_pair - fn * ny
        ft = math.hypot(ftx, fty)
        ft_torque = abs(tq) / rg  # |T| from the torque, T = (d x F_t)/r
        if fn != 0.0:
            ratios.append((step, ft / (mu * abs(fn)), ft_torque / (mu * abs(fn)), fn, ft))
    at_cap = [s for s in ratios if abs(s[1] - 1.0) < 1e-9]
    below = [s for s in ratios if s[1] < 1.0 - 1e-6 and s[4] > 1e-9 * abs(s[3])]
    # runs of consecutive contact steps at the cap ("slide") or below it ("stick")
    phases = []
    for st, ratio, _, _, _ in ratios:
        state = "slide" if abs(ratio - 1.0) < 1e-9 else "stick"
        if phases and phases[-1][0] == state and phases[-1][2] == st - 1:
            phases[-1][2] = st
        else:
            phases.append([state, st, st])
    res = dict(contact_steps=len(contact_steps), intervals=intervals, phases=phases,
               first=contact_steps[0] if contact_steps else None,
               last=contact_steps[-1] if contact_steps else None,
               at_cap=len(at_cap), below_cap=len(below),
               max_ratio=max((s[1] for s in ratios), default=0.0),
               max_ratio_torque=max((s[2] for s in ratios), default=0.0),
               max_fn=max((abs(s[3]) for s in ratios), default=0.0),
               final_sep=None)
    last = full[max(full)]
    dx = last[g["id"]][0] - last[o["id"]][0]
    dy = last[g["id"]][1] - last[o["id"]][1]
    res["final_gap"] = math.sqrt(dx * dx + dy * dy) - radsum
    if at_cap:
        res["cap_example"] = at_cap[len(at_cap) // 2]
    if below:
        res["below_example"] = below[len(below) // 2]
    # frozen partner: the freeze force must be minus the pair force on the grain
    if thermo_full is not None:
        worst = 0.0
        for step, vals in thermo_full:
            if step not in full:
                continue
            fxg, fyg = full[step][g["id"]][2], full[step][g["id"]][3] + g["mass"] * grav
            worst = max(worst, abs(vals[0] + fxg), abs(vals[1] + fyg))
        res["freeze_vs_grain"] = worst
    # the captured torque on the frozen body is -R_o T, the grain's is -R_g T
    if captured is not None:
        ro = o["diameter"] / 2.0
        worst = 0.0
        for step, (_, _, tz) in captured.items():
            tg = full[step][g["id"]][4]
            worst = max(worst, abs(tz - tg * ro / rg) / max(abs(tz), 1e-300)
                        if tz != 0.0 or tg != 0.0 else 0.0)
        res["torque_relation"] = worst
        if worst > 1e-12:
            raise RuntimeError("%s: frozen torque != (R_o/R_g) grain torque (%.3g)"
                               % (c["case"], worst))
    # replay LAMMPS's neighbour check (rebuild when any atom moved more than skin/2
    # since the last build) to count the rebuilds that happen during the contact
    trig = 0.25 * c["skin"] * c["skin"]
    ref = {pid: v[:2] for pid, v in full[0].items()}
    builds = []
    for step in sorted(full)[1:]:
        fr = full[step]
        if any((fr[pid][0] - ref[pid][0]) ** 2 + (fr[pid][1] - ref[pid][1]) ** 2 > trig
               for pid in fr):
            builds.append(step)
            ref = {pid: v[:2] for pid, v in fr.items()}
    res["replayed_builds"] = len(builds)
    res["builds_in_contact"] = sum(1 for b in builds if res["first"] <= b <= res["last"])
    exp = c["expect"]["cap"]
    if res["contact_steps"] < 100:
        raise RuntimeError("%s: only %d contact steps" % (c["case"], res["contact_steps"]))
    if exp == "reached" and not at_cap:
        raise RuntimeError("%s: Coulomb cap never reached" % c["case"])
    if exp == "below" and not below:
        raise RuntimeError("%s: never below the Coulomb cap" % c["case"])
    if res["final_gap"] <= 0.0:
        raise RuntimeError("%s: still in contact at the end" % c["case"])
    return res


# --------------------------------------------------------------------------- driver

def run_case(c, lmp, keep):
    name = c["case"]
    c = dict(LAW, box=dict(BOX), **c)
    if c["steps"] % c["dump_every"]:
        raise RuntimeError("%s: steps must be a multiple of dump_every" % name)
    text = lammps_input(c)
    with open(os.path.join(OUTDIR, name + ".in"), "w") as fh:
        fh.write(text)
    tmp = tempfile.mkdtemp(prefix="dragdem-lmp-%s-" % name)
    try:
        shutil.copy(os.path.join(OUTDIR, name + ".in"), os.path.join(tmp, "in.lmp"))
        proc = subprocess.run([lmp, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"],
                              cwd=tmp, capture_output=True, text=True)
        log = open(os.path.join(tmp, "log.lammps")).read() if os.path.exists(
            os.path.join(tmp, "log.lammps")) else ""
        if proc.returncode != 0 or "ERROR" in log:
            raise RuntimeError("%s: lmp failed (rc %d)\n%s\n%s" % (
                name, proc.returncode, log[-3000:], proc.stderr[-2000:]))
        version = re.search(r"LAMMPS \(([^)]*)\)", log).group(1).split(" - ")[0].strip()
        builds, dangerous = log_int(log, "Neighbor list builds"), log_int(log, "Dangerous builds")
        if dangerous != 0:
            raise RuntimeError("%s: %d dangerous neighbour builds" % (name, dangerous))

        # the exact initial state LAMMPS started from
        init, icols = read_dump(os.path.join(tmp, "init.dump"))
        init = init[0]
        particles = []
        for p in c["particles"]:
            v = dict(zip(icols, init[p["id"]]))
            q = dict(id=p["id"], role=p["role"], x=v["x"], y=v["y"], vx=v["vx"],
                     vy=v["vy"], omega=v["omegaz"], diameter=v["diameter"], mass=v["mass"])
            for k in ("x", "y", "vx", "vy", "omega", "diameter"):
                if q[k] != float(p[k]):
                    raise RuntimeError("%s: id %d %s read back %r != %r" % (
                        name, p["id"], k, q[k], p[k]))
            if v["z"] != 0.0 or v["vz"] != 0.0 or v["omegax"] != 0.0 or v["omegay"] != 0.0:
                raise RuntimeError("%s: out-of-plane initial state" % name)
            if p["role"] != "grain":
                mv = c.get("move_velocity", [0.0, 0.0]) if p["role"] == "moving" else [0.0, 0.0]
                if (q["vx"], q["vy"], q["omega"]) != (mv[0], mv[1], 0.0):
                    raise RuntimeError("%s: id %d initial velocity must be %r" % (
                        name, p["id"], mv))
            particles.append(q)

        # trajectory
        frames, cols = read_dump(os.path.join(tmp, "traj.dump"))
        want = list(range(0, c["steps"] + 1, c["dump_every"]))
        if sorted(frames) != want:
            raise RuntimeError("%s: dumped steps differ from 0..steps/dump_every" % name)
        order = ["x", "y", "vx", "vy", "omegaz", "fx", "fy", "tqz"]
        idx = [cols.index(k) for k in order]
        with open(os.path.join(OUTDIR, name + ".csv"), "w") as fh:
            fh.write("step,id,x,y,vx,vy,omega,fx,fy,torque\n")
            for step in want:
                for pid in sorted(frames[step]):
                    vals = frames[step][pid]
                    fh.write("%d,%d,%s\n" % (step, pid, ",".join(
                        "%.17g" % vals[i] for i in idx)))

        full, fcols = read_dump(os.path.join(tmp, "check.dump"))
        full = {s: {pid: [r[fcols.index(k)] for k in ("x", "y", "fx", "fy", "tqz")]
                    for pid, r in rows.items()} for s, rows in full.items()}
        thermo = read_thermo(log)
        has_frozen = any(p["role"] != "grain" for p in particles)
        freeze_check = None
        if has_frozen:
            if [s for s, _ in thermo] != want:
                raise RuntimeError("%s: thermo steps differ from the dump steps" % name)
            cap = {}
            for line in open(os.path.join(tmp, "frozen_capture.txt")):
                s, fx, fy, tz = line.split()
                cap[int(s)] = (float(fx), float(fy), float(tz))
            # fix python/invoke is not called at the setup force evaluation (step 0);
            # at step 0 nothing touches, so the torque there is zero.
            if 0 not in cap:
                if thermo[0][1][:2] != [0.0, 0.0]:
                    raise RuntimeError("%s: nonzero freeze force at step 0" % name)
                cap[0] = (0.0, 0.0, 0.0)
            worst = 0
            with open(os.path.join(OUTDIR, name + ".freeze.csv"), "w") as fh:
                fh.write("step,fx,fy,tz\n")
                for step, vals in thermo:
                    fx, fy = vals[0], vals[1]
                    if (cap[step][0], cap[step][1]) != (fx, fy):
                        worst += 1
                    fh.write("%d,%.17g,%.17g,%.17g\n" % (step, fx, fy, cap[step][2]))
            if worst:
                raise RuntimeError("%s: captured frozen force differs from fix freeze at "
                                   "%d steps" % (name, worst))
            if any(v[2] != 0.0 for _, v in thermo):
                raise RuntimeError("%s: nonzero f_fr[3] (fz)" % name)
            freeze_check = cap
        stats = analyse(c, full, particles, thermo if has_frozen else None, freeze_check)
        if stats["replayed_builds"] != builds:
            raise RuntimeError("%s: replayed %d neighbour builds, LAMMPS reported %d"
                               % (name, stats["replayed_builds"], builds))

        meta = dict(c, lammps_version=version)
        if c.get("neighbor_stats"):
            meta["neighbor_builds"], meta["dangerous_builds"] = builds, dangerous
            meta["description"] = c["description"] + (
                " LAMMPS reported %d neighbour list builds over the run (%d dangerous), "
                "%d of them during the contact (steps %d-%d)."
                % (builds, dangerous, stats["builds_in_contact"], stats["first"],
                   stats["last"]))
        write_json(os.path.join(OUTDIR, name + ".json"), meta, particles)
        stats.update(builds=builds, dangerous=dangerous, version=version,
                     csv_bytes=os.path.getsize(os.path.join(OUTDIR, name + ".csv")))
        return stats
    finally:
        if keep:
            print("kept", tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cases", nargs="*", help="case names (default: all)")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "lmp", help="LAMMPS binary")
    ap.add_argument("--keep", action="store_true", help="keep the temporary run directories")
    args = ap.parse_args()
    names = [c["case"] for c in CASES]
    for n in args.cases:
        if n not in names:
            ap.error("unknown case %s (known: %s)" % (n, ", ".join(names)))
    os.makedirs(OUTDIR, exist_ok=True)
    ok = True
    for c in CASES:
        if args.cases and c["case"] not in args.cases:
            continue
        try:
            s = run_case(c, args.lmp, args.keep)
        except RuntimeError as e:
            print("FAIL", e, file=sys.stderr)
            ok = False
            continue
        line = ("%-14s steps %6d  contact %6d steps in %d interval(s) [%s..%s]  "
                "builds %d dangerous %d  cap: reached %d below %d max|Ft|/mu|Fn| %.15f  "
                "csv %d B" % (c["case"], c["steps"], s["contact_steps"], s["intervals"],
                              s["first"], s["last"], s["builds"], s["dangerous"],
                              s["at_cap"], s["below_cap"], s["max_ratio"], s["csv_bytes"]))
        if "freeze_vs_grain" in s:
            line += "  |f_freeze + f_pair| %.3g  tz rel.err %.3g" % (
                s["freeze_vs_grain"], s["torque_relation"])
        line += "  builds in contact %d" % s["builds_in_contact"]
        print(line)
        for k in ("cap_example", "below_example"):
            if k in s:
                st, ratio, ratio_t, fn, ft = s[k]
                print("    %s: step %d  Fn %.6g  |Ft| %.6g  |Ft|/(mu|Fn|) %.15f "
                      "(from torque %.15f)" % (k, st, fn, ft, ratio, ratio_t))
        if c["expect"]["cap"] != "none":
            ph = s["phases"]
            print("    phases: " + ", ".join("%s %d-%d" % tuple(p) for p in ph[:8])
                  + (" ... (%d phases)" % len(ph) if len(ph) > 8 else ""))
        print("    final gap %.4g, max |Fn| %.4g" % (s["final_gap"], s["max_fn"]))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
