#!/usr/bin/python3
"""The section 5.1 blade case with the paper-replication parameter set, at a coarse spacing
(1 mm, 30 us) so that it fits in CI: what the paper describes of Figs. 8-15 must be there.

  70 m/s: damage in all four layers, broken bonds at both interfaces, mass removed > 0, and no
          damaged particle within two horizons of a cut face (the absorbing layers' purpose);
  30 m/s: mass removed > 0 and below 70 m/s's.

usage: test_blade_replication.py PDLEE_BINARY PROJECT_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

if len(sys.argv) != 3:
    sys.exit(__doc__)
PDLEE, ROOT = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
SCENARIO = os.path.join(ROOT, "scenarios", "blade", "leading_edge_sand_impact.yaml")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(speed, out):
    cmd = [PDLEE, "run", SCENARIO, "-o", out, "--no-images", "--progress", "none", "--set", "target.spacing=1 mm",
           "--set", "time.end=30 us", "--set", f"impactors.0.aim.speed={speed} m/s", "--set",
           "output.interval=1000000000", "--set", "output.fields=[displacement, damage, layer]"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.load(open(os.path.join(out, "summary.json")))


with tempfile.TemporaryDirectory() as tmp:
    fast = run(70, os.path.join(tmp, "v70"))
    m = fast["metrics"]
    check(any("paper_replication" in f for f in fast["included_files"]), "the default scenario uses the replication set")
    layers = {k: v for k, v in m.items() if k.startswith("damage_layer_")}
    check(len(layers) == 4 and all(v > 0 for v in layers.values()), f"70 m/s: damage in all four layers {layers}")
    for k in ("broken_bonds_gelcoat_csm", "broken_bonds_csm_glass_epoxy"):
        check(m.get(k, 0) > 0, f"70 m/s: {k} = {m.get(k)} > 0")
    check(m["mass_removed"] > 0, f"70 m/s: mass removed {m['mass_removed']:.3g} kg > 0")
    from blade_study import near_boundary
    near, total = near_boundary(os.path.join(tmp, "v70"), 3e-3)  # a horizon at 1 mm
    check(near == 0, f"70 m/s: {near} of {total} damaged particles within a horizon of a cut face")
    slow = run(30, os.path.join(tmp, "v30"))["metrics"]
    check(0 < slow["mass_removed"] < m["mass_removed"],
          f"30 m/s: 0 < mass removed {slow['mass_removed']:.3g} < 70 m/s's {m['mass_removed']:.3g} kg")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
