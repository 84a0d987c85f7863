#!/usr/bin/env python3
"""Plots pdlee's LAMMPS-compatible run of in.peri.pmb against LAMMPS's stored output.

usage: /usr/bin/python3 tools/plot_lammps_compat.py [--pdlee build/pdlee] [--out docs/images/lammps_compat.png]
Runs scenarios/compat/lammps_peri_pmb.yaml into a temporary folder, then draws kinetic and
potential energy (J) and the damage counts against the step for both codes.
"""
import argparse
import csv
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

V = 1.25e-10  # LAMMPS sums energy densities: x V gives J
HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pdlee", default=os.path.join(SRC, "build", "pdlee"))
    ap.add_argument("--out", default=os.path.join(SRC, "docs", "images", "lammps_compat.png"))
    a = ap.parse_args()
    lmp = list(csv.DictReader(open(os.path.join(SRC, "tests", "compat", "lammps_peri_pmb_thermo5.csv"))))
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([a.pdlee, "run", os.path.join(SRC, "scenarios", "compat", "lammps_peri_pmb.yaml"), "-o", tmp,
                        "--quiet", "--no-images", "--set", "output.snapshots=false"], check=True)
        pd = list(csv.DictReader(open(os.path.join(tmp, "timeseries.csv"))))
    ls = [int(r["step"]) for r in lmp]
    ps = [int(r["step"]) for r in pd]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    ax[0].plot(ls, [float(r["ke"]) * V for r in lmp], "k-", lw=3, alpha=0.35, label="LAMMPS kinetic")
    ax[0].plot(ps, [float(r["kinetic_energy"]) for r in pd], "b--", lw=1.2, label="pdlee kinetic")
    ax[0].plot(ls, [float(r["pe"]) * V for r in lmp], "k-", lw=3, alpha=0.2, label="LAMMPS potential")
    ax[0].plot(ps, [float(r["bond_energy"]) + float(r["contact_energy"]) for r in pd], "r--", lw=1.2,
               label="pdlee potential (bonds + contact)")
    ax[0].set_xlabel("step (dt = 1e-7 s)")
    ax[0].set_ylabel("energy (J)")
    ax[0].set_title("in.peri.pmb: energies")
    ax[0].legend(fontsize=8)
    ax[1].plot(ls, [int(r["damaged"]) for r in lmp], "k-", lw=3, alpha=0.35, label="LAMMPS damage > 0")
    ax[1].plot(ps, [int(r["damaged_particles"]) for r in pd], "b--", lw=1.2, label="pdlee damage > 0")
    ax[1].plot(ls, [int(r["damage_gt_08"]) for r in lmp], "k-", lw=3, alpha=0.2, label="LAMMPS damage > 0.8")
    ax[1].plot(ps, [int(r["removed_particles"]) for r in pd], "r--", lw=1.2, label="pdlee damage > 0.8")
    ax[1].set_xlabel("step")
    ax[1].set_ylabel("particles")
    ax[1].set_title("in.peri.pmb: damaged particles (3,487 in all)")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
