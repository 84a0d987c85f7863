#!/usr/bin/python3
"""Kalthoff-Winkler crack-angle check (validation.md section C; docs/validation-kalthoff.md).

Runs scenarios/validation/kalthoff_winkler.yaml with pdlee (or reads an existing output folder),
loads the final snapshot with VTK, fits a straight line through the damaged particles ahead of
each notch tip and reports the angle between each crack branch and the notch line.

usage:
  kalthoff_winkler.py --pdlee BUILD/pdlee [--threads 2] [--set target.spacing=1mm ...] [--out DIR]
                      [--plot PNG|none] [--check]
  kalthoff_winkler.py --from RESULTS_DIR [--plot PNG|none] [--check]   # analyse an existing run
  --out: the run folder (default: a temporary one, removed afterwards); --plot: the damage map
  (default: docs/images/kalthoff_winkler.png, the committed picture of the CI case)

Method (all in the reference configuration, X = current position - displacement, projected on
the plate plane x-y; the notch runs along +y from the impacted edge y = 0 to its tip):
  * particles with damage > --threshold (default 0.35; 0.5 is reported alongside),
  * on the outer side of the notch (|x| > |x_tip|), 5 mm <= distance from the tip <= 35 mm,
  * start: the ray from the tip that passes within half a horizon of the most of these points
    (0.5 deg steps); then a total-least-squares line (principal direction) through the points
    within one horizon of the current line, repeated until the set stops changing (this drops
    the damage fan at the tip and side branches, which a plain principal direction can lock on),
  * angle = angle between the fitted direction (pointing away from the tip) and +y.
Why 0.35: with delta = 4.015 dx (256 lattice bonds) a particle next to a single clean crack
plane, half a spacing away, has lost 41% of its bonds; the next row (1.5 dx) 23%, the third 9%
(lattice counts; the same in every layer of the 6- or 9-layer plate). 0.35 keeps the two rows
that bound a crack and drops the rows beside it and the diffuse damage of the stress waves; 0.5
keeps only the core of the crack band, where more than one surface broke.

Also reported: the length of each branch at every snapshot (farthest damaged particle within 30
deg of the fitted direction), the crack speed from consecutive snapshots compared with the
Rayleigh speed, whether a branch reached the plate edge, and the energy balance of the run.

Outputs: prints the angles; writes a JSON result (--json, default <out>/kalthoff_winkler.json,
./kalthoff_winkler.json when the run folder is temporary)
and a top-view damage map with the fitted lines and the notches (--plot, default
<source>/docs/images/kalthoff_winkler.png; --plot none to skip).
Extra fit windows (--windows, default 5-20, 5-25, 10-35 mm) are reported, not checked.
--check: exit 1 unless both angles (main threshold and window) are within 70 +- 5 deg, the run
completed, the crack speed is sub-Rayleigh and both branches are longer than the window but
stopped short of the plate edge. Without --check the same findings are printed as a note.

Needs Debian's python3 with python3-vtk9, numpy and matplotlib (/usr/bin/python3).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError as e:  # pragma: no cover
    sys.exit(f"FAIL: cannot import vtk ({e}); run with /usr/bin/python3 (python3-vtk9)")
try:
    import yaml
except ImportError as e:  # pragma: no cover
    sys.exit(f"FAIL: cannot import yaml ({e}); run with /usr/bin/python3 (python3-yaml)")

HERE = os.path.dirname(os.path.abspath(__file__))
SRC_DEFAULT = os.path.dirname(HERE)
TARGET_ANGLE, TOLERANCE = 70.0, 5.0     # validation.md section C
CONE_DEG = 30.0                          # branch-length cone around the fitted direction

os.environ.setdefault("OMP_WAIT_POLICY", "passive")


# ----------------------------------------------------------------------------------------- I/O
def read_pvd(out):
    """[(time, path)] of the snapshots listed in out/run.pvd, in time order."""
    root = ET.parse(os.path.join(out, "run.pvd")).getroot()
    snaps = [(float(ds.get("timestep")), os.path.join(out, ds.get("file"))) for ds in root.iter("DataSet")]
    return sorted(snaps)


def load_vtu(path):
    """Reference positions (N, 3) and damage (N,) of one snapshot."""
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    if g is None or g.GetNumberOfPoints() == 0:
        raise RuntimeError(f"{path}: no points")
    pts = vtk_to_numpy(g.GetPoints().GetData()).astype(float)
    pd = g.GetPointData()
    dmg = vtk_to_numpy(pd.GetArray("damage")).astype(float)
    disp = pd.GetArray("displacement")
    X = pts - vtk_to_numpy(disp).astype(float) if disp is not None else pts
    return X, dmg


def notch_tips(resolved):
    """Notch tips from the precracks of resolved.yaml: [(side, x_tip, y_tip, y_mouth)], side -1/+1."""
    t = resolved["target"]
    y_lo = t["shape"]["min"][1]
    tips = []
    for c in t.get("precracks", []):
        if c["normal"] != "x":
            continue
        a, b = c["min"][1], c["max"][1]
        # The notch opens on the edge y = y_lo; its tip is the other end.
        tip, mouth = (b, a) if abs(a - y_lo) <= abs(b - y_lo) else (a, b)
        tips.append((1 if c["at"] > 0 else -1, float(c["at"]), float(tip), float(max(mouth, y_lo))))
    tips.sort()
    if len(tips) != 2 or tips[0][0] == tips[1][0]:
        raise RuntimeError("expected two notches (precracks with normal x) at x < 0 and x > 0")
    return tips


# ------------------------------------------------------------------------------------- fitting
def fit_branch(X, dmg, tip, side, thr, rmin, rmax, band):
    """Total-least-squares line through the damaged points of one branch. Returns a dict."""
    p = X[:, :2] - np.array(tip)
    r = np.hypot(p[:, 0], p[:, 1])
    cand = (dmg > thr) & (side * p[:, 0] > 0) & (r >= rmin) & (r <= rmax)
    pts = p[cand]
    if len(pts) < 5:
        return {"ok": False, "n_points": int(len(pts)), "why": "fewer than 5 damaged points in the window"}
    # Start from the ray out of the tip that passes within half a band of the most points (a
    # coarse Hough transform, 0.5 deg steps): a plain principal direction of everything in the
    # window can lock onto the damage blob at the tip or a side branch instead of the crack.
    th = np.radians(np.arange(0.0, 180.01, 0.5))
    rays = np.stack([side * np.sin(th), np.cos(th)], axis=1)           # angle th from +y, outward
    along = pts @ rays.T
    across = np.abs(pts[:, :1] * rays[:, 1] - pts[:, 1:] * rays[:, 0])
    count = ((across <= 0.5 * band) & (along > 0)).sum(axis=0)
    ray = rays[int(np.argmax(count))]
    keep = np.abs(pts @ np.array([-ray[1], ray[0]])) <= band
    if keep.sum() < 5:
        keep = np.ones(len(pts), bool)
    def tls(q):
        c = q.mean(axis=0)
        e = np.linalg.svd(q - c, full_matrices=False)[2][0]
        return c, (e if np.dot(e, c) >= 0 else -e)

    for _ in range(5):
        c, e = tls(pts[keep])
        new_keep = np.abs((pts - c) @ np.array([-e[1], e[0]])) <= band
        if new_keep.sum() < 5 or np.array_equal(new_keep, keep):
            break
        keep = new_keep
    q = pts[keep]
    c, e = tls(q)
    res = (q - c) @ np.array([-e[1], e[0]])
    angle = math.degrees(math.acos(max(-1.0, min(1.0, e[1]))))   # to +y, the notch direction
    return {"ok": True, "angle_deg": angle, "direction": [float(e[0]), float(e[1])],
            "centroid_from_tip_m": [float(c[0]), float(c[1])],
            "tip_offset_from_line_m": float(abs(c @ np.array([-e[1], e[0]]))),
            "rms_residual_m": float(np.sqrt(np.mean(res ** 2))),
            "n_points": int(keep.sum()), "n_candidates": int(len(pts)),
            "points_m": (q + np.array(tip)).tolist()}


def branch_length(X, dmg, tip, direction, thr):
    """Distance from the tip of the farthest damaged particle within CONE_DEG of the direction."""
    p = X[:, :2] - np.array(tip)
    r = np.hypot(p[:, 0], p[:, 1])
    cosang = (p @ np.array(direction)) / np.maximum(r, 1e-12)
    m = (dmg > thr) & (cosang >= math.cos(math.radians(CONE_DEG)))
    if not m.any():
        return 0.0, None
    k = np.argmax(np.where(m, r, -1))
    return float(r[k]), X[k, :2]


def rayleigh_speed(E, nu, rho):
    """Rayleigh wave speed of the isotropic solid (bisection on the Rayleigh equation)."""
    mu = E / (2 * (1 + nu))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    cs, cp = math.sqrt(mu / rho), math.sqrt((lam + 2 * mu) / rho)
    k2 = (cs / cp) ** 2

    def f(x):  # x = (c/cs)^2
        return (2 - x) ** 2 - 4 * math.sqrt(1 - x * k2) * math.sqrt(1 - x)

    lo, hi = 0.5, 0.999999
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if f(lo) * f(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return math.sqrt(0.5 * (lo + hi)) * cs


# ------------------------------------------------------------------------------------ plotting
def plot(path, X, dmg, dx, box, tips, fits, thr, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # Top view: the mean damage through the thickness of every lattice column (the free faces
    # lose more bonds than the mid-plane; the maximum would show that surface damage instead).
    x0, y0 = X[:, 0].min(), X[:, 1].min()
    i = np.rint((X[:, 0] - x0) / dx).astype(int)
    j = np.rint((X[:, 1] - y0) / dx).astype(int)
    tot = np.zeros((j.max() + 1, i.max() + 1))
    cnt = np.zeros_like(tot)
    np.add.at(tot, (j, i), dmg)
    np.add.at(cnt, (j, i), 1)
    img = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
    mm = 1e3
    ext = [(x0 - dx / 2) * mm, (x0 + (i.max() + 0.5) * dx) * mm, (y0 - dx / 2) * mm, (y0 + (j.max() + 0.5) * dx) * mm]
    fig, ax = plt.subplots(figsize=(12, 7))
    im = ax.imshow(img, origin="lower", extent=ext, cmap="viridis", vmin=0, vmax=1, interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.75, label="damage (mean through the thickness)")
    ax.plot([box[0] * mm, box[2] * mm, box[2] * mm, box[0] * mm, box[0] * mm],
            [box[1] * mm, box[1] * mm, box[3] * mm, box[3] * mm, box[1] * mm], color="0.5", lw=0.8)
    for (side, xt, yt, ym), f in zip(tips, fits):
        ax.plot([xt * mm, xt * mm], [ym * mm, yt * mm], color="white", lw=3, solid_capstyle="butt")
        ax.plot([xt * mm, xt * mm], [ym * mm, yt * mm], color="red", lw=1.2)
        # 70 +- 5 deg reference directions
        for a, ls in [(TARGET_ANGLE, "--"), (TARGET_ANGLE - TOLERANCE, ":"), (TARGET_ANGLE + TOLERANCE, ":")]:
            e = np.array([side * math.sin(math.radians(a)), math.cos(math.radians(a))])
            ax.plot([xt * mm, (xt + 0.05 * e[0]) * mm], [yt * mm, (yt + 0.05 * e[1]) * mm], color="white", lw=1, ls=ls)
        if not f.get("ok"):
            continue
        e, c = np.array(f["direction"]), np.array(f["centroid_from_tip_m"]) + np.array([xt, yt])
        q = np.array(f["points_m"])
        ax.plot(q[:, 0] * mm, q[:, 1] * mm, ".", color="orange", ms=1.5)
        s0 = np.dot(np.array([xt, yt]) - c, e)
        a0, a1 = c + (s0 + f["rmin_m"]) * e, c + (s0 + f["rmax_m"]) * e
        b1 = c + (s0 + 1.6 * f["rmax_m"]) * e
        ax.plot([a1[0] * mm, b1[0] * mm], [a1[1] * mm, b1[1] * mm], color="red", lw=1, ls="--")
        ax.plot([a0[0] * mm, a1[0] * mm], [a0[1] * mm, a1[1] * mm], color="red", lw=2)
        ax.annotate(f"{f['angle_deg']:.1f}°", (b1[0] * mm, b1[1] * mm), color="white", fontsize=11,
                    ha="center", va="bottom", xytext=(0, 4), textcoords="offset points")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]   (impact: v = +y on y = 0 between the notches)")
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    ax.text(0.0, -0.16, f"red: notches (precracks) and fitted crack lines (solid: fit window, points with damage > {thr:g} "
            f"in orange); white: {TARGET_ANGLE:g}° (dashed) ± {TOLERANCE:g}° (dotted) from the tips; reference configuration",
            transform=ax.transAxes, fontsize=8)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


# ---------------------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--pdlee", help="pdlee binary (runs the scenario)")
    ap.add_argument("--source", default=SRC_DEFAULT, help="project source folder (default: this tool's parent)")
    ap.add_argument("--scenario", help="scenario file (default: <source>/scenarios/validation/kalthoff_winkler.yaml)")
    ap.add_argument("--out", help="output folder of the run (default: a temporary folder, removed afterwards)")
    ap.add_argument("--from", dest="from_dir", help="analyse this existing output folder instead of running")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="passed to pdlee run --set")
    ap.add_argument("--threshold", type=float, default=0.35, help="damage threshold of the fit (default 0.35)")
    ap.add_argument("--alt-threshold", type=float, default=0.5, help="second threshold, reported (default 0.5)")
    ap.add_argument("--rmin", type=float, default=5e-3, help="fit window start from the tip [m] (default 5e-3)")
    ap.add_argument("--rmax", type=float, default=35e-3, help="fit window end from the tip [m] (default 35e-3)")
    ap.add_argument("--windows", default="5:20,5:25,10:35",
                    help="extra fit windows reported (not checked), in mm: 'r0:r1,...' (default 5:20,5:25,10:35)")
    ap.add_argument("--json", help="JSON result (default: <out>/kalthoff_winkler.json; ./kalthoff_winkler.json "
                                   "when the run folder is temporary)")
    ap.add_argument("--plot", help="damage map PNG, or 'none' (default: <source>/docs/images/kalthoff_winkler.png)")
    ap.add_argument("--check", action="store_true", help=f"exit 1 unless both angles are {TARGET_ANGLE:g} +- {TOLERANCE:g} deg")
    args = ap.parse_args()

    src = os.path.abspath(args.source)
    scenario = os.path.abspath(args.scenario or os.path.join(src, "scenarios", "validation", "kalthoff_winkler.yaml"))
    tmp = None
    run_wall = None
    if args.from_dir:
        out = os.path.abspath(args.from_dir)
    else:
        if not args.pdlee:
            ap.error("give --pdlee BINARY (to run) or --from RESULTS_DIR (to analyse an existing run)")
        if args.out:
            out = os.path.abspath(args.out)
        else:
            tmp = tempfile.mkdtemp(prefix="kalthoff_winkler_")
            out = os.path.join(tmp, "run")
        cmd = [os.path.abspath(args.pdlee), "run", scenario, "-o", out, "--threads", str(args.threads)]
        for s in args.set:
            cmd += ["--set", s]
        print("running:", " ".join(cmd), flush=True)
        t0 = time.monotonic()
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        run_wall = time.monotonic() - t0
        lines = [ln for ln in p.stdout.splitlines() if not ln.startswith("progress:")]
        print("\n".join(lines[-8:]))
        if p.returncode != 0:
            print(f"FAIL: pdlee exited {p.returncode}")
            if tmp:
                shutil.rmtree(tmp, ignore_errors=True)
            return 1
        print(f"run wall time {run_wall:.1f} s ({args.threads} threads)")

    try:
        return analyse(args, src, out, run_wall, keep_dir=tmp is None)
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


def analyse(args, src, out, run_wall, keep_dir=True):
    with open(os.path.join(out, "resolved.yaml")) as f:
        resolved = yaml.safe_load(f)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    t = resolved["target"]
    dx, delta = float(t["spacing"]), float(t["horizon"])
    box = [t["shape"]["min"][0], t["shape"]["min"][1], t["shape"]["max"][0], t["shape"]["max"][1]]
    tips = notch_tips(resolved)
    snaps = read_pvd(out)
    t_end, final = snaps[-1]
    X, dmg = load_vtu(final)
    band = delta  # refit keeps points within one horizon of the line

    result = {"scenario": resolved.get("name"), "output": out, "time_s": t_end,
              "spacing_m": dx, "horizon_m": delta, "particles": summary.get("particles"),
              "steps": summary["derived"].get("steps_run"), "status": summary.get("status"),
              "threads": summary["timing"].get("threads"), "pdlee_wall_s": summary["timing"].get("wall_s"),
              "run_wall_s": run_wall, "fit_window_m": [args.rmin, args.rmax], "target_deg": TARGET_ANGLE,
              "tolerance_deg": TOLERANCE, "threshold": args.threshold, "thresholds": {}}
    fits_main = None
    for thr in [args.threshold, args.alt_threshold]:
        fits = []
        for side, xt, yt, _ in tips:
            f = fit_branch(X, dmg, (xt, yt), side, thr, args.rmin, args.rmax, band)
            f["rmin_m"], f["rmax_m"] = args.rmin, args.rmax
            fits.append(f)
        result["thresholds"][f"{thr:g}"] = {("left" if s < 0 else "right"): {k: v for k, v in f.items() if k != "points_m"}
                                           for (s, *_), f in zip(tips, fits)}
        if fits_main is None:
            fits_main = fits
    # Sensitivity to the fit window (the cracks curve towards +y beyond ~20-30 mm at fine spacings).
    result["windows"] = {}
    for w in args.windows.split(",") if args.windows else []:
        r0, r1 = (float(v) * 1e-3 for v in w.split(":"))
        per = {}
        for side, xt, yt, _ in tips:
            f = fit_branch(X, dmg, (xt, yt), side, args.threshold, r0, r1, band)
            per["left" if side < 0 else "right"] = {k: v for k, v in f.items() if k != "points_m"}
        result["windows"][w] = per

    # Branch length over time, crack speed, edge.
    mat = resolved["materials"][t["material"]] if "material" in t else next(iter(resolved["materials"].values()))
    E_eff = next(iter(summary["derived"]["materials"].values())).get("effective_youngs_modulus", mat["youngs_modulus"])
    c_r = rayleigh_speed(mat["youngs_modulus"], mat["poisson_ratio"], mat["density"])
    c_r_eff = rayleigh_speed(E_eff, mat["poisson_ratio"], mat["density"])
    history = {"time_s": [], "left_m": [], "right_m": []}
    for ts, path in snaps:
        Xs, ds = (X, dmg) if path == final else load_vtu(path)
        history["time_s"].append(ts)
        for (side, xt, yt, _), f in zip(tips, fits_main):
            L = branch_length(Xs, ds, (xt, yt), f["direction"], args.threshold)[0] if f.get("ok") else 0.0
            history["left_m" if side < 0 else "right_m"].append(L)
    result["branch_length_history"] = history
    speeds, edge = {}, {}
    for (side, xt, yt, _), f in zip(tips, fits_main):
        name = "left" if side < 0 else "right"
        L = np.array(history[name + "_m"])
        tt = np.array(history["time_s"])
        v = np.diff(L) / np.diff(tt) if len(tt) > 1 else np.array([0.0])
        grow = np.nonzero(L > args.rmin)[0]
        t_init = float(tt[grow[0]]) if len(grow) else None
        speeds[name] = {"max_interval_m_per_s": float(v.max()) if len(v) else 0.0,
                        "first_snapshot_beyond_rmin_s": t_init}
        Lf, pf = branch_length(X, dmg, (xt, yt), f["direction"], args.threshold) if f.get("ok") else (0.0, None)
        dist = None if pf is None else float(min(pf[0] - box[0], box[2] - pf[0], pf[1] - box[1], box[3] - pf[1]))
        edge[name] = {"length_m": Lf, "far_end_m": None if pf is None else [float(pf[0]), float(pf[1])],
                      "distance_to_plate_edge_m": dist, "reached_edge": dist is not None and dist < delta}
    result["crack_speed"] = {"branches": speeds, "rayleigh_m_per_s": c_r, "rayleigh_effective_E_m_per_s": c_r_eff}
    result["crack_extent"] = edge
    en = summary.get("energy", {})
    if en:
        init_ke = None
        try:
            with open(os.path.join(out, "timeseries.csv")) as f:
                hdr = f.readline().strip().split(",")
                row0 = dict(zip(hdr, f.readline().strip().split(",")))
                init_ke = float(row0["kinetic_energy"])
        except (OSError, KeyError, ValueError):
            pass
        tot = (en["kinetic_energy"] + en["bond_energy"] + en.get("contact_energy", 0) + en["released_energy"]
               + en.get("plastic_energy", 0))
        err = tot - en["external_work"] - (init_ke or 0.0)
        result["energy"] = {**en, "initial_kinetic": init_ke, "balance_error_J": err,
                            "balance_error_rel_work": err / en["external_work"] if en["external_work"] else None}

    # Report.
    print(f"Kalthoff-Winkler: dx = {dx * 1e3:g} mm, delta = {delta * 1e3:.3g} mm, {summary.get('particles')} particles, "
          f"t = {t_end * 1e6:.1f} us, fit window {args.rmin * 1e3:g}-{args.rmax * 1e3:g} mm from the tips")
    for key, per in result["thresholds"].items():
        parts = []
        for name in ["left", "right"]:
            f = per[name]
            parts.append(f"{name} {f['angle_deg']:.1f} deg ({f['n_points']} pts, rms {f['rms_residual_m'] * 1e3:.2f} mm)"
                         if f["ok"] else f"{name} n/a ({f['why']})")
        print(f"  damage > {key}: " + ", ".join(parts))
    for w, per in result["windows"].items():
        a = [f"{per[n]['angle_deg']:.1f}" if per[n]["ok"] else "n/a" for n in ["left", "right"]]
        print(f"  (damage > {args.threshold:g}, window {w.replace(':', '-')} mm: left {a[0]}, right {a[1]} deg)")
    for name in ["left", "right"]:
        s, e = speeds[name], edge[name]
        dist = e["distance_to_plate_edge_m"]
        print(f"  {name} branch: length {e['length_m'] * 1e3:.1f} mm, {'' if dist is None else f'{dist * 1e3:.1f} mm from the plate edge, '}"
              f"max speed between snapshots {s['max_interval_m_per_s']:.0f} m/s (Rayleigh {c_r:.0f} m/s, {c_r_eff:.0f} with the lattice E)")
    if "energy" in result and result["energy"]["balance_error_rel_work"] is not None:
        print(f"  energy balance error {result['energy']['balance_error_J']:.3g} J "
              f"({100 * result['energy']['balance_error_rel_work']:.2f}% of the external work {en['external_work']:.4g} J)")

    failures = []
    if summary.get("status") != "completed":
        failures.append(f"run status {summary.get('status')}")
    for name in ["left", "right"]:
        f = result["thresholds"][f"{args.threshold:g}"][name]
        if not f["ok"]:
            failures.append(f"{name}: no fit ({f['why']})")
        elif abs(f["angle_deg"] - TARGET_ANGLE) > TOLERANCE:
            failures.append(f"{name} angle {f['angle_deg']:.1f} deg outside {TARGET_ANGLE:g} +- {TOLERANCE:g}")
        if speeds[name]["max_interval_m_per_s"] >= c_r_eff:
            failures.append(f"{name} crack speed {speeds[name]['max_interval_m_per_s']:.0f} m/s not below Rayleigh {c_r_eff:.0f} m/s")
        if edge[name]["reached_edge"]:
            failures.append(f"{name} branch reached the plate edge (end time too late for the fit)")
        if edge[name]["length_m"] < args.rmax:
            failures.append(f"{name} branch only {edge[name]['length_m'] * 1e3:.1f} mm long, shorter than the fit window")
    result["check"] = {"failures": failures, "pass": not failures}

    # Default: next to the run, or in the working folder when the run folder is temporary.
    json_path = args.json or (os.path.join(out, "kalthoff_winkler.json") if keep_dir else "kalthoff_winkler.json")
    os.makedirs(os.path.dirname(os.path.abspath(json_path)), exist_ok=True)
    with open(json_path, "w") as f:
        json.dump(result, f, indent=2)
    print(f"  JSON  {json_path}")
    plot_path = args.plot or os.path.join(src, "docs", "images", "kalthoff_winkler.png")
    if plot_path != "none":
        a = [f"{f['angle_deg']:.1f}°" if f.get("ok") else "n/a" for f in fits_main]
        title = (f"Kalthoff–Winkler, bond-based PMB, dx = {dx * 1e3:g} mm, δ = {delta * 1e3:.3g} mm, t = {t_end * 1e6:.0f} µs\n"
                 f"crack angle to the notch line: left {a[0]}, right {a[1]} (damage > {args.threshold:g}, "
                 f"fit {args.rmin * 1e3:g}–{args.rmax * 1e3:g} mm from the tips; expected {TARGET_ANGLE:g}° ± {TOLERANCE:g}°)")
        plot(plot_path, X, dmg, dx, box, tips, fits_main, args.threshold, title)
        print(f"  plot  {plot_path}")

    if failures:
        print(("FAIL: " if args.check else "note: ") + "; ".join(failures))
        return 1 if args.check else 0
    if args.check:
        print(f"PASS: both crack angles within {TARGET_ANGLE:g} +- {TOLERANCE:g} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
