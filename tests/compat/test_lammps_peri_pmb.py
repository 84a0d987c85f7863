#!/usr/bin/env python3
"""pdlee's LAMMPS-compatible mode against LAMMPS's own in.peri.pmb (issue 3).

Runs scenarios/compat/lammps_peri_pmb.yaml and compares with the stored LAMMPS output
(tests/compat/lammps_peri_pmb_thermo5.csv, from tests/compat/in.peri.pmb.thermo5 with Debian's
lammps 20220106; rerun with tests/compat/rerun_lammps.sh). LAMMPS reports energy and force
densities summed over atoms; pdlee reports J and N: multiply LAMMPS's by V = 1.25e-10 m^3.
  - before any bond breaks (steps 10..85, every 5th): kinetic energy, potential energy (bonds +
    short-range contact) and the indenter force agree to 1e-6 relative;
  - damage counts (> 0, > 0.5, > 0.8) at steps 500, 700, 1000 within max(2 %, 3 particles);
  - with alpha = 0 (a constant critical stretch) the counts at step 1000 differ from LAMMPS's
    alpha = 0.25 ones by more than that tolerance (the comparison separates the models), and
    match LAMMPS's own alpha = 0 counts (2,143 / 1,763 with damage > 0.5 / > 0.8).
usage: test_lammps_peri_pmb.py PDLEE SOURCE_DIR
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

V = 1.25e-10
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def run(pdlee, scenario, out, *sets):
    cmd = [pdlee, "run", scenario, "-o", out, "--quiet", "--no-images", "--progress", "none"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, env=dict(os.environ, OMP_WAIT_POLICY="passive"))


def damage_counts(out, step):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(out, "snapshots", f"step_{step:08d}.vtu"))
    r.Update()
    d = vtk_to_numpy(r.GetOutput().GetPointData().GetArray("damage"))
    return int((d > 0).sum()), int((d > 0.5).sum()), int((d > 0.8).sum())


def main():
    pdlee, src = sys.argv[1], sys.argv[2]
    scenario = os.path.join(src, "scenarios", "compat", "lammps_peri_pmb.yaml")
    lmp = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(src, "tests", "compat", "lammps_peri_pmb_thermo5.csv")))}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        run(pdlee, scenario, out)
        s = __import__("json").load(open(os.path.join(out, "summary.json")))
        check(s["particles"] == 3487 and s["bonds"] == 335966, f"3,487 particles and 335,966 directed bonds ({s['particles']}, {s['bonds']})")
        pd = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(out, "timeseries.csv")))}
        worst = {"ke": 0.0, "pe": 0.0, "force": 0.0}
        for step in range(10, 90, 5):
            l, p = lmp[step], pd[step]
            ke = float(p["kinetic_energy"]) / V / float(l["ke"]) - 1
            pe = (float(p["bond_energy"]) + float(p["contact_energy"])) / V / float(l["pe"]) - 1
            fy = float(p["indenter_fy"]) / V / float(l["f_indent_fy"]) - 1
            worst["ke"] = max(worst["ke"], abs(ke))
            worst["pe"] = max(worst["pe"], abs(pe))
            worst["force"] = max(worst["force"], abs(fy))
            check(int(p["broken_bonds"]) == 0, f"step {step}: no bond broken yet")
        for k, v in worst.items():
            check(v < 1e-6, f"steps 10-85: {k} within 1e-6 of LAMMPS (worst {v:.2e})")
        for step in (500, 700, 1000):
            mine = damage_counts(out, step)
            ref = tuple(int(lmp[step][k]) for k in ("damaged", "damage_gt_05", "damage_gt_08"))
            ok = all(abs(a - b) <= max(0.02 * b, 3) for a, b in zip(mine, ref))
            check(ok, f"step {step}: damage counts (>0, >0.5, >0.8) {mine} vs LAMMPS {ref}")
        out0 = os.path.join(tmp, "alpha0")
        run(pdlee, scenario, out0, "materials.glass.alpha=0", "time.end=100 us")
        mine0 = damage_counts(out0, 1000)
        ref = tuple(int(lmp[1000][k]) for k in ("damaged", "damage_gt_05", "damage_gt_08"))
        far = any(abs(a - b) > max(0.02 * b, 3) for a, b in zip(mine0, ref))
        check(far, f"alpha = 0 gives clearly different counts at step 1000: {mine0} vs {ref}")
        # LAMMPS with alpha = 0 (issue 3): 2,143 particles with damage > 0.5 and 1,763 with > 0.8
        ok0 = all(abs(a - b) <= max(0.02 * b, 3) for a, b in zip(mine0[1:], (2143, 1763)))
        check(ok0, f"alpha = 0 matches LAMMPS's alpha = 0 counts (> 0.5, > 0.8): {mine0[1:]} vs (2143, 1763)")
    print(f"lammps compat: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
