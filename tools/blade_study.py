#!/usr/bin/python3
"""Runs a set of variants of a blade scenario and tabulates what each does: damage per layer,
broken bonds per interface, mass removed, the grain's rebound, and the damage near the section's
cut faces (the boundary artefacts docs/blade-model.md is about). Resumable: a variant whose
summary.json exists is not run again, so a long study can be finished in pieces.

usage: blade_study.py PDLEE SCENARIO OUTDIR [--set KEY=VALUE ...] --case NAME KEY=VALUE ... [--case ...]
  --set: overrides for every case; --case NAME followed by its own overrides.
  --band MM: width of the band along the cut faces that counts as "near a boundary" (default 3 mm,
  two horizons at 0.5 mm spacing: the clamp depth plus one horizon).
Writes OUTDIR/study.csv and OUTDIR/study.png; prints the table.
"""
import csv, glob, json, os, subprocess, sys

import numpy as np


def parse(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    pdlee, scenario, out = argv[1:4]
    common, cases, band, cur = [], [], 3e-3, None
    it = iter(argv[4:])
    for a in it:
        if a == "--set":
            common.append(next(it))
        elif a == "--band":
            band = float(next(it)) * 1e-3
        elif a == "--case":
            cur = (next(it), [])
            cases.append(cur)
        elif cur is not None:
            cur[1].append(a)
        else:
            sys.exit(f"unexpected argument {a!r}\n{__doc__}")
    return pdlee, scenario, out, common, cases, band


def last_snapshot(run):
    from vtk import vtkXMLUnstructuredGridReader
    from vtk.util.numpy_support import vtk_to_numpy
    snaps = sorted(glob.glob(f"{run}/snapshots/step_*.vtu"))
    if not snaps:
        return None
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(snaps[-1])
    r.Update()
    g = r.GetOutput()
    pd = g.GetPointData()
    f = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    x = vtk_to_numpy(g.GetPoints().GetData())
    return x - f["displacement"], f


def near_boundary(run, band):
    """Damaged particles (damage > 0) within `band` of the cut faces: every face of the bounding
    box but the top (+y, the impacted apex)."""
    snap = last_snapshot(run)
    if snap is None:
        return None
    X, f = snap
    lo, hi = X.min(axis=0), X.max(axis=0)
    d = np.minimum.reduce([X[:, 0] - lo[0], hi[0] - X[:, 0], X[:, 1] - lo[1], X[:, 2] - lo[2], hi[2] - X[:, 2]])
    damaged = f["damage"] > 0
    return int((damaged & (d < band)).sum()), int(damaged.sum())


def main():
    pdlee, scenario, out, common, cases, band = parse(sys.argv)
    os.makedirs(out, exist_ok=True)
    rows = []
    for name, sets in cases:
        run = os.path.join(out, name)
        if not os.path.exists(os.path.join(run, "summary.json")):
            cmd = [pdlee, "run", scenario, "-o", run, "--no-images", "--progress", "none", "--set", "output.interval=1000000000",
                   "--set", "output.fields=[displacement, damage, layer]"]
            for s in common + sets:
                cmd += ["--set", s]
            print("running", name, " ".join(common + sets), flush=True)
            subprocess.run(cmd, check=True)
        s = json.load(open(os.path.join(run, "summary.json")))
        m, imp = s["metrics"], (s.get("impactors") or [{}])[0]
        nb = near_boundary(run, band)
        row = {"case": name, "settings": " ".join(sets), "time_us": m["time"] * 1e6}
        row.update({k: v for k, v in m.items() if k.startswith(("damage_layer_", "broken_bonds_", "delaminated_area_"))})
        row.update(mass_removed=m["mass_removed"], removed_particles=m["removed_particles"],
                   damaged_particles=m["damaged_particles"],
                   damaged_near_boundary=None if nb is None else nb[0],
                   restitution=imp.get("restitution_normal", imp.get("restitution")))
        rows.append(row)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(os.path.join(out, "study.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(" | ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()))
    plot(rows, os.path.join(out, "study.png"))


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [r["case"] for r in rows]
    layers = [k for k in rows[0] if k.startswith("damage_layer_")]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    x = np.arange(len(rows))
    for i, k in enumerate(layers):
        ax[0].bar(x + (i - len(layers) / 2 + 0.5) * 0.8 / len(layers), [r[k] for r in rows], 0.8 / len(layers),
                  label=k.replace("damage_layer_", ""))
    ax[0].set_yscale("symlog", linthresh=1e-4)
    ax[0].set_title("mean damage per layer")
    ax[0].legend(fontsize=8)
    ax[1].bar(x, [r["mass_removed"] * 1e6 for r in rows], color="0.3")
    ax[1].set_title("mass removed (mg; particles with damage > 0.8)")
    ax[2].bar(x, [r["damaged_near_boundary"] or 0 for r in rows], color="tab:red")
    ax[2].set_title("damaged particles near the cut faces")
    for a in ax:
        a.set_xticks(x)
        a.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
