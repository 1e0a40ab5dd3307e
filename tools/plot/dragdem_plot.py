#!/usr/bin/env python3
"""The paper's figures from what `dragdem plot` wrote (docs/analysis.md).

Usage: dragdem_plot.py --data DIR --out DIR

DIR (written by `dragdem plot`, normally OUT/plot-data) holds:
  spec.json             figure sizes (inches, dpi), regime bounds, the main depth, Fig. 9's friction
  velocity_points.csv   one row per (shape, mu, velocity, depth) of the velocity series
  depth_points.csv      the same for the depth series
  table1.csv            the fits (eps and N0 are drawn over the contact data)
  depth_fits.csv        F_D = a + b h per (shape, mu, velocity)
  profiles.csv          angular profiles for Fig. 9

Writes OUT/<figure>.png and .pdf for
  fig3_drag           F_D vs v, log-log, one panel per friction, insets F_D / v^2 at high v
  fig4_contacts       N vs v, semi-log, with the fits N0 exp(eps v)
  fig5_lift           F_L vs v
  fig7_depth          F_D (log-log, slope-1 guide) and F_L vs depth, one column per velocity
  fig9a_drag_profile  F_D,theta / F_D vs theta, one panel per shape, a curve per velocity
  fig9b_lift_profile  F_L,theta vs theta, likewise
and DIR/figures.json listing what was drawn (with pixel sizes) and what was
skipped (and why). Every PNG is exactly width_in*dpi x height_in*dpi pixels
(no tight bounding box). Error bars are one standard error; hollow markers
are cases that reached no steady state (not used in any fit).
Needs matplotlib and numpy (Debian: python3-matplotlib).
"""
import argparse
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    import numpy as np
except ImportError as e:  # pragma: no cover - reported to the user
    sys.stderr.write(f"dragdem_plot.py: {e}; install matplotlib and numpy (Debian: apt-get install python3-matplotlib)\n")
    sys.exit(2)

SHAPES = ["S1", "S2", "S3", "S4", "S5", "S6", "S7"]
NAMES = {
    "S1": "S1 square",
    "S2": "S2 rectangle",
    "S3": "S3 disk",
    "S4": "S4 ellipse (major along x)",
    "S5": "S5 ellipse (minor along x)",
    "S6": "S6 triangle, face forward",
    "S7": "S7 triangle, vertex forward",
}
MARKERS = {"S1": "s", "S2": "D", "S3": "o", "S4": "h", "S5": "p", "S6": "<", "S7": ">"}
COLORS = dict(zip(SHAPES, plt.get_cmap("tab10").colors))


def style(shape):
    return dict(color=COLORS.get(shape, "k"), marker=MARKERS.get(shape, "x"))


def read_csv(path):
    if not os.path.exists(path):
        return []
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out = {}
            for k, v in r.items():
                try:
                    out[k] = float(v)
                except (TypeError, ValueError):
                    out[k] = v
            rows.append(out)
    return rows


def err(x):
    return 0.0 if x is None or not math.isfinite(x) else x


def plain_log_labels(ax, which="y"):
    """Plain numbers (not 6x10^1) on a log axis that spans less than two decades."""
    lo, hi = ax.get_ylim() if which == "y" else ax.get_xlim()
    axis = ax.yaxis if which == "y" else ax.xaxis
    if lo > 0 and hi / lo < 100:
        fmt = matplotlib.ticker.FormatStrFormatter("%g")
        axis.set_major_formatter(fmt)
        axis.set_minor_formatter(fmt)
        ax.tick_params(axis=which, which="minor", labelsize=7)


def panel_letter(i):
    return "(" + "abcdefghij"[i] + ")"


def mu_label(mu):
    return f"$\\mu = {mu:g}$"


def errorbar(ax, x, y, e, shape, steady, label=None, ms=5):
    st = style(shape)
    x, y, e, steady = map(np.asarray, (x, y, e, steady))
    for mask, filled in ((steady > 0.5, True), (steady <= 0.5, False)):
        if not mask.any():
            continue
        ax.errorbar(x[mask], y[mask], yerr=e[mask], linestyle="none", marker=st["marker"], ms=ms, color=st["color"],
                    mfc=st["color"] if filled else "none", capsize=2, elinewidth=0.8,
                    label=label if filled else None)
    order = np.argsort(x[steady > 0.5]) if (steady > 0.5).any() else []
    if len(order):
        ax.plot(x[steady > 0.5][order], y[steady > 0.5][order], "-", lw=0.8, color=st["color"], alpha=0.6)


def new_figure(spec, name, nrows, ncols, legend_column=False, **kw):
    """A grid of panels; with legend_column an extra narrow column on the right holds the legend."""
    f = spec["figures"][name]
    if legend_column:
        kw["gridspec_kw"] = {"width_ratios": [1] * ncols + [0.42]}
        ncols += 1
    fig, axes = plt.subplots(nrows, ncols, figsize=(f["width_in"], f["height_in"]), dpi=f["dpi"], squeeze=False,
                             layout="constrained", **kw)
    if legend_column:
        for row in axes:
            row[-1].axis("off")
    return fig, axes


def legend_into(ax, source_axes):
    """Collect the labelled artists of source_axes into the (empty) axes ax."""
    seen = {}
    for a in source_axes:
        for h, l in zip(*a.get_legend_handles_labels()):
            seen.setdefault(l, h)
    if seen:
        ax.legend(list(seen.values()), list(seen.keys()), loc="center left", fontsize=7, frameon=False)


def save(fig, spec, name, out, manifest):
    f = spec["figures"][name]
    png = os.path.join(out, name + ".png")
    pdf = os.path.join(out, name + ".pdf")
    fig.savefig(png, dpi=f["dpi"])
    fig.savefig(pdf, metadata={"CreationDate": None})
    plt.close(fig)
    manifest["figures"][name] = {"png": png, "pdf": pdf, "width_px": int(round(f["width_in"] * f["dpi"])),
                                 "height_px": int(round(f["height_in"] * f["dpi"]))}


def by_mu(points, depth):
    groups = {}
    for p in points:
        if depth is not None and p["depth"] != depth:
            continue
        groups.setdefault(p["mu"], {}).setdefault(p["shape"], []).append(p)
    for m in groups.values():
        for s in m:
            m[s].sort(key=lambda p: p["velocity"])
    return dict(sorted(groups.items()))


def shape_order(d):
    return [s for s in SHAPES if s in d] + sorted(s for s in d if s not in SHAPES)


# ---------------------------------------------------------------- figures


def fig_velocity(spec, name, groups, quantity, ylabel, out, manifest, logx=True, logy=False, inset=False, fits=None):
    mus = list(groups)
    fig, axes = new_figure(spec, name, 1, len(mus), legend_column=True)
    s = spec["settings"]
    for i, mu in enumerate(mus):
        ax = axes[0][i]
        for shape in shape_order(groups[mu]):
            pts = groups[mu][shape]
            errorbar(ax, [p["velocity"] for p in pts], [p[quantity] for p in pts], [err(p[quantity + "_err"]) for p in pts],
                     shape, [p["steady"] for p in pts], label=NAMES.get(shape, shape))
            if fits is not None:
                for f in fits:
                    if f["shape"] == shape and f["mu"] == mu and f["depth"] == spec["main_depth"] and math.isfinite(f["eps"]):
                        v = np.linspace(s["eps"][0], s["eps"][1], 50)
                        ax.plot(v, f["N0"] * np.exp(f["eps"] * v), "--", lw=0.8, color=COLORS.get(shape, "k"))
        if logx:
            ax.set_xscale("log")
            plain_log_labels(ax, "x")
        if logy:
            ax.set_yscale("log")
            plain_log_labels(ax)
        if quantity == "F_L":
            ax.axhline(0, color="0.5", lw=0.6)
        ax.set_xlabel(r"$v/\sqrt{dg}$")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{panel_letter(i)} {mu_label(mu)}")
        if inset:
            vmin = s["regime2"][1]
            ins = ax.inset_axes([0.16, 0.57, 0.34, 0.37])
            for shape in shape_order(groups[mu]):
                pts = [p for p in groups[mu][shape] if p["velocity"] >= vmin - 1e-9]
                if not pts:
                    continue
                v = np.array([p["velocity"] for p in pts])
                errorbar(ins, v, np.array([p["F_D"] for p in pts]) / v**2,
                         np.array([err(p["F_D_err"]) for p in pts]) / v**2, shape, [p["steady"] for p in pts], ms=3)
            ins.set_xlabel(r"$v$", fontsize=7, labelpad=1)
            ins.set_ylabel(r"$\alpha = F_D/v^2$", fontsize=7, labelpad=1)
            ins.tick_params(labelsize=6)
    legend_into(axes[0][-1], axes[0][:-1])
    fig.suptitle(f"{spec.get('name') or 'campaign'}: h = {spec['main_depth']:g} d", fontsize=9)
    save(fig, spec, name, out, manifest)


def fig_depth(spec, depth_points, depth_fits, out, manifest):
    name = "fig7_depth"
    mus = sorted({p["mu"] for p in depth_points})
    mu = 0.1 if 0.1 in mus else mus[0]
    pts = [p for p in depth_points if p["mu"] == mu]
    vels = sorted({p["velocity"] for p in pts})
    fig, axes = new_figure(spec, name, 2, len(vels), legend_column=True)
    for j, v in enumerate(vels):
        for row, (q, ylabel) in enumerate((("F_D", r"$F_D$"), ("F_L", r"$F_L$"))):
            ax = axes[row][j]
            hmin, hmax = math.inf, 0
            for shape in shape_order({p["shape"]: 1 for p in pts}):
                sp = sorted((p for p in pts if p["velocity"] == v and p["shape"] == shape), key=lambda p: p["h"])
                if not sp:
                    continue
                h = [p["h"] for p in sp]
                hmin, hmax = min(hmin, min(h)), max(hmax, max(h))
                errorbar(ax, h, [p[q] for p in sp], [err(p[q + "_err"]) for p in sp], shape, [p["steady"] for p in sp],
                         label=NAMES.get(shape, shape))
                if q == "F_D":
                    for f in depth_fits:
                        if f["shape"] == shape and f["mu"] == mu and f["velocity"] == v and math.isfinite(f["a"]):
                            hh = np.linspace(min(h), max(h), 50)
                            ax.plot(hh, f["a"] + f["b"] * hh, ":", lw=0.8, color=COLORS.get(shape, "k"))
            if q == "F_D":
                ax.set_xscale("log")
                ax.set_yscale("log")
                if math.isfinite(hmin) and hmax > 0:
                    # a slope-1 guide through the middle of the data
                    ys = [p["F_D"] for p in pts if p["velocity"] == v and p["F_D"] > 0]
                    if ys:
                        hm = math.sqrt(hmin * hmax)
                        ym = math.exp(np.mean(np.log(ys)))
                        hh = np.array([hmin, hmax])
                        ax.plot(hh, ym * hh / hm, "k:", lw=1.0, label="slope 1")
                plain_log_labels(ax)
                plain_log_labels(ax, "x")
            else:
                ax.axhline(0, color="0.5", lw=0.6)
            ax.set_xlabel(r"$h/d$")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{panel_letter(row * len(vels) + j)} $v/\\sqrt{{dg}} = {v:g}$, {mu_label(mu)}")
    legend_into(axes[0][-1], [axes[r][c] for r in range(2) for c in range(len(vels))])
    save(fig, spec, name, out, manifest)


def fig_profiles(spec, profiles, name, quantity, ylabel, out, manifest):
    fig, axes = new_figure(spec, name, 2, 4)
    shapes = shape_order({p["shape"]: 1 for p in profiles})
    vels = sorted({p["velocity"] for p in profiles})
    cmap = plt.get_cmap("viridis")
    colors = {v: cmap(i / max(1, len(vels) - 1)) for i, v in enumerate(vels)}
    for k in range(8):
        ax = axes[k // 4][k % 4]
        if k >= len(shapes):
            ax.axis("off")
            continue
        shape = shapes[k]
        for v in vels:
            rows = sorted((p for p in profiles if p["shape"] == shape and p["velocity"] == v), key=lambda p: p["theta"])
            if not rows:
                continue
            th = np.array([p["theta"] for p in rows]) / math.pi
            y = np.array([p[quantity] for p in rows])
            e = np.array([err(p[quantity + "_err"]) for p in rows])
            ax.plot(th, y, "-", lw=1.0, color=colors[v], label=f"$v = {v:g}$")
            if (e > 0).any():
                ax.fill_between(th, y - e, y + e, color=colors[v], alpha=0.25, lw=0)
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_title(NAMES.get(shape, shape), fontsize=9)
        ax.set_xlim(-1, 1)
        ax.set_xlabel(r"$\theta/\pi$")
        ax.set_ylabel(ylabel)
    if len(shapes) < 8:
        handles, labels = axes[0][0].get_legend_handles_labels()
        axes[1][3].legend(handles, labels, loc="center", title="velocity")
    else:
        axes[0][0].legend(fontsize=7)
    mu = spec.get("profile_mu")
    fig.suptitle(f"{'(a)' if quantity == 'drag_fraction' else '(b)'} {ylabel} around the intruder, "
                 f"{mu_label(mu) if mu is not None else ''}, h = {spec['main_depth']:g} d "
                 "(bands: replica scatter, where there are replicas)", fontsize=9)
    save(fig, spec, name, out, manifest)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    with open(os.path.join(a.data, "spec.json")) as f:
        spec = json.load(f)
    os.makedirs(a.out, exist_ok=True)
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 7})
    vel = read_csv(os.path.join(a.data, "velocity_points.csv"))
    dep = read_csv(os.path.join(a.data, "depth_points.csv"))
    fits = read_csv(os.path.join(a.data, "table1.csv"))
    dfits = read_csv(os.path.join(a.data, "depth_fits.csv"))
    prof = read_csv(os.path.join(a.data, "profiles.csv"))
    manifest = {"figures": {}, "skipped": {}}
    groups = by_mu(vel, spec.get("main_depth"))
    if groups:
        fig_velocity(spec, "fig3_drag", groups, "F_D", r"$F_D$", a.out, manifest, logy=True, inset=True)
        fig_velocity(spec, "fig4_contacts", groups, "N", r"$N$", a.out, manifest, logx=False, logy=True, fits=fits)
        fig_velocity(spec, "fig5_lift", groups, "F_L", r"$F_L$", a.out, manifest)
    else:
        for n in ("fig3_drag", "fig4_contacts", "fig5_lift"):
            manifest["skipped"][n] = "no velocity series"
    if dep:
        fig_depth(spec, dep, dfits, a.out, manifest)
    else:
        manifest["skipped"]["fig7_depth"] = "no depth series"
    if prof:
        fig_profiles(spec, prof, "fig9a_drag_profile", "drag_fraction", r"$F_{D,\theta}/F_D$", a.out, manifest)
        fig_profiles(spec, prof, "fig9b_lift_profile", "lift", r"$F_{L,\theta}$", a.out, manifest)
    else:
        for n in ("fig9a_drag_profile", "fig9b_lift_profile"):
            manifest["skipped"][n] = "no angular profiles (profile_theta.csv) for the chosen cases"
    with open(os.path.join(a.data, "figures.json"), "w") as f:
        json.dump(manifest, f, indent=2)


if __name__ == "__main__":
    main()
