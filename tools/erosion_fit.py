#!/usr/bin/python3
"""Fits the erosion rate against impact velocity, ER = k v^n, above the threshold velocity
(section 3.2 of the seed paper, Fig. 6; docs/studies-erosion-rate.md).

usage: erosion_fit.py STUDY_DIR|RUNS_DIR|CSV [--x COLUMN] [--y COLUMN] [--plot PNG] [--title TEXT] [--each]

  STUDY_DIR  a `pdlee study` output folder: study.json gives each completed case's velocity (the
             axis named by --x, default the first axis; cases[].numeric, SI), study.csv its metrics
  RUNS_DIR   a folder of `pdlee run` outputs (any depth: every */summary.json under it); the velocity
             is the first impactor's initial speed, |impactors[0].initial_velocity|
  CSV        a table with a velocity column (--x; default the first of speed, velocity, v; values
             in m/s, or with a unit: "55 m/s", "0.055 mm/us") and --y
  --y        the erosion-rate column (default erosion_ratio: summary.json metrics.erosion_ratio,
             mass_removed over the grains' mass)
  --plot     where to draw ER(v) with the fit (default: ER_fit.png beside the input; 'none': no plot)
  --each     fit every case as a point of its own; by default the cases that share a velocity (a
             study's other axes, e.g. aim points) are averaged first (zeros included), and the
             means are fitted

The fit: least squares of log ER = log k + n log v over the points with ER > 0 (a zero is below
the model's resolution, one particle's mass, and has no logarithm). It prints k, n with their
standard errors and 95% intervals (Student's t with N - 2 degrees of freedom), R^2 of the log fit,
and the threshold: the velocity bracket between the fastest case with ER = 0 below the slowest
with ER > 0, and where the fitted curve reaches one particle's share of ER (the quantum, when the
input has removed_particles). Brittle erosion theory gives n = 2.4 (Wiederhorn-Lawn, quasi-static)
to 3.2 (Evans-Gulden-Rosenblatt, dynamic); validation.md section B accepts n in [2, 4].
"""
import csv
import glob
import json
import math
import os
import re
import sys

import numpy as np

UNITS = {"m/s": 1.0, "km/s": 1e3, "mm/us": 1e3, "mm/s": 1e-3, "cm/s": 1e-2, "km/h": 1 / 3.6}


def speed_of(text):
    """A velocity in m/s from '55', '55 m/s', '55m/s', 'v=55' ..."""
    t = str(text).strip()
    m = re.match(r"^(?:[A-Za-z_]+=)?\s*([-+0-9.eE]+)\s*([A-Za-z/]*)$", t)
    if not m:
        raise ValueError(f"not a velocity: {text!r}")
    unit = m.group(2) or "m/s"
    if unit not in UNITS:
        raise ValueError(f"unknown velocity unit {unit!r} in {text!r}")
    return float(m.group(1)) * UNITS[unit]


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_study(folder, xname, yname):
    manifest = json.load(open(os.path.join(folder, "study.json")))
    axes = manifest.get("axes", [])
    if not axes:
        sys.exit(f"{folder}/study.json has no axes")
    axis = next((a for a in axes if a.get("name") == xname), None) if xname else axes[0]
    if axis is None:
        sys.exit(f"{folder}/study.json has no axis {xname!r} (axes: {[a.get('name') for a in axes]})")
    name = axis["name"]
    rows = {r["case"]: r for r in csv.DictReader(open(os.path.join(folder, "study.csv")))}
    pts = []
    for case in manifest.get("cases", []):
        row = rows.get(case["name"])
        if row is None or case.get("status") != "completed":
            continue
        v = (case.get("numeric") or {}).get(name)  # SI, from the study's value
        if v is None:
            v = speed_of(row[name])
        pts.append((float(v), number(row.get(yname)), number(row.get("removed_particles")), case["name"]))
    return pts, axis.get("label") or name


def read_runs(folder, yname):
    pts = []
    for path in sorted(glob.glob(os.path.join(folder, "**", "summary.json"), recursive=True)):
        s = json.load(open(path))
        if s.get("status") != "completed" or not s.get("impactors"):
            continue
        v = float(np.linalg.norm(s["impactors"][0]["initial_velocity"]))
        m = s.get("metrics", {})
        pts.append((v, number(m.get(yname)), number(m.get("removed_particles")),
                    os.path.relpath(os.path.dirname(path), folder)))
    return pts, "impact velocity"


def read_csv(path, xname, yname):
    rows = list(csv.DictReader(open(path)))
    if not rows:
        sys.exit(f"{path}: no rows")
    cols = rows[0].keys()
    x = xname or next((c for c in ("speed", "velocity", "v") if c in cols), None)
    if x is None or x not in cols:
        sys.exit(f"{path}: no velocity column {xname or '(speed, velocity or v)'}; columns: {list(cols)}")
    if yname not in cols:
        sys.exit(f"{path}: no column {yname!r}; columns: {list(cols)}")
    return [(speed_of(r[x]), number(r[yname]), number(r.get("removed_particles")), r.get("case", "")) for r in rows], x


def t95(dof):
    """Two-sided 95% quantile of Student's t."""
    try:
        from scipy.stats import t
        return float(t.ppf(0.975, dof))
    except ImportError:
        table = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
                 10: 2.228, 12: 2.179, 15: 2.131, 20: 2.086, 30: 2.042}
        return table.get(dof) or table[min(table, key=lambda d: abs(d - dof))]


def fit(pts):
    """Least squares in log space over the points with ER > 0: (k, n, se_logk, se_n, r2, N)."""
    good = [(v, e) for v, e, *_ in pts if v > 0 and e > 0]
    if len(good) < 2:
        return None
    lx = np.log([v for v, _ in good])
    ly = np.log([e for _, e in good])
    A = np.vstack([np.ones_like(lx), lx]).T
    (a, n), *_ = np.linalg.lstsq(A, ly, rcond=None)
    res = ly - (a + n * lx)
    N = len(good)
    ss_res = float(res @ res)
    ss_tot = float(((ly - ly.mean()) ** 2).sum())
    r2 = 1 - ss_res / ss_tot if ss_tot > 0 else 1.0
    if N > 2:
        s2 = ss_res / (N - 2)
        cov = s2 * np.linalg.inv(A.T @ A)
        se_a, se_n = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])
    else:
        se_a = se_n = math.nan
    return math.exp(a), float(n), se_a, se_n, r2, N


def main(argv):
    args = argv[1:]
    if not args or args[0] in ("-h", "--help"):
        sys.exit(__doc__)
    src, xname, yname, plot, title, each = None, None, "erosion_ratio", None, None, False
    it = iter(args)
    for a in it:
        if a == "--x":
            xname = next(it)
        elif a == "--y":
            yname = next(it)
        elif a == "--plot":
            plot = next(it)
        elif a == "--title":
            title = next(it)
        elif a == "--each":
            each = True
        elif src is None:
            src = a
        else:
            sys.exit(f"unexpected argument {a!r}\n{__doc__}")
    if src is None:
        sys.exit(__doc__)
    if os.path.isdir(src):
        if os.path.exists(os.path.join(src, "study.json")):
            pts, xlabel = read_study(src, xname, yname)
        else:
            pts, xlabel = read_runs(src, yname)
        base = src
    else:
        pts, xlabel = read_csv(src, xname, yname)
        base = os.path.dirname(os.path.abspath(src))
    pts = sorted(p for p in pts if not math.isnan(p[1]))
    if not pts:
        sys.exit(f"{src}: no completed case with {yname}")

    quanta = [e / r for _, e, r, _ in pts if r and r > 0 and not math.isnan(r)]
    quantum = min(quanta) if quanta else math.nan
    print(f"{'v (m/s)':>9} {yname:>14} {'particles':>9}  case")
    for v, e, r, c in pts:
        print(f"{v:9.4g} {e:14.6g} {'' if math.isnan(r) else int(r):>9}  {c}")
    raw = list(pts)  # every case, drawn beside the means
    groups = {}
    for p in pts:
        groups.setdefault(round(p[0], 9), []).append(p)
    if not each and any(len(g) > 1 for g in groups.values()):
        pts = []
        print(f"{'v (m/s)':>9} {'mean ' + yname:>19} {'cases':>5}  (the means are fitted; --each fits every case)")
        for v in sorted(groups):
            g = groups[v]
            mean = sum(p[1] for p in g) / len(g)
            spread = f"{min(p[1] for p in g):.4g} to {max(p[1] for p in g):.4g}"
            print(f"{v:9.4g} {mean:19.6g} {len(g):5d}  {spread}")
            pts.append((v, mean, math.nan, f"mean of {len(g)}"))
    zeros = [v for v, e, *_ in pts if e <= 0]
    positive = [v for v, e, *_ in pts if e > 0]
    if positive:
        below = [v for v in zeros if v < min(positive)]
        lo = max(below) if below else None
        print(f"threshold velocity: {'below ' if lo is None else f'between {lo:.4g} and '}{min(positive):.4g} m/s "
              f"(the fastest case with ER = 0 and the slowest with ER > 0)")
        above = [v for v in zeros if v > min(positive)]
        if above:
            print(f"  (ER = 0 also at {', '.join(f'{v:.4g}' for v in above)} m/s, above the first erosion: "
                  f"the removal is not monotone there)")
    else:
        print("no case eroded (ER > 0 nowhere): no fit")
    if not math.isnan(quantum):
        print(f"resolution: one removed particle = ER {quantum:.4g}")
    f = fit(pts)
    if f:
        k, n, se_a, se_n, r2, N = f
        if N > 2:
            t = t95(N - 2)
            print(f"fit ER = k v^n over {N} points with ER > 0: n = {n:.3f} +- {se_n:.3f} (standard error; 95%: "
                  f"{n - t * se_n:.2f} to {n + t * se_n:.2f}), k = {k:.4g} (v in m/s; log k +- {se_a:.3f}), "
                  f"R^2 (log) = {r2:.4f}")
        else:
            print(f"fit ER = k v^n through 2 points: n = {n:.3f}, k = {k:.4g} (no uncertainty from 2 points)")
        if not math.isnan(quantum):
            print(f"the fit reaches one particle (ER = {quantum:.4g}) at v = {(quantum / k) ** (1 / n):.4g} m/s")
        lo_n, hi_n = 2.0, 4.0
        inside = lo_n <= n <= hi_n
        print(f"brittle erosion theory: n = 2.4 (Wiederhorn-Lawn) to 3.2 (Evans et al.); band [2, 4]: "
              f"n = {n:.2f} is {'inside' if inside else 'outside'}")
    else:
        print("fewer than 2 points with ER > 0: no fit")

    if plot == "none":
        return 0
    plot = plot or os.path.join(base, "ER_fit.png")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    vs = np.array([p[0] for p in pts])
    es = np.array([p[1] for p in pts])
    averaged = len(raw) > len(pts)
    for ax, logs in zip(axes, (False, True)):
        pos = es > 0
        if averaged:
            rv = np.array([p[0] for p in raw if p[1] > 0])
            re_ = np.array([p[1] for p in raw if p[1] > 0])
            ax.plot(rv, re_, ".", color="0.55", label="each case")
        ax.plot(vs[pos], es[pos], "o", color="C0",
                label="pdlee, mean of the cases" if averaged else "pdlee (damage > 0.8)")
        if logs:
            floor = 0.5 * es[pos].min() if pos.any() else 1e-3
            ax.plot(vs[~pos], np.full((~pos).sum(), floor), "v", mfc="none", color="C0",
                    label="ER = 0 (drawn at the bottom)")
        else:
            ax.plot(vs[~pos], es[~pos], "o", mfc="none", color="C0", label="ER = 0")
        if f:
            k, n, se_a, se_n, r2, N = f
            vmin = min(vs[es > 0].min(), vs.min()) if logs else vs.min()
            grid = np.linspace(max(vmin, 1e-9), vs.max() * 1.05, 200)
            lab = f"ER = {k:.3g} v^{n:.2f}" + (f" (n ± {se_n:.2f})" if not math.isnan(se_n) else "")
            ax.plot(grid, k * grid ** n, "-", color="C1", label=lab)
        if not math.isnan(quantum) and not logs:
            ax.axhline(quantum, color="0.6", lw=0.8, ls=":", label=f"one particle ({quantum:.3g})")
        if logs:
            from matplotlib.ticker import NullFormatter, ScalarFormatter
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xticks(vs)  # the velocities run, as plain numbers
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(f"{xlabel} (m/s)")
        ax.set_ylabel("erosion rate (mass removed / grain mass)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title or "Erosion rate against impact velocity (section 3.2, Fig. 6)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(plot)), exist_ok=True)
    fig.savefig(plot, dpi=110)
    print(f"plot: {plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
