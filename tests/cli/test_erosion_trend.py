#!/usr/bin/python3
"""Section 3.2's erosion trend at a coarse spacing (ctest: cli.erosion_trend).

usage: test_erosion_trend.py PDLEE_BINARY PROJECT_SOURCE_DIR

Runs scenarios/validation/erosion_rate.yaml (the R = 0.2 mm sphere at 45 deg onto the 5 x 5 x 4 mm
block, aimed with aim.point) at 0.2 mm instead of 0.1 mm (12,500 particles, horizon 3 dx, about 3 s
a run on one thread) at 20, 60, 100 and 200 m/s, the aim point on the top of a particle in the
middle of the face ([2.5, 2.5, 4] mm at this spacing), and checks what the paper states of Fig. 6:
the erosion rate (summary.json metrics.erosion_ratio) does not fall with velocity, is zero below a
threshold velocity and positive above it. Measured at this spacing (one removed particle is
ER 0.2316 here): 0 at 20, 40 and 60 m/s (60 m/s breaks 72 bonds, 37 particles damaged, none above
0.8), 0.2316 at 80, 100 and 150, 0.4632 at 200 and 250 m/s. Also checks that ER is the removed
particles' mass rho dx^3 over the sphere's mass (to 1e-9), and that the aimed grain first touches
the block at gap / (v sin 45 deg) to within one step (the aim at a box face).
Prints each check; exits non-zero on the first failure.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

from checks import check

PDLEE = os.path.abspath(sys.argv[1]) if len(sys.argv) == 3 else sys.exit(__doc__)
SRC = os.path.abspath(sys.argv[2])
SCENARIO = os.path.join(SRC, "scenarios", "validation", "erosion_rate.yaml")
SPEEDS = [20, 60, 100, 200]  # m/s; the threshold lies between 60 and 80 at this spacing
DX = 0.2e-3
os.environ.setdefault("OMP_WAIT_POLICY", "passive")


def run(tmp, v):
    out = os.path.join(tmp, f"v{v}")
    t0 = time.monotonic()
    p = subprocess.run([PDLEE, "run", SCENARIO, "-o", out, "--threads", "1", "--progress", "none", "--quiet",
                        "--no-images", "--set", "target.spacing=0.2mm", "--set", f"impactors.0.aim.speed={v} m/s",
                        "--set", "impactors.0.aim.point=[2.5 mm, 2.5 mm, 4 mm]"],
                       capture_output=True, text=True, timeout=300)
    check(p.returncode == 0, f"{v} m/s: pdlee run exits 0 ({time.monotonic() - t0:.1f} s)", p.stdout + p.stderr)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    with tempfile.TemporaryDirectory(prefix="pdlee_erosion_") as tmp:
        er = []
        for v in SPEEDS:
            s = run(tmp, v)
            m, g = s["metrics"], s["impactors"][0]
            ratio = m["erosion_ratio"]
            er.append(ratio)
            print(f"  {v} m/s: ER {ratio:.4g}, {m['removed_particles']} removed, {m['damaged_particles']} damaged, "
                  f"{m['broken_bonds']} broken bonds")
            # the definition: removed particles of rho dx^3 (metrics.mass: particle, pd.mass: cell) over the grain
            expect = m["removed_particles"] * 2600 * DX ** 3 / g["mass"]
            check(abs(ratio - expect) <= 1e-9 * max(expect, 1e-30),
                  f"{v} m/s: erosion_ratio = removed particles x rho dx^3 / grain mass", f"{ratio} vs {expect}")
            check(abs(g["mass"] - 2680 * 4 / 3 * math.pi * 0.2e-3 ** 3) < 1e-12 * g["mass"],
                  f"{v} m/s: the grain is Table 2's R = 0.2 mm sphere", g["mass"])
            # aimed at the face: first contact at gap / (v sin 45) (gap 20 um); the step there is 1e-8 s
            predicted = 20e-6 / (v * math.sin(math.pi / 4))
            check(predicted - 1e-15 <= g["first_contact_time"] < predicted + 1e-8 + 1e-15,
                  f"{v} m/s: first contact {g['first_contact_time'] * 1e6:.4f} us in the step after the predicted "
                  f"{predicted * 1e6:.4f} us")
        check(er[0] == 0 and er[1] == 0, f"no erosion below the threshold (20 and 60 m/s: {er[0]}, {er[1]})")
        check(er[2] > 0, f"erosion above it (100 m/s: {er[2]:.4g})")
        check(all(b >= a for a, b in zip(er, er[1:])), f"ER does not fall with velocity: {[round(e, 4) for e in er]}")
        check(er[3] > er[2], f"and grows at 200 m/s ({er[3]:.4g} > {er[2]:.4g})")


if __name__ == "__main__":
    main()
