"""What the tools that compare two campaigns case by case share.

A campaign database keeps each case's configuration as `case_spec`, one
`section.key = value` per line. Two cases form a pair only when their
configurations agree in every key but the ones the comparison is about (and
where the bed lives, which is not what it is): a tool that compared them
otherwise would report the effect of something else.
"""
import csv
import json
import math
import os
import sqlite3

# Where a bed is kept, not what it is: two campaigns may share a cache or not.
LOCATION_KEYS = ("bed.cache", "bed.file")
# Sectors of the contact angle about the body's centre (degrees; the intruder moves along +x).
SECTORS = ("front", "top", "back", "bottom")


class PairError(Exception):
    """Bad input, with a message that names the database or the key."""


def open_ro(db_path):
    """A read-only connection: a comparison never writes into a campaign."""
    try:
        return sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
    except sqlite3.Error as e:
        raise PairError(f"'{db_path}': cannot open ({e})")


def parse_spec(text):
    """A case's configuration as the database keeps it: {"section.key": "value"}."""
    spec = {}
    for line in (text or "").splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            spec[k.strip()] = v.strip()
    return spec


def check_same_but(a, b, label, differing, what):
    """Raises PairError when specs a and b differ in a key outside `differing`.

    `differing` holds full keys ("bed.width") or last parts ("surface", for
    intruder.surface); `what` names them in the message ("the surface").
    """
    for key in sorted(set(a) | set(b)):
        if key in differing or key.split(".")[-1] in differing or key in LOCATION_KEYS:
            continue
        if a.get(key) != b.get(key):
            raise PairError(f"{label}: the two campaigns differ in {key} ({a.get(key)!r} against {b.get(key)!r}), "
                            f"not only in {what}")


def z_score(m1, e1, m2, e2):
    """(m2 - m1) / sqrt(e1^2 + e2^2); nan when neither has an error."""
    s = math.hypot(e1 or 0.0, e2 or 0.0)
    return (m2 - m1) / s if s > 0 else float("nan")


def over_v(summary_text):
    """bed_drift.overburden_vx_over_v of a case's summary; nan where it has none."""
    try:
        drift = json.loads(summary_text or "{}").get("bed_drift") or {}
    except json.JSONDecodeError:
        return float("nan")
    x = drift.get("overburden_vx_over_v")
    return float(x) if x is not None else float("nan")


def drift_table(paths):
    """(case directory name, W) -> over_v, from tools/bed-drift --csv tables.

    The name alone is not a case: a study's and a finite-size series' cases
    share names (S1_mu0.1_v2_h30_r0) in boxes of different widths."""
    table = {}
    for path in paths:
        try:
            with open(path, newline="") as f:
                reader = csv.DictReader(f)
                missing = {"case", "W", "over_v"} - set(reader.fieldnames or [])
                if missing:
                    raise KeyError(", ".join(sorted(missing)))
                for r in reader:
                    table[(r["case"], float(r["W"]))] = float(r["over_v"])
        except (OSError, KeyError, ValueError) as e:
            raise PairError(f"--drift '{path}': not a tools/bed-drift table with columns case, W and over_v ({e})")
    return table


def sector_of(theta):
    """front, top, back or bottom: the 90-degree sector of a contact angle (radians)."""
    t = math.degrees(theta)
    if abs(t) < 45:
        return "front"
    if abs(t) > 135:
        return "back"
    return "top" if t > 0 else "bottom"


def drag_by_sector(profile):
    """F_D summed over each sector's bins of a case's profile_theta.csv; None when it is missing."""
    if not os.path.isfile(profile):
        return None
    sums = dict.fromkeys(SECTORS, 0.0)
    with open(profile) as f:
        for r in csv.DictReader(f):
            sums[sector_of(float(r["theta"]))] += float(r["drag"])
    return sums
