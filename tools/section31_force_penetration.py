#!/usr/bin/python3
"""Section 3.1 of the seed paper: a DEM sphere (R = 0.05 m, 0.01 m/s) on a PD block, force against
penetration at several PD resolutions, with Hertz theory (Fig. 4).

  tools/section31_force_penetration.py [--pdlee build/pdlee] [--out results/section31] [--spacings 0.03 0.015 0.01 0.0075]

For each spacing and each effective-radius rule (pair: R* = R_s r_p/(R_s + r_p); sphere: R* = R_s)
it runs pdlee, reads impactors.csv and draws the force-penetration curves with
  - Hertz, sphere on an elastic half-space of the same material (E* = E/(2(1 - nu^2))): 2.48 N;
  - Hertz, rigid sphere on the elastic half-space (E* = E/(1 - nu^2)): 3.28 N, the limit that
    refinement tends to when many PD particles share the contact.
Resumable: finished runs are not repeated. Writes docs/images/section31_force_penetration.png.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
E, NU, RHO, R, V = 1e8, 0.25, 1100.0, 0.05, 0.01


def scenario(dx, rule):
    nz = round(0.24 / dx)
    top = nz * dx
    # above the particle column nearest the block's centre, 10 um from its top particle (between
    # four columns the grain would nest into the hollow of their envelopes, up to dx/3 lower)
    xc = (math.floor(0.225 / dx) + 0.5) * dx
    return f"""name: section31_{rule}_{dx:g}
description: Seed paper section 3.1, sphere on a PD block, dx = {dx:g} m, R* rule {rule}
materials:
  soft: {{density: {RHO}, youngs_modulus: {E}, poisson_ratio: {NU}}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [0.45, 0.45, {top:.10g}]}}
  spacing: {dx}
  material: soft
  boundary: [{{type: clamped, region: {{type: box, min: [-1, -1, -1], max: [1, 1, {dx:.10g}]}}}}]
impactors:
  - {{material: soft, diameter: 0.1, position: [{xc:.10g}, {xc:.10g}, {top + R + 1e-5:.10g}], velocity: [0, 0, -{V}]}}
contact: {{restitution: 1, friction: 0.3, effective_radius: {rule}}}
pd: {{compression: elastic}}
time: {{end: 30 ms}}
output: {{snapshots: false}}
"""


def hertz(Estar, R_, m, v):
    dmax = (15 * m * v * v / (16 * Estar * math.sqrt(R_))) ** 0.4
    return dmax, 4 / 3 * Estar * math.sqrt(R_) * dmax ** 1.5, 2.943 * dmax / v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pdlee", default=os.path.join(ROOT, "build", "pdlee"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "section31"))
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.03, 0.015, 0.01, 0.0075])
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    m = RHO * 4 / 3 * math.pi * R ** 3
    es_el = E / (2 * (1 - NU * NU))
    es_rigid = E / (1 - NU * NU)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True)
    rows = []
    for ax, rule in zip(axes, ["pair", "sphere"]):
        for dx in a.spacings:
            name = f"{rule}_{dx:g}"
            d = os.path.join(a.out, name)
            summ = os.path.join(d, "summary.json")
            if not (os.path.exists(summ) and json.load(open(summ)).get("status") == "completed"):
                os.makedirs(d, exist_ok=True)
                yml = os.path.join(d, "scenario.yaml")
                open(yml, "w").write(scenario(dx, rule))
                print("running", name, flush=True)
                subprocess.run([a.pdlee, "run", yml, "-o", d, "--quiet", "--no-images"], check=True)
            s = json.load(open(summ))
            g = s["impactors"][0]
            pen, f = [], []
            for r in csv.DictReader(open(os.path.join(d, "impactors.csv"))):
                if int(r["pd_contacts"]) > 0:
                    pen.append(float(r["penetration"]) * 1e6)
                    f.append(float(r["normal_force"]))
            ax.plot(pen, f, lw=1.4, label=f"pdlee dx = {dx:g} m ({s['particles']} particles)")
            rp = dx / 2
            rs = R * rp / (R + rp) if rule == "pair" else R
            _, fpair, tpair = hertz(es_el, rs, m, V)
            rows.append((rule, dx, s["particles"], g["peak_contact_force"], g["contact_duration"], g["max_penetration"],
                         g["rebound_speed"] / V, fpair, tpair))
        for Es, lab, st in [(es_el, "Hertz, elastic sphere on half-space", "k--"), (es_rigid, "Hertz, rigid sphere on half-space", "k:")]:
            dmax, fmax, _ = hertz(Es, R, m, V)
            xs = [dmax * k / 200 for k in range(201)]
            ax.plot([x * 1e6 for x in xs], [4 / 3 * Es * math.sqrt(R) * x ** 1.5 for x in xs], st, lw=1.2,
                    label=f"{lab} ({fmax:.2f} N)")
        ax.set_title(f"R* = {'R_s r_p/(R_s + r_p) (pair)' if rule == 'pair' else 'R_s (sphere)'}")
        ax.set_xlabel("penetration (um)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("contact force (N)")
    fig.suptitle("Section 3.1: sphere R = 0.05 m at 0.01 m/s on a PD block (E = 1e8 Pa, nu = 0.25)")
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "images", "section31_force_penetration.png")
    fig.savefig(out, dpi=110)
    print("| R* rule | dx (m) | particles | peak force (N) | contact (ms) | max penetration (um) | rebound / v | pair-law Hertz peak (N) | pair-law Hertz contact (ms) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]:g} | {r[2]} | {r[3]:.3f} | {r[4] * 1e3:.2f} | {r[5] * 1e6:.1f} | {r[6]:.4f} | {r[7]:.3f} | {r[8] * 1e3:.2f} |")
    print("wrote", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
